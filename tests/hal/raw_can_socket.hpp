#pragma once
// A bare SocketCAN socket for tests: it sends what SocketCanPort refuses to (extended, RTR and
// CAN FD frames, and error frames, which vcan passes on to other sockets like any frame), so the
// tests can check how the port treats them.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

namespace sb::test {

class RawCanSocket {
 public:
  explicit RawCanSocket(const char* iface) {
    fd_ = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) return;
    const int on = 1;
    setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(iface));
    if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  ~RawCanSocket() {
    if (fd_ >= 0) close(fd_);
  }
  RawCanSocket(const RawCanSocket&) = delete;
  RawCanSocket& operator=(const RawCanSocket&) = delete;

  bool ok() const { return fd_ >= 0; }
  bool send(canid_t id, std::uint8_t len, std::uint8_t fill = 0) {
    can_frame f{};
    f.can_id = id;
    f.len = len;
    std::memset(f.data, fill, sizeof f.data);
    return write(fd_, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  }
  bool send_fd(canid_t id, std::uint8_t len) {
    canfd_frame f{};
    f.can_id = id;
    f.len = len;
    return write(fd_, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  }

 private:
  int fd_ = -1;
};

}  // namespace sb::test
