// SocketCanPort against a real vcan0. Run it under tools/vcan-sandbox (ctest does): on a kernel
// without CAN only the SocketCanNoKernelCan case can run, and ctest runs that one on the host.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "tests/hal/allocation_counter.hpp"
#include "tests/hal/raw_can_socket.hpp"

namespace sb::hal {
namespace {

constexpr const char* kIface = "vcan0";
constexpr std::uint32_t kWaitUs = 1'000'000;  // generous: the UML sandbox is slow at syscalls
// How far a receive stamp may sit before the send or after the receive call: the
// realtime->monotonic mapping is good to half a clock read, which is a trapped syscall (tens of µs)
// inside the UML sandbox.
constexpr std::uint64_t kStampSlackUs = 500;

bool kernel_has_can() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  close(fd);
  return true;
}

CanFrame frame(std::uint16_t id, std::uint32_t seq, std::uint8_t dlc = 8) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(seq >> (8 * i));
  for (int i = 4; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0xC0 + i);
  return f;
}

std::uint32_t seq_of(const CanFrame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8 |
         static_cast<std::uint32_t>(f.data[2]) << 16 | static_cast<std::uint32_t>(f.data[3]) << 24;
}

std::unique_ptr<SocketCanPort> open_port(const SocketCanOptions& options = {}) {
  auto result = SocketCanPort::open(kIface, options);
  EXPECT_TRUE(result.port) << result.error.message();
  return std::move(result.port);
}

// Waits for and takes the next frame; kWouldBlock if none came within kWaitUs.
CanStatus receive(SocketCanPort& port, CanFrame& out, std::uint32_t wait_us = kWaitUs) {
  const CanStatus s = port.poll(out);
  if (s != CanStatus::kWouldBlock) return s;
  if (port.wait_readable(wait_us) != CanStatus::kOk) return CanStatus::kWouldBlock;
  return port.poll(out);
}

// Takes exactly out.size() frames with recv_batch, waiting as needed; returns how many came.
std::size_t receive_all(SocketCanPort& port, std::span<CanFrame> out) {
  std::size_t got = 0;
  for (int waits = 0; got < out.size() && waits < 1000; ++waits) {
    const CanBatchResult r = port.recv_batch(out.subspan(got));
    got += r.frames;
    if (r.status == CanStatus::kWouldBlock && port.wait_readable(kWaitUs) != CanStatus::kOk) break;
  }
  return got;
}

class SocketCan : public ::testing::Test {
 protected:
  void SetUp() override {
    auto result = SocketCanPort::open(kIface);
    ASSERT_TRUE(result.port) << result.error.message()
                             << "\n(run this binary under tools/vcan-sandbox)";
  }
};

TEST_F(SocketCan, SendAndReceiveBetweenTwoPorts) {
  auto a = open_port();
  auto b = open_port();
  ASSERT_TRUE(a && b);
  const std::uint64_t before_us = monotonic_now_us();
  const CanFrame sent = frame(0x123, 42, 5);
  ASSERT_EQ(a->send(sent, kWaitUs), CanStatus::kOk);
  CanFrame got;
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(got, sent);
  EXPECT_EQ(got.data[5], 0) << "bytes past dlc are zero";
  EXPECT_GE(got.timestamp_us + kStampSlackUs, before_us);
  EXPECT_LE(got.timestamp_us, monotonic_now_us() + kStampSlackUs);
  // Loopback reaches the other socket, but a port does not hear its own frames.
  EXPECT_EQ(a->poll(got), CanStatus::kWouldBlock);
  EXPECT_EQ(b->poll(got), CanStatus::kWouldBlock);
  const CanErrorCounters c = b->error_counters();
  EXPECT_EQ(c.rx_overruns + c.tx_dropped + c.error_frames + c.bus_off, 0u);
}

TEST_F(SocketCan, ReceivesOwnFramesOnlyWhenAskedTo) {
  SocketCanOptions own;
  own.receive_own_frames = true;
  auto port = open_port(own);
  ASSERT_TRUE(port);
  ASSERT_EQ(port->send(frame(0x321, 1), kWaitUs), CanStatus::kOk);
  CanFrame got;
  ASSERT_EQ(receive(*port, got), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x321, 1));
}

TEST_F(SocketCan, InvalidFramesAreNotSent) {
  auto a = open_port();
  ASSERT_TRUE(a);
  CanFrame bad = frame(0x800, 0);
  EXPECT_EQ(a->send(bad, 0), CanStatus::kError);
  bad = frame(0x100, 0);
  bad.dlc = 9;
  EXPECT_EQ(a->send(bad, 0), CanStatus::kError);
  const std::array<CanFrame, 2> batch = {frame(0x100, 0), bad};
  const CanBatchResult r = a->send_batch(batch, 0);
  EXPECT_EQ(r.frames, 1u);
  EXPECT_EQ(r.status, CanStatus::kError);
  EXPECT_EQ(a->error_counters().tx_dropped, 0u) << "a caller's bad frame is no bus failure";
  const std::array<CanFrame, 3> cut = {frame(0x100, 0), bad, frame(0x100, 0)};
  EXPECT_EQ(a->send_batch(cut, 0).frames, 1u);
  EXPECT_EQ(a->error_counters().tx_dropped, 1u) << "the valid frame after it was dropped";
}

TEST_F(SocketCan, FiltersKeepUnwantedFramesOutOfTheSocket) {
  auto a = open_port();
  auto b = open_port();
  ASSERT_TRUE(a && b);
  const std::array<CanFilter, 2> filters = {CanFilter{0x100, 0x700}, CanFilter{0x7F0, 0x7FF}};
  ASSERT_TRUE(b->set_filters(filters));
  for (const int id : {0x123, 0x223, 0x7F1, 0x1FF, 0x7F0, 0x000, 0x100}) {
    ASSERT_EQ(a->send(frame(static_cast<std::uint16_t>(id), 0), kWaitUs), CanStatus::kOk);
  }
  std::vector<std::uint16_t> ids;
  CanFrame got;
  while (ids.size() < 10 && receive(*b, got, 200'000) == CanStatus::kOk) ids.push_back(got.id);
  EXPECT_EQ(ids, (std::vector<std::uint16_t>{0x123, 0x1FF, 0x7F0, 0x100}));

  const std::array<CanFilter, kMaxCanFilters + 1> too_many{};
  EXPECT_FALSE(b->set_filters(too_many));
  ASSERT_TRUE(b->set_filters({}));  // accept everything again
  ASSERT_EQ(a->send(frame(0x223, 7), kWaitUs), CanStatus::kOk);
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(got.id, 0x223);
}

TEST_F(SocketCan, ExtendedRemoteAndFdFramesAreSkipped) {
  auto b = open_port();
  ASSERT_TRUE(b);
  test::RawCanSocket raw(kIface);
  ASSERT_TRUE(raw.ok());
  ASSERT_TRUE(raw.send(0x123 | CAN_EFF_FLAG, 8));
  ASSERT_TRUE(raw.send(0x124 | CAN_RTR_FLAG, 0));
  const bool fd_sent = raw.send_fd(0x125, 64);  // needs an FD-capable MTU on vcan0
  ASSERT_TRUE(raw.send(0x126, 2, 0x5A));
  CanFrame got;
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(got.id, 0x126);
  EXPECT_EQ(got.dlc, 2);
  EXPECT_EQ(got.data[1], 0x5A);
  EXPECT_EQ(b->poll(got), CanStatus::kWouldBlock);
  if (!fd_sent) GTEST_SKIP() << "vcan0 does not take CAN FD frames; FD part not exercised";
}

TEST_F(SocketCan, ErrorFramesAreCountedAndBusOffReported) {
  auto b = open_port();
  ASSERT_TRUE(b);
  test::RawCanSocket raw(kIface);
  ASSERT_TRUE(raw.ok());
  // vcan passes error frames from one socket to the others as if a controller had raised them.
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_DLC));
  ASSERT_TRUE(raw.send(0x010, 1));
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC));
  ASSERT_TRUE(raw.send(0x011, 1));
  CanFrame got;
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(got.id, 0x010);
  EXPECT_EQ(receive(*b, got), CanStatus::kBusOff);
  EXPECT_TRUE(b->bus_off());
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(got.id, 0x011);
  EXPECT_EQ(b->error_counters().error_frames, 2u);
  EXPECT_EQ(b->error_counters().bus_off, 1u);

  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_RESTARTED, CAN_ERR_DLC));
  ASSERT_TRUE(raw.send(0x012, 1));
  std::array<CanFrame, 4> batch{};
  ASSERT_EQ(receive_all(*b, std::span(batch).first(1)), 1u);
  EXPECT_EQ(batch[0].id, 0x012);
  EXPECT_FALSE(b->bus_off());
  EXPECT_EQ(b->error_counters().error_frames, 3u);

  // A bus-off report inside a batch: recv_batch says so, and still hands over every data frame
  // the kernel gave it.
  ASSERT_TRUE(raw.send(0x013, 1));
  ASSERT_TRUE(raw.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC));
  ASSERT_TRUE(raw.send(0x014, 1));
  ASSERT_EQ(b->wait_readable(kWaitUs), CanStatus::kOk);
  CanBatchResult r{};
  for (int i = 0; i < 100 && r.frames == 0; ++i) {
    r = b->recv_batch(batch);
    if (r.status == CanStatus::kWouldBlock) b->wait_readable(kWaitUs);
  }
  EXPECT_EQ(r.status, CanStatus::kBusOff);
  ASSERT_EQ(r.frames, 2u);
  EXPECT_EQ(batch[0].id, 0x013);
  EXPECT_EQ(batch[1].id, 0x014);
  EXPECT_EQ(b->error_counters().bus_off, 2u);
  EXPECT_EQ(b->poll(got), CanStatus::kWouldBlock);
}

// 10,000 frames A -> B -> A in batches, with receive buffers large enough for a whole batch:
// none lost, none reordered, stamps never decreasing.
TEST_F(SocketCan, TenThousandFramesRoundTripInBatches) {
  constexpr std::uint32_t kFrames = 10'000;
  constexpr std::size_t kChunk = 500;
  SocketCanOptions big;
  big.rcvbuf_bytes = 4 << 20;
  auto a = open_port(big);
  auto b = open_port(big);
  ASSERT_TRUE(a && b);
  std::vector<CanFrame> out(kChunk), echo(kChunk), back(kChunk);
  std::uint64_t last_b_us = 0, last_a_us = 0;
  for (std::uint32_t base = 0; base < kFrames; base += kChunk) {
    for (std::uint32_t i = 0; i < kChunk; ++i) {
      out[i] = frame(static_cast<std::uint16_t>((base + i) % 0x7FF), base + i);
    }
    ASSERT_EQ(a->send_batch(out, kWaitUs).frames, kChunk);
    ASSERT_EQ(receive_all(*b, echo), kChunk) << "at " << base;
    for (std::size_t i = 0; i < kChunk; ++i) {
      ASSERT_EQ(echo[i], out[i]) << "frame " << base + i;
      ASSERT_GE(echo[i].timestamp_us, last_b_us);
      last_b_us = echo[i].timestamp_us;
    }
    ASSERT_EQ(b->send_batch(echo, kWaitUs).frames, kChunk);
    ASSERT_EQ(receive_all(*a, back), kChunk) << "at " << base;
    for (std::size_t i = 0; i < kChunk; ++i) {
      ASSERT_EQ(seq_of(back[i]), base + i);
      ASSERT_GE(back[i].timestamp_us, last_a_us);
      last_a_us = back[i].timestamp_us;
    }
  }
  for (const auto& port : {a.get(), b.get()}) {
    EXPECT_EQ(port->error_counters().rx_overruns, 0u);
    EXPECT_EQ(port->error_counters().tx_dropped, 0u);
  }
}

TEST_F(SocketCan, SingleFrameCallsKeepOrderAndStampsMonotonic) {
  auto a = open_port();
  auto b = open_port();
  ASSERT_TRUE(a && b);
  std::uint64_t last_us = 0;
  std::int64_t worst_early_us = 0, worst_late_us = 0;
  for (std::uint32_t seq = 0; seq < 1000; ++seq) {
    const std::uint64_t sent_us = monotonic_now_us();
    ASSERT_EQ(a->send(frame(0x200, seq), kWaitUs), CanStatus::kOk);
    CanFrame got;
    ASSERT_EQ(receive(*b, got), CanStatus::kOk);
    ASSERT_EQ(seq_of(got), seq);
    ASSERT_GE(got.timestamp_us, last_us);
    ASSERT_GE(got.timestamp_us + kStampSlackUs, sent_us);
    const std::uint64_t received_us = monotonic_now_us();
    ASSERT_LE(got.timestamp_us, received_us + kStampSlackUs);
    worst_early_us =
        std::max(worst_early_us, static_cast<std::int64_t>(sent_us - got.timestamp_us));
    worst_late_us = std::max(worst_late_us, static_cast<std::int64_t>(got.timestamp_us - sent_us));
    last_us = got.timestamp_us;
  }
  std::printf("stamp - send time over 1000 frames: from -%lld us to +%lld us\n",
              static_cast<long long>(worst_early_us), static_cast<long long>(worst_late_us));
}

TEST_F(SocketCan, ReceiveQueueOverrunsAreCounted) {
  SocketCanOptions tiny;
  tiny.rcvbuf_bytes = 1;  // the kernel raises it to its minimum: a handful of frames
  auto a = open_port();
  auto b = open_port(tiny);
  ASSERT_TRUE(a && b);
  std::vector<CanFrame> burst(300);
  for (std::uint32_t i = 0; i < burst.size(); ++i) burst[i] = frame(0x300, i);
  ASSERT_EQ(a->send_batch(burst, kWaitUs).frames, burst.size());
  std::vector<CanFrame> got(400);
  std::size_t received = b->recv_batch(got).frames;
  // The kernel reports drops on the next frame that does get queued.
  ASSERT_EQ(a->send(frame(0x300, 300), kWaitUs), CanStatus::kOk);
  received += receive_all(*b, std::span(got).subspan(received, 1));
  EXPECT_GT(b->error_counters().rx_overruns, 0u);
  EXPECT_EQ(received + b->error_counters().rx_overruns, burst.size() + 1);
  EXPECT_EQ(seq_of(got[received - 1]), 300u);
}

// After open() nothing allocates: every I/O path, including the error-frame and wait paths.
TEST_F(SocketCan, IoPathsDoNotAllocate) {
  if (!test::kAllocationCounting) GTEST_SKIP() << "AddressSanitizer owns malloc here";
  auto a = open_port();
  auto b = open_port();
  ASSERT_TRUE(a && b);
  test::RawCanSocket raw(kIface);
  ASSERT_TRUE(raw.ok());
  std::array<CanFrame, 100> out{}, in{};
  for (std::uint32_t i = 0; i < out.size(); ++i) out[i] = frame(0x500, i);
  const std::array<CanFilter, 1> filters = {CanFilter{0x500, 0x700}};
  CanFrame got;
  CanStatus poll_status = CanStatus::kError;
  std::size_t batch_frames = 0;
  long allocations = 0;
  {
    test::CountAllocations count;
    b->set_filters(filters);
    a->send(out[0], kWaitUs);
    b->wait_readable(kWaitUs);
    poll_status = b->poll(got);
    a->send_batch(out, kWaitUs);
    raw.send(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC);
    b->wait_readable(kWaitUs);
    batch_frames = b->recv_batch(in).frames;
    b->poll(got);
    b->error_counters();
    b->set_filters({});
    allocations = count.stop();
  }
  EXPECT_EQ(poll_status, CanStatus::kOk);
  EXPECT_EQ(batch_frames, out.size());
  EXPECT_EQ(allocations, 0);
}

TEST_F(SocketCan, MissingInterfaceIsAClearError) {
  auto result = SocketCanPort::open("vcan9");
  EXPECT_FALSE(result.port);
  EXPECT_EQ(result.failure, CanOpenFailure::kNoSuchInterface);
  EXPECT_EQ(result.error.errno_value, ENODEV);
  EXPECT_NE(std::string(result.error.message()).find("no CAN interface 'vcan9'"), std::string::npos)
      << result.error.message();
}

TEST_F(SocketCan, NonCanInterfaceAndBadNamesAreClearErrors) {
  auto lo = SocketCanPort::open("lo");
  EXPECT_EQ(lo.failure, CanOpenFailure::kNotCan);
  EXPECT_STREQ(lo.error.message(), "interface 'lo' is not a CAN interface");
  EXPECT_EQ(SocketCanPort::open("").failure, CanOpenFailure::kBadName);
  EXPECT_EQ(SocketCanPort::open("a-name-far-too-long").failure, CanOpenFailure::kBadName);
  EXPECT_EQ(SocketCanPort::open(nullptr).failure, CanOpenFailure::kBadName);
}

// Brings vcan0 back up however the test ends, so later tests still have a bus.
struct LinkUpAtExit {
  ~LinkUpAtExit() { (void)std::system("ip link set up dev vcan0"); }
};

TEST_F(SocketCan, InterfaceDownIsReportedAndThePortRecovers) {
  auto a = open_port();
  auto b = open_port();
  ASSERT_TRUE(a && b);
  LinkUpAtExit restore;
  if (std::system("ip link set down dev vcan0") != 0) {
    GTEST_SKIP() << "cannot set vcan0 down here (needs root, as inside tools/vcan-sandbox)";
  }
  const std::uint32_t dropped_before = a->error_counters().tx_dropped;
  EXPECT_EQ(a->send(frame(0x400, 1), 0), CanStatus::kDown);
  EXPECT_EQ(a->error_counters().tx_dropped, dropped_before + 1) << "a frame lost to a down link";
  const std::array<CanFrame, 3> batch = {frame(0x400, 1), frame(0x400, 1), frame(0x400, 1)};
  const CanBatchResult down = a->send_batch(batch, 0);
  EXPECT_EQ(down.frames, 0u);
  EXPECT_EQ(down.status, CanStatus::kDown);
  EXPECT_EQ(a->error_counters().tx_dropped, dropped_before + 4) << "the whole batch, counted";
  CanFrame got;
  EXPECT_EQ(b->poll(got), CanStatus::kDown);  // reported once...
  EXPECT_EQ(b->poll(got), CanStatus::kWouldBlock);
  auto result = SocketCanPort::open(kIface);
  EXPECT_FALSE(result.port);
  EXPECT_EQ(result.failure, CanOpenFailure::kInterfaceDown);
  EXPECT_NE(std::string(result.error.message()).find("CAN interface 'vcan0' is down"),
            std::string::npos)
      << result.error.message();

  ASSERT_EQ(std::system("ip link set up dev vcan0"), 0);
  ASSERT_EQ(a->send(frame(0x400, 2), kWaitUs), CanStatus::kOk);  // ...and then it works again
  ASSERT_EQ(receive(*b, got), CanStatus::kOk);
  EXPECT_EQ(seq_of(got), 2u);
}

// The host-side case: on a kernel without CAN, opening says so and where to go instead.
TEST(SocketCanNoKernelCan, OpenSaysSoAndPointsToTheSandbox) {
  if (kernel_has_can()) {
    GTEST_SKIP() << "this kernel has CAN (tools/has-can would say yes); the no-CAN path cannot "
                    "be reached here";
  }
  auto result = SocketCanPort::open(kIface);
  EXPECT_FALSE(result.port);
  EXPECT_EQ(result.failure, CanOpenFailure::kNoKernelCan);
  EXPECT_EQ(result.error.errno_value, EAFNOSUPPORT);
  const std::string message = result.error.message();
  EXPECT_NE(message.find("this kernel has no SocketCAN support"), std::string::npos) << message;
  EXPECT_NE(message.find("tools/vcan-sandbox"), std::string::npos) << message;
}

}  // namespace
}  // namespace sb::hal
