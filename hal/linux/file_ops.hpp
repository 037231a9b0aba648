#pragma once
// The few POSIX file calls FilePolicyStore makes, behind an interface so that a test can put a
// simulated disk underneath it: one that cuts a write at any byte and then loses everything not
// yet made durable by fsync (a power cut loses the page cache; a killed process does not).
// Every call follows its POSIX namesake: -1 with errno set on failure.
#include <sys/types.h>

#include <cstddef>

namespace sb::hal {

class FileOps {
 public:
  virtual ~FileOps() = default;
  virtual int open_directory(const char* path) = 0;
  virtual int openat(int dir_fd, const char* name, int flags, mode_t mode) = 0;
  virtual ssize_t read(int fd, void* buffer, std::size_t size) = 0;
  virtual ssize_t write(int fd, const void* buffer, std::size_t size) = 0;
  virtual int fsync(int fd) = 0;
  virtual int close(int fd) = 0;
  virtual int renameat(int dir_fd, const char* from, const char* to) = 0;
  virtual int unlinkat(int dir_fd, const char* name) = 0;
  // 0 when this process may create files in the directory.
  virtual int access_writable(int dir_fd) = 0;
};

// The real calls.
FileOps& posix_file_ops();

}  // namespace sb::hal
