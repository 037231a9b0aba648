#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include "hal/linux/file_ops.hpp"

namespace sb::hal {
namespace {

class PosixFileOps final : public FileOps {
 public:
  int open_directory(const char* path) override {
    return ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  }
  int openat(int dir_fd, const char* name, int flags, mode_t mode) override {
    return ::openat(dir_fd, name, flags | O_CLOEXEC, mode);
  }
  ssize_t read(int fd, void* buffer, std::size_t size) override { return ::read(fd, buffer, size); }
  ssize_t write(int fd, const void* buffer, std::size_t size) override {
    return ::write(fd, buffer, size);
  }
  int fsync(int fd) override { return ::fsync(fd); }
  int close(int fd) override { return ::close(fd); }
  int renameat(int dir_fd, const char* from, const char* to) override {
    return ::renameat(dir_fd, from, dir_fd, to);
  }
  int unlinkat(int dir_fd, const char* name) override { return ::unlinkat(dir_fd, name, 0); }
  int access_writable(int dir_fd) override { return ::faccessat(dir_fd, ".", W_OK, AT_EACCESS); }
};

}  // namespace

FileOps& posix_file_ops() {
  static PosixFileOps ops;
  return ops;
}

}  // namespace sb::hal
