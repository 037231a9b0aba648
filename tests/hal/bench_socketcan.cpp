// Frames per second through vcan0, one syscall per frame vs sendmmsg/recvmmsg batches.
// Not a test (numbers depend on the machine): run it by hand, inside the sandbox on a host
// without CAN:  tools/vcan-sandbox -- build/<preset>/tests/bench_socketcan [frames]
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"

namespace {

using sb::hal::CanFrame;
using sb::hal::CanStatus;
using sb::hal::SocketCanPort;

// Sends `frames` frames A -> B, `batch` per call (1: send()/poll()); returns frames/s, or a
// negative number if a frame went missing.
double run(SocketCanPort& a, SocketCanPort& b, std::size_t frames, std::size_t batch) {
  std::vector<CanFrame> out(batch), in(batch);
  for (std::size_t i = 0; i < batch; ++i) {
    out[i].id = static_cast<std::uint16_t>(0x100 + i % 0x100);
    out[i].dlc = 8;
  }
  const std::uint64_t t0 = sb::hal::monotonic_now_us();
  for (std::size_t done = 0; done < frames; done += batch) {
    std::size_t got = 0;
    if (batch == 1) {
      if (a.send(out[0], 100'000) != CanStatus::kOk) return -1;
      for (int tries = 0; got == 0 && tries < 100; ++tries) {
        if (b.poll(in[0]) == CanStatus::kOk)
          got = 1;
        else
          b.wait_readable(100'000);
      }
    } else {
      if (a.send_batch(out, 100'000).frames != batch) return -1;
      for (int tries = 0; got < batch && tries < 100; ++tries) {
        got += b.recv_batch(std::span(in).subspan(got)).frames;
        if (got < batch) b.wait_readable(100'000);
      }
    }
    if (got != batch) return -1;
  }
  const double s = static_cast<double>(sb::hal::monotonic_now_us() - t0) / 1e6;
  return static_cast<double>(frames) / s;
}

// The floor: one write() and one read() per frame on bare sockets, no timestamps, no checks.
double run_raw(std::size_t frames) {
  int fds[2];
  for (int& fd : fds) {
    fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex("vcan0"));
    if (fd < 0 || bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) return -1;
  }
  can_frame f{};
  f.can_id = 0x100;
  f.len = 8;
  const std::uint64_t t0 = sb::hal::monotonic_now_us();
  for (std::size_t i = 0; i < frames; ++i) {
    if (write(fds[0], &f, sizeof f) != sizeof f || read(fds[1], &f, sizeof f) != sizeof f) {
      return -1;
    }
  }
  const double s = static_cast<double>(sb::hal::monotonic_now_us() - t0) / 1e6;
  for (const int fd : fds) close(fd);
  return static_cast<double>(frames) / s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t frames = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 64'000;
  sb::hal::SocketCanOptions options;
  options.rcvbuf_bytes = 1 << 20;
  auto a = SocketCanPort::open("vcan0", options);
  auto b = SocketCanPort::open("vcan0", options);
  if (!a.port || !b.port) {
    std::fprintf(stderr, "%s\n", (a.port ? b : a).error.message());
    return 1;
  }
  std::printf("%-28s %12s\n", "mode (A sends, B receives)", "frames/s");
  std::printf("%-28s %12.0f\n", "bare write()+read()", run_raw(frames));
  for (const std::size_t batch : {std::size_t{1}, std::size_t{8}, std::size_t{64}}) {
    const double rate = run(*a.port, *b.port, frames, batch);
    if (rate < 0) {
      std::fprintf(stderr, "batch %zu: frames lost\n", batch);
      return 1;
    }
    std::printf("%-28s %12.0f\n",
                batch == 1
                    ? "send()+poll(), 1 per call"
                    : (batch == 8 ? "send_batch+recv_batch, 8" : "send_batch+recv_batch, 64"),
                rate);
  }
  return 0;
}
