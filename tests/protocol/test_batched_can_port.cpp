// Send failures of strut-fw's batched port: a fake batch port that fails (interface down, bus-off,
// a queue that stays full), the ring's own limit at both sides, and a StrutNode on top that sets
// kFaultBusError in the cycle after a failed batch and not before.
#include <gtest/gtest.h>

#include <algorithm>
#include <span>
#include <vector>

#include "firmware/app/batched_can_port.hpp"
#include "firmware/app/null_policy_store.hpp"
#include "firmware/safety/fault_word.hpp"
#include "firmware/strut_node.hpp"
#include "policies/generated_pool.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::app {
namespace {

// Sends the first `take` frames of a batch, then stops with `status`; counts the rest in
// tx_dropped, as the CanBatchPort contract (and SocketCanPort) does.
class FailingBatchPort final : public hal::CanBatchPort {
 public:
  hal::CanBatchResult send_batch(std::span<const hal::CanFrame> frames,
                                 std::uint32_t /*timeout_us*/) override {
    const std::size_t n =
        status == hal::CanStatus::kOk ? frames.size() : std::min(take, frames.size());
    sent += n;
    counters.tx_dropped += static_cast<std::uint32_t>(frames.size() - n);
    return {n, n == frames.size() ? hal::CanStatus::kOk : status};
  }
  hal::CanBatchResult recv_batch(std::span<hal::CanFrame> /*out*/) override {
    return {0, hal::CanStatus::kWouldBlock};
  }
  hal::CanStatus send(const hal::CanFrame&, std::uint32_t) override {
    return hal::CanStatus::kError;
  }
  hal::CanStatus poll(hal::CanFrame&) override { return hal::CanStatus::kWouldBlock; }
  bool set_filters(std::span<const hal::CanFilter>) override { return true; }
  hal::CanErrorCounters error_counters() const override { return counters; }

  hal::CanStatus status = hal::CanStatus::kOk;
  std::size_t take = 0;
  std::size_t sent = 0;
  hal::CanErrorCounters counters{};
};

hal::CanFrame frame(std::uint16_t id) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 1;
  return f;
}

// Hands out queued frames as SocketCanPort does, each with its kernel receive stamp.
class QueueBatchPort final : public hal::CanBatchPort {
 public:
  hal::CanBatchResult send_batch(std::span<const hal::CanFrame> frames, std::uint32_t) override {
    return {frames.size(), hal::CanStatus::kOk};
  }
  hal::CanBatchResult recv_batch(std::span<hal::CanFrame> out) override {
    std::size_t n = 0;
    while (n < out.size() && next < queue.size()) out[n++] = queue[next++];
    return {n, n == 0 ? hal::CanStatus::kWouldBlock : hal::CanStatus::kOk};
  }
  hal::CanStatus send(const hal::CanFrame&, std::uint32_t) override { return hal::CanStatus::kOk; }
  hal::CanStatus poll(hal::CanFrame&) override { return hal::CanStatus::kWouldBlock; }
  bool set_filters(std::span<const hal::CanFilter>) override { return true; }
  hal::CanErrorCounters error_counters() const override { return {}; }

  std::vector<hal::CanFrame> queue;
  std::size_t next = 0;
};

// The node ages frames by their receive stamps, so the ring must hand each one over unchanged;
// what a step leaves in the ring is counted at the next cycle.
TEST(BatchedCanPort, CarriesEveryFramesReceiveStampAndCountsWhatAStepLeaves) {
  QueueBatchPort q;
  for (std::uint64_t i = 0; i < 300; ++i) {
    hal::CanFrame f = frame(0x081);
    f.timestamp_us = 1'000'000 + i;
    q.queue.push_back(f);
  }
  BatchedCanPort p(q);
  p.begin_cycle();
  EXPECT_EQ(p.rx_frames(), hal::kRxQueueFrames);
  hal::CanFrame f;
  for (std::uint64_t i = 0; i < 200; ++i) {
    ASSERT_EQ(p.poll(f), hal::CanStatus::kOk);
    EXPECT_EQ(f.timestamp_us, 1'000'000 + i);
  }
  p.begin_cycle();
  EXPECT_EQ(p.rx_left_over(), hal::kRxQueueFrames - 200);
  ASSERT_EQ(p.poll(f), hal::CanStatus::kOk);
  EXPECT_EQ(f.timestamp_us, 1'000'200u);
}

TEST(BatchedCanPort, AWholeBatchIsNoFailure) {
  FailingBatchPort bus;
  BatchedCanPort port(bus);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(port.send(frame(0x80), 0), hal::CanStatus::kOk);
  EXPECT_EQ(port.end_cycle(1000), hal::CanStatus::kOk);
  EXPECT_EQ(port.tx_frames(), 3u);
  EXPECT_EQ(port.tx_failures() + port.tx_failed_batches(), 0u);
  EXPECT_EQ(port.error_counters().tx_dropped, 0u);
  EXPECT_EQ(port.end_cycle(1000), hal::CanStatus::kOk) << "nothing queued";
}

TEST(BatchedCanPort, AFailedBatchIsCountedAndReportedBySendUntilOneGoesOutWhole) {
  for (const hal::CanStatus why :
       {hal::CanStatus::kDown, hal::CanStatus::kBusOff, hal::CanStatus::kWouldBlock}) {
    FailingBatchPort bus;
    BatchedCanPort port(bus);
    bus.status = why;
    bus.take = 1;
    for (int i = 0; i < 3; ++i) port.send(frame(0x80), 0);
    EXPECT_EQ(port.end_cycle(1000), why);
    EXPECT_EQ(port.tx_frames(), 1u);
    EXPECT_EQ(port.tx_failures(), 2u);
    EXPECT_EQ(port.tx_failed_batches(), 1u);
    EXPECT_EQ(port.error_counters().tx_dropped, 2u) << "what note_bus_counters() reads";

    EXPECT_EQ(port.send(frame(0x80), 0), why) << "the board knows its frame may not be heard";
    bus.status = hal::CanStatus::kOk;
    EXPECT_EQ(port.end_cycle(1000), hal::CanStatus::kOk) << "queued anyway: the bus is back";
    EXPECT_EQ(port.tx_frames(), 2u);
    EXPECT_EQ(port.send(frame(0x80), 0), hal::CanStatus::kOk);
    EXPECT_EQ(port.tx_failed_batches(), 1u);
  }
}

TEST(BatchedCanPort, ABatchCutShortWithoutAReasonIsStillAFailure) {
  FailingBatchPort bus;
  BatchedCanPort port(bus);
  bus.status = hal::CanStatus::kError;
  bus.take = 0;
  port.send(frame(0x80), 0);
  EXPECT_EQ(port.end_cycle(1000), hal::CanStatus::kError);
  EXPECT_EQ(port.send(frame(0x80), 0), hal::CanStatus::kError);
}

TEST(BatchedCanPort, TheRingTakesSixteenFramesAndCountsTheSeventeenth) {
  FailingBatchPort bus;
  BatchedCanPort port(bus);
  for (int i = 0; i < 16; ++i) ASSERT_EQ(port.send(frame(0x200), 0), hal::CanStatus::kOk) << i;
  EXPECT_EQ(port.error_counters().tx_dropped, 0u);
  EXPECT_EQ(port.send(frame(0x200), 0), hal::CanStatus::kWouldBlock);
  EXPECT_EQ(port.tx_failures(), 1u);
  EXPECT_EQ(port.error_counters().tx_dropped, 1u);
  EXPECT_EQ(port.end_cycle(1000), hal::CanStatus::kOk);
  EXPECT_EQ(port.tx_frames(), 16u);
}

// A board on the batched port, as strut-fw runs it: begin_cycle, step, end_cycle.
struct Board {
  test::FakeClock clock;
  FailingBatchPort bus;
  BatchedCanPort port{bus};
  NullPolicyStore store{true};
  test::FakeDrive d0{clock}, d1{clock}, d2{clock}, d3{clock};
  test::FakeEndcap e0, e1;
  StrutNode node{2, StrutHardware{port, clock, {&d0, &d1, &d2, &d3}, {&e0, &e1}, store},
                 policies::kBuiltinPool};
  void cycle() {
    clock.advance_us(10'000);
    port.begin_cycle();
    node.step();
    port.end_cycle(1000);
  }
  bool bus_error() const { return (node.telemetry().fault_word & kFaultBusError) != 0; }
};

TEST(BatchedCanPort, AFailedBatchSetsTheBusErrorFaultInTheNextCycle) {
  for (const hal::CanStatus why : {hal::CanStatus::kDown, hal::CanStatus::kWouldBlock}) {
    Board b;
    ASSERT_TRUE(b.node.init());
    for (int i = 0; i < 5; ++i) b.cycle();
    ASSERT_FALSE(b.bus_error()) << "every batch went out";
    ASSERT_GT(b.bus.sent, 0u);
    b.bus.status = why;
    b.cycle();  // this cycle's step ran before its batch failed
    EXPECT_FALSE(b.bus_error());
    b.bus.status = hal::CanStatus::kOk;
    b.cycle();
    EXPECT_TRUE(b.bus_error()) << "tx_dropped rose and the status send was refused";
    EXPECT_GE(b.node.telemetry().tx_failures, 1u) << "the node counted its status frame";
  }
}

}  // namespace
}  // namespace sb::fw::app
