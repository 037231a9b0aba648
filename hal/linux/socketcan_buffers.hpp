#pragma once
// Internal to the SocketCAN backend: the message buffers one sendmmsg/recvmmsg call needs, sized
// once at open() so that the I/O paths never allocate.
#include <linux/can.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <array>
#include <cstdint>

#include "hal/linux/socketcan_port.hpp"

namespace sb::hal {

struct SocketCanPort::Buffers {
  // Room for the two ancillary messages we ask for: the receive timestamp and the drop count,
  // and for the kernel's 32-bit stamp that glibc keeps beside the 64-bit one it converts it into
  // for a 32-bit target built with _TIME_BITS=64 (armhf) where the socket layer has no
  // SO_TIMESTAMP_NEW (qemu-user 7.2); without the room glibc drops the converted stamp.
  static constexpr std::size_t kOldTimevalBytes = 2 * sizeof(std::int32_t);
  static constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timeval)) +
                                               CMSG_SPACE(kOldTimevalBytes) +
                                               CMSG_SPACE(sizeof(std::uint32_t));

  std::array<can_frame, kBatchFrames> frames{};
  std::array<iovec, kBatchFrames> iov{};
  std::array<mmsghdr, kBatchFrames> msgs{};
  struct alignas(cmsghdr) Control {
    std::array<char, kControlBytes> bytes;
  };
  std::array<Control, kBatchFrames> control{};
};

}  // namespace sb::hal
