// Opening a SocketCAN port: every way it can fail gets a message that says what to do about it.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <new>

#include "hal/linux/socketcan_buffers.hpp"
#include "hal/linux/socketcan_port.hpp"

namespace sb::hal {

namespace {

__attribute__((format(printf, 4, 5))) SocketCanOpenResult fail(CanOpenFailure failure, int fd,
                                                               int err, const char* format, ...) {
  if (fd >= 0) close(fd);
  SocketCanOpenResult result;
  result.failure = failure;
  va_list args;
  va_start(args, format);
  set_open_error_v(result.error, err, format, args);
  va_end(args);
  return result;
}

bool set_int_option(int fd, int level, int name, int value) {
  return setsockopt(fd, level, name, &value, sizeof value) == 0;
}

// SO_*BUFFORCE lets root go past net.core.[rw]mem_max, which a long burst into a busy process
// needs; everyone else gets what the plain option allows.
bool set_buffer(int fd, int force_name, int name, int bytes) {
  if (bytes <= 0) return true;
  return set_int_option(fd, SOL_SOCKET, force_name, bytes) ||
         set_int_option(fd, SOL_SOCKET, name, bytes);
}

// What every port starts with, before set_filters() narrows it: classic data frames only.
bool set_classic_only_filter(int fd) {
  const can_filter classic{0, CAN_EFF_FLAG | CAN_RTR_FLAG};
  return setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &classic, sizeof classic) == 0;
}

// One line: which options were refused and what the port does instead.
void describe_missing(OpenError& warning, const char* iface, std::uint8_t missing) {
  struct Named {
    std::uint8_t bit;
    const char* option;
    const char* fallback;
  };
  static constexpr Named kNamed[] = {
      {kMissingFilter, "CAN_RAW_FILTER", "filtered in the process"},
      {kMissingErrFilter, "CAN_RAW_ERR_FILTER", "no bus-off report"},
      {kMissingLoopback, "CAN_RAW_LOOPBACK", "default on"},
      {kMissingRecvOwn, "CAN_RAW_RECV_OWN_MSGS", "default off"},
      {kMissingTimestamp, "SO_TIMESTAMP", "stamped when read"},
      {kMissingOverflow, "SO_RXQ_OVFL", "overruns not counted"},
  };
  std::array<char, sizeof warning.text> text{};
  std::size_t used = 0;
  for (const Named& n : kNamed) {
    if ((missing & n.bit) == 0 || used >= text.size()) continue;
    const int w = std::snprintf(text.data() + used, text.size() - used, "%s%s: %s",
                                used == 0 ? "" : "; ", n.option, n.fallback);
    if (w > 0) used += static_cast<std::size_t>(w);
  }
  set_open_error(warning, ENOPROTOOPT, "'%s': the socket layer refuses %s", iface, text.data());
}

}  // namespace

SocketCanOpenResult SocketCanPort::open(const char* iface, const SocketCanOptions& options) {
  if (iface == nullptr || iface[0] == '\0' || std::strlen(iface) >= IFNAMSIZ) {
    return fail(CanOpenFailure::kBadName, -1, EINVAL,
                "bad CAN interface name '%s' (1 to %d characters)", iface ? iface : "",
                IFNAMSIZ - 1);
  }

  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      return fail(CanOpenFailure::kNoKernelCan, -1, err,
                  "cannot open CAN interface '%s': this kernel has no SocketCAN support "
                  "(socket(PF_CAN, SOCK_RAW, CAN_RAW): %s); on a machine without CAN run the "
                  "program under tools/vcan-sandbox, which boots a kernel that has it",
                  iface, std::strerror(err));
    }
    return fail(CanOpenFailure::kSystem, -1, err, "cannot open CAN interface '%s': socket: %s",
                iface, std::strerror(err));
  }

  const unsigned index = if_nametoindex(iface);
  if (index == 0) {
    const int err = errno;
    if (err == ENODEV) {
      return fail(CanOpenFailure::kNoSuchInterface, fd, err,
                  "no CAN interface '%s' (for a virtual one: ip link add dev %s type vcan && "
                  "ip link set up %s)",
                  iface, iface, iface);
    }
    return fail(CanOpenFailure::kSystem, fd, err, "cannot look up CAN interface '%s': %s", iface,
                std::strerror(err));
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface, std::strlen(iface) + 1);
  if (ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return fail(CanOpenFailure::kNotCan, fd, ENODEV, "interface '%s' is not a CAN interface",
                iface);
  }
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) {
    const int err = errno;
    return fail(CanOpenFailure::kSystem, fd, err, "cannot read the flags of CAN interface '%s': %s",
                iface, std::strerror(err));
  }
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    return fail(CanOpenFailure::kInterfaceDown, fd, ENETDOWN,
                "CAN interface '%s' is down (bring it up: ip link set up %s)", iface, iface);
  }

  // Options a socket layer may lack (qemu-user): ENOPROTOOPT is recorded, not fatal.
  struct Option {
    int level;
    int name;
    int value;
    std::uint8_t missing_bit;
  };
  const Option options_wanted[] = {
      {SOL_CAN_RAW, CAN_RAW_ERR_FILTER, static_cast<int>(CAN_ERR_MASK), kMissingErrFilter},
      {SOL_CAN_RAW, CAN_RAW_LOOPBACK, 1, kMissingLoopback},
      {SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, options.receive_own_frames ? 1 : 0, kMissingRecvOwn},
      {SOL_SOCKET, SO_TIMESTAMP, 1, kMissingTimestamp},
      {SOL_SOCKET, SO_RXQ_OVFL, 1, kMissingOverflow},
  };
  std::uint8_t missing = 0;
  for (const Option& o : options_wanted) {
    if (set_int_option(fd, o.level, o.name, o.value)) continue;
    const int err = errno;
    if (err != ENOPROTOOPT) {
      return fail(CanOpenFailure::kSystem, fd, err, "cannot configure CAN socket on '%s': %s",
                  iface, std::strerror(err));
    }
    missing |= o.missing_bit;
  }
  if ((missing & kMissingRecvOwn) != 0 && options.receive_own_frames) {
    return fail(CanOpenFailure::kSystem, fd, ENOPROTOOPT,
                "cannot read back own frames on '%s': CAN_RAW_RECV_OWN_MSGS refused", iface);
  }
  if (!set_buffer(fd, SO_RCVBUFFORCE, SO_RCVBUF, options.rcvbuf_bytes) ||
      !set_buffer(fd, SO_SNDBUFFORCE, SO_SNDBUF, options.sndbuf_bytes)) {
    const int err = errno;
    return fail(CanOpenFailure::kSystem, fd, err,
                "cannot size the CAN socket's buffers on '%s': %s", iface, std::strerror(err));
  }
  // Probed here, with the filter every port starts with, so the choice is made once.
  if (!set_classic_only_filter(fd)) {
    const int err = errno;
    if (err != ENOPROTOOPT) {
      return fail(CanOpenFailure::kSystem, fd, err, "cannot set the CAN filter on '%s': %s", iface,
                  std::strerror(err));
    }
    missing |= kMissingFilter;
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    return fail(CanOpenFailure::kSystem, fd, err, "cannot bind to CAN interface '%s': %s", iface,
                std::strerror(err));
  }

  std::unique_ptr<Buffers> buffers(new (std::nothrow) Buffers);
  std::unique_ptr<SocketCanPort> port(
      buffers ? new (std::nothrow) SocketCanPort(fd, std::move(buffers), missing) : nullptr);
  if (!port) {
    return fail(CanOpenFailure::kSystem, fd, ENOMEM,
                "cannot open CAN interface '%s': out of memory", iface);
  }
  // Even "accept everything" goes through set_filters: it keeps extended and RTR frames out.
  port->set_filters({});
  SocketCanOpenResult result;
  result.port = std::move(port);
  if (missing != 0) describe_missing(result.warning, iface, missing);
  return result;
}

SocketCanPort::SocketCanPort(int fd, std::unique_ptr<Buffers> buffers, std::uint8_t missing)
    : fd_(fd), buffers_(std::move(buffers)), missing_(missing) {}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace sb::hal
