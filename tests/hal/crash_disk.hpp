#pragma once
// A simulated disk under FilePolicyStore (hal::FileOps) that loses power after a budget of
// operations: one unit per byte written and one per create, truncate, fsync, rename and unlink.
// The write that crosses the budget is cut at that byte, and every later call fails (the process
// is gone). power_cycle() then drops whatever was not durable, as a power cut drops the page
// cache: file data survives only up to its last fsync, directory entries only up to the
// directory's last fsync (or, with keep_unsynced_entries, as they were: either may happen).
#include <fcntl.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "hal/linux/file_ops.hpp"

namespace sb::test {

class CrashDisk final : public hal::FileOps {
 public:
  // Power fails after `units` more units; -1: never.
  void arm(long units) {
    budget_ = units;
    used_ = 0;
  }
  long units_used() const { return used_; }
  bool crashed() const { return crashed_; }

  void power_cycle(bool keep_unsynced_entries = false) {
    if (!keep_unsynced_entries) names_ = durable_names_;
    durable_names_ = names_;
    for (auto& [id, inode] : inodes_) inode.data = inode.durable;
    fds_.clear();
    crashed_ = false;
    budget_ = -1;
  }

  // What a file holds now (the page cache's view); empty when missing.
  std::vector<std::uint8_t> contents(const std::string& name) const {
    const auto it = names_.find(name);
    return it == names_.end() ? std::vector<std::uint8_t>{} : inodes_.at(it->second).data;
  }

  int open_directory(const char* /*path*/) override {
    if (crashed_) return fail(EIO);
    return add_fd(kDirInode);
  }
  int openat(int /*dir_fd*/, const char* name, int flags, mode_t /*mode*/) override {
    if (crashed_) return fail(EIO);
    auto it = names_.find(name);
    if (it == names_.end()) {
      if ((flags & O_CREAT) == 0) return fail(ENOENT);
      if (!spend(1)) return fail(EIO);
      const int id = next_inode_++;
      inodes_[id] = Inode{};
      it = names_.emplace(name, id).first;
    } else if ((flags & O_TRUNC) != 0) {
      if (!spend(1)) return fail(EIO);
      inodes_[it->second].data.clear();
    }
    return add_fd(it->second);
  }
  ssize_t read(int fd, void* buffer, std::size_t size) override {
    const auto f = fds_.find(fd);
    if (crashed_ || f == fds_.end()) return fail(EIO);
    if (f->second.inode == kDirInode) return fail(EISDIR);
    const auto& data = inodes_[f->second.inode].data;
    const std::size_t at = f->second.offset;
    const std::size_t n = at >= data.size() ? 0 : std::min(size, data.size() - at);
    if (n > 0) std::memcpy(buffer, data.data() + at, n);
    f->second.offset += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(int fd, const void* buffer, std::size_t size) override {
    const auto f = fds_.find(fd);
    if (crashed_ || f == fds_.end() || f->second.inode == kDirInode) return fail(EIO);
    std::size_t n = size;
    if (budget_ >= 0 && static_cast<long>(n) > budget_ - used_) {
      n = static_cast<std::size_t>(budget_ - used_);
      crashed_ = true;  // the bytes up to the cut reached the page cache, nothing after
    }
    auto& data = inodes_[f->second.inode].data;
    const auto* bytes = static_cast<const std::uint8_t*>(buffer);
    data.resize(std::max(data.size(), f->second.offset + n));
    std::memcpy(data.data() + f->second.offset, bytes, n);
    f->second.offset += n;
    used_ += static_cast<long>(n);
    if (n == 0) return fail(EIO);
    return static_cast<ssize_t>(n);
  }
  int fsync(int fd) override {
    const auto f = fds_.find(fd);
    if (crashed_ || f == fds_.end() || !spend(1)) return fail(EIO);
    if (f->second.inode == kDirInode) {
      durable_names_ = names_;
    } else {
      inodes_[f->second.inode].durable = inodes_[f->second.inode].data;
    }
    return 0;
  }
  int close(int fd) override {
    fds_.erase(fd);
    return 0;
  }
  int renameat(int /*dir_fd*/, const char* from, const char* to) override {
    if (crashed_) return fail(EIO);
    const auto it = names_.find(from);
    if (it == names_.end()) return fail(ENOENT);
    if (!spend(1)) return fail(EIO);
    const int id = it->second;
    names_.erase(it);
    names_[to] = id;
    return 0;
  }
  int unlinkat(int /*dir_fd*/, const char* name) override {
    if (crashed_) return fail(EIO);
    const auto it = names_.find(name);
    if (it == names_.end()) return fail(ENOENT);
    if (!spend(1)) return fail(EIO);
    names_.erase(it);
    return 0;
  }
  int access_writable(int /*dir_fd*/) override { return crashed_ ? fail(EIO) : 0; }

 private:
  static constexpr int kDirInode = -1;
  struct Inode {
    std::vector<std::uint8_t> data;     // what the page cache holds
    std::vector<std::uint8_t> durable;  // what survives a power cut
  };
  struct Fd {
    int inode = kDirInode;
    std::size_t offset = 0;
  };

  static int fail(int err) {
    errno = err;
    return -1;
  }
  int add_fd(int inode) {
    fds_[next_fd_] = Fd{inode, 0};
    return next_fd_++;
  }
  // One unit of metadata work; false (and crashed) when the power is gone.
  bool spend(long units) {
    if (budget_ >= 0 && used_ + units > budget_) {
      crashed_ = true;
      return false;
    }
    used_ += units;
    return true;
  }

  std::map<int, Inode> inodes_;
  std::map<std::string, int> names_;
  std::map<std::string, int> durable_names_;
  std::map<int, Fd> fds_;
  int next_inode_ = 0;
  int next_fd_ = 3;
  long budget_ = -1;
  long used_ = 0;
  bool crashed_ = false;
};

}  // namespace sb::test
