#include "hal/linux/dev_watchdog.hpp"

#include <fcntl.h>
#include <linux/watchdog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sb::hal {

DevWatchdogOpenResult DevWatchdog::open(const char* path) {
  DevWatchdogOpenResult result;
  const int fd = ::open(path, O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    set_open_error(result.error, err, "cannot open watchdog %s: %s", path, std::strerror(err));
    return result;
  }
  result.watchdog.reset(new DevWatchdog(fd));
  return result;
}

DevWatchdog::~DevWatchdog() {
  // Without stop() the device stays armed on purpose (see the header).
  if (fd_ >= 0) ::close(fd_);
}

bool DevWatchdog::kick() {
  if (fd_ < 0) return false;
  int unused = 0;
  return ioctl(fd_, WDIOC_KEEPALIVE, &unused) == 0;
}

void DevWatchdog::stop() {
  if (fd_ < 0) return;
  const char magic = 'V';
  // A short write leaves the watchdog armed; the board then resets, which is the safe side.
  (void)!::write(fd_, &magic, 1);
  ::close(fd_);
  fd_ = -1;
}

int DevWatchdog::timeout_s() const {
  int timeout = 0;
  if (fd_ < 0 || ioctl(fd_, WDIOC_GETTIMEOUT, &timeout) != 0) return 0;
  return timeout;
}

}  // namespace sb::hal
