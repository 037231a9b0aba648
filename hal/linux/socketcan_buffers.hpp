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
  // Room for the two ancillary messages we ask for: the receive timestamp and the drop count.
  static constexpr std::size_t kControlBytes =
      CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t));

  std::array<can_frame, kBatchFrames> frames{};
  std::array<iovec, kBatchFrames> iov{};
  std::array<mmsghdr, kBatchFrames> msgs{};
  struct alignas(cmsghdr) Control {
    std::array<char, kControlBytes> bytes;
  };
  std::array<Control, kBatchFrames> control{};
};

}  // namespace sb::hal
