#include "hal/linux/systemd_watchdog.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace sb::hal {

struct SystemdWatchdog::Address {
  sockaddr_un addr{};
  socklen_t length = 0;
};

SystemdWatchdog::SystemdWatchdog(int fd, std::unique_ptr<Address> address)
    : fd_(fd), address_(std::move(address)) {}

SystemdWatchdog::~SystemdWatchdog() {
  if (fd_ >= 0) ::close(fd_);
}

SystemdWatchdogOpenResult SystemdWatchdog::open(const char* address) {
  SystemdWatchdogOpenResult result;
  const std::size_t length = address == nullptr ? 0 : std::strlen(address);
  auto a = std::make_unique<Address>();
  if (length < 2 || length >= sizeof a->addr.sun_path || (address[0] != '/' && address[0] != '@')) {
    set_open_error(result.error, 0, "%s '%s' is not a socket path or @abstract name",
                   kSocketVariable, address == nullptr ? "" : address);
    return result;
  }
  a->addr.sun_family = AF_UNIX;
  std::memcpy(a->addr.sun_path, address, length);
  if (address[0] == '@') a->addr.sun_path[0] = '\0';
  // An abstract name is exactly its bytes (no terminating NUL); a path may include the NUL.
  a->length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + length);
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    const int err = errno;
    set_open_error(result.error, err, "cannot create the systemd notification socket: %s",
                   std::strerror(err));
    return result;
  }
  result.watchdog.reset(new SystemdWatchdog(fd, std::move(a)));
  return result;
}

SystemdWatchdogOpenResult SystemdWatchdog::open_from_environment() {
  const char* address = std::getenv(kSocketVariable);
  if (address == nullptr || *address == '\0') {
    SystemdWatchdogOpenResult result;
    set_open_error(result.error, 0, "%s is not set (not started by systemd with a notify socket)",
                   kSocketVariable);
    return result;
  }
  return open(address);
}

std::uint64_t SystemdWatchdog::interval_us_from_environment() {
  const char* pid = std::getenv("WATCHDOG_PID");
  if (pid != nullptr && std::strtol(pid, nullptr, 10) != static_cast<long>(getpid())) return 0;
  const char* usec = std::getenv("WATCHDOG_USEC");
  if (usec == nullptr) return 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(usec, &end, 10);
  return end != usec && *end == '\0' ? v : 0;
}

bool SystemdWatchdog::notify(const char* message) {
  const std::size_t length = std::strlen(message);
  // Non-blocking: a service manager that is not reading costs a kick, never the control loop.
  const ssize_t n = sendto(fd_, message, length, MSG_NOSIGNAL,
                           reinterpret_cast<const sockaddr*>(&address_->addr), address_->length);
  return n == static_cast<ssize_t>(length);
}

}  // namespace sb::hal
