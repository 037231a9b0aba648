// Proves StrutNode::init() and step() never touch the heap: this binary replaces the global
// operator new/delete with counting versions and runs thousands of cycles with every kind of frame
// arriving, through rolling, flops, stale data, e-stop, clear and pool fallback.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "tests/unit/counting_allocator.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {
namespace {

using ::sb::test::alloc::CountingWindow;

volatile std::size_t g_size = 16;
int* volatile g_sink = nullptr;

TEST(NoAllocation, TheCounterSeesAnAllocation) {
  {
    CountingWindow w;
    auto p = std::make_unique<int[]>(g_size);
    g_sink = p.get();
  }
  EXPECT_EQ(::sb::test::alloc::allocations.load(), 1);
  EXPECT_EQ(::sb::test::alloc::deallocations.load(), 1);
}

TEST(NoAllocation, InitAndStepNeverAllocate) {
  struct Sink : FrameSink {
    void on_frame(const hal::CanFrame& f) override { last_id = f.id; }
    std::uint16_t last_id = 0;
  } sink;
  const Pool stored = make_pool(8, ramp_targets(1.05f, -0.009f));
  std::array<std::uint8_t, kPoolRecordBytes> record{};
  serialize_pool(stored, record);
  record[50] ^= 0x40;  // corrupt: exercises the fallback path

  StrutBench b(3);
  b.store.write(0, record);
  b.store.activate(0);
  b.node.set_frame_sink(&sink);
  const FakeVerifier verifier;  // so the signed clear faults below is checked and carried out
  b.node.set_pool_trust(&verifier, fake_key(1));
  long steps = 0;
  {
    CountingWindow w;
    b.node.init();
    for (int round = 0; round < 40; ++round) {
      const int face = round % topo::kFaces;
      const int slot = round % topo::kFaceList[face].flop_edge_count();
      b.set_contacts(topo::face_node_mask(face));
      b.set_goal(to_vec3f(topo::kFaceList[face].edge_outward_x6(slot)));
      b.cycle(20);
      const topo::Edge e = topo::kFaceList[face].edge(slot);
      b.set_contacts((1u << e.a) | (1u << e.b));  // flopping
      b.push_msg(proto::MuscleRestLengthMsg{.strut = 3, .rest_length_m = {0.8f, 0.8f, 0.8f, 0.8f}});
      b.push_msg(proto::MuscleTensionMsg{.strut = 3});
      b.push_msg(proto::HeartbeatMsg{.node = proto::kNavigatorNode});
      b.push_msg(proto::EndcapContactsMsg{.strut = 3});
      b.cycle(10);
      b.set_contacts(0);  // airborne
      b.cycle(5);
      b.silence(round % 6, true);  // stale
      b.cycle(8);
      b.silence(round % 6, false);
      if (round % 10 == 3) b.push_msg(proto::EstopMsg{.stop = true});
      if (round % 10 == 6) {
        b.can.fail_sends = false;  // the challenge must reach the "host"
        b.push_signed({.command = command::Command::kClearFaults,
                       .targets = 0x3F,
                       .session = proto::kHostNode},
                      fake_key(1));
        ++steps;  // the challenge round's cycle
      }
      hal::CanFrame junk;
      junk.id = 0x3FF;
      junk.dlc = 1;
      b.push(junk);
      hal::CanFrame short_status;
      short_status.id = proto::message(proto::MsgId::kStrutStatus).can_id(1);
      short_status.dlc = 2;
      b.push(short_status);
      b.can.fail_sends = round % 7 == 0;
      b.cycle(7);
      b.can.sent.clear();
      steps += 50;
    }
  }
  EXPECT_EQ(::sb::test::alloc::allocations.load(), 0);
  EXPECT_EQ(::sb::test::alloc::deallocations.load(), 0);
  EXPECT_EQ(b.node.telemetry().cycle_count, static_cast<std::uint32_t>(steps));
  EXPECT_GT(b.node.telemetry().rx_frames, 10'000u);
  EXPECT_GT(b.node.telemetry().rx_rejected, 0u);
  EXPECT_EQ(b.node.telemetry().pool_error, PoolError::kBadCrc);
  EXPECT_NE(sink.last_id, 0);
  EXPECT_FALSE(b.node.telemetry().estop_latched) << "latched in round 33, cleared in 36";
}

}  // namespace
}  // namespace sb::fw::test
