// libFuzzer target: six StrutNodes on one simulated bus, each with its own store, rolling on a
// face toward a goal, while the input injects e-stop frames, frames of the e-stop class that
// cannot be read, forged status frames, restarts of any set of boards, damaged records, store
// write failures and signed clears. A model of what each board has heard says when it must stand
// still; after every cycle, for every board the model holds:
//   - its latch is set and none of its four muscles moved in that cycle;
// that is: once a board heard a stop (or lost its safety record), nothing but a signed clear it
// carried out after the last stop frame it heard lets it move, whatever restarts in between.
#include <array>
#include <cstdint>
#include <optional>

#include "firmware/command/signed_command.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace {

using namespace sb;
namespace proto = fw::proto;
constexpr int kBoards = topo::kRods;
constexpr int kFace = 4;
constexpr std::uint64_t kCycle_us = 10'000;

struct Board {
  explicit Board(const fw::test::FakeClock& c)
      : drives{fw::test::FakeDrive{c}, fw::test::FakeDrive{c}, fw::test::FakeDrive{c},
               fw::test::FakeDrive{c}} {}
  fw::test::FakeCanPort can;
  std::array<fw::test::FakeDrive, 4> drives;
  std::array<fw::test::FakeEndcap, 2> endcaps{};
  fw::test::FakeStore store;
  fw::test::FakeEntropy entropy;
  std::optional<fw::StrutNode> node;
  std::size_t sent_seen = 0;
  // The model: this board must stand still; a clear it carried out releases it from the next
  // cycle on; its store refused a write since it last had to hold.
  bool must_hold = false;
  bool clear_pending = false;
  bool write_failed_since_stop = false;
};

struct Robot {
  Robot() {
    for (int s = 0; s < kBoards; ++s) {
      boards[static_cast<std::size_t>(s)].emplace(clock);
      at(s).entropy.state = static_cast<std::uint64_t>(s) + 1;  // six boards, six sequences
    }
  }
  Board& at(int s) { return *boards[static_cast<std::size_t>(s)]; }

  void boot(int s) {
    Board& b = at(s);
    b.can.rx.clear();
    b.can.clock = &clock;
    const unsigned contacts = topo::face_node_mask(kFace);
    for (int e = 0; e < 2; ++e) {
      b.endcaps[static_cast<std::size_t>(e)].clock = &clock;
      b.endcaps[static_cast<std::size_t>(e)].in_contact = ((contacts >> (2 * s + e)) & 1u) != 0;
    }
    b.node.emplace(s,
                   fw::StrutHardware{b.can,
                                     clock,
                                     {&b.drives[0], &b.drives[1], &b.drives[2], &b.drives[3]},
                                     {&b.endcaps[0], &b.endcaps[1]},
                                     b.store,
                                     &b.entropy},
                   fw::make_pool(7, fw::test::ramp_targets(0.62f, 0.009f)));
    b.node->set_pool_trust(&verifier, key);
    b.node->init();
    b.sent_seen = b.can.sent_total;
    if (b.clear_pending) b.must_hold = false;  // the clear was carried out, and stored
    b.clear_pending = false;
    // A record that cannot be read holds it. One that says "not latched" while the model holds
    // it is the one window the design leaves (docs/ARCHITECTURE.md): the latch's write failed,
    // then the store came back before the restart.
    const fw::PersistedEstop p = fw::read_persisted_estop(b.store);
    if (p.state != fw::SafetyState::kOk && p.state != fw::SafetyState::kBlank) b.must_hold = true;
    if (p.state == fw::SafetyState::kOk && !p.record.latched && b.write_failed_since_stop) {
      b.must_hold = false;
    }
    b.write_failed_since_stop = false;
  }

  void to_all(const hal::CanFrame& f, int except = -1) {
    for (int s = 0; s < kBoards; ++s) {
      if (s != except && at(s).node) at(s).can.rx.push(f);
    }
  }

  void cycle(bool stop_heard) {
    clock.advance_us(kCycle_us);
    if (goal_due-- <= 0) {
      const fw::Vec3f edge = fw::to_vec3f(topo::kFaceList[kFace].edge_outward_x6(0));
      hal::CanFrame g;
      if (proto::encode(proto::GoalMsg{.direction_body = (1.0f / fw::norm(edge)) * edge,
                                       .sequence = goal_sequence++,
                                       .valid = true},
                        g)) {
        to_all(g);
      }
      goal_due = 9;
    }
    std::array<std::array<float, 4>, kBoards> before{};
    std::array<std::uint32_t, kBoards> done_before{};
    for (int s = 0; s < kBoards; ++s) {
      Board& b = at(s);
      for (int k = 0; k < 4; ++k) before[s][k] = b.drives[k].rest_length_m();
      done_before[s] = b.node ? b.node->commands().stats().done : 0;
    }
    for (int s = 0; s < kBoards; ++s) {
      if (at(s).node) at(s).node->step();
    }
    for (int s = 0; s < kBoards; ++s) {
      Board& b = at(s);
      if (!b.node) continue;
      const fw::StrutTelemetry& t = b.node->telemetry();
      if (stop_heard) {
        b.must_hold = true;
        b.clear_pending = false;
        b.write_failed_since_stop = false;
      } else if (b.clear_pending) {
        b.must_hold = false;
      }
      b.clear_pending = false;
      if (b.must_hold && b.store.fail_safety) b.write_failed_since_stop = true;
      // A clear carried out in a cycle without a stop frame (it was judged after the last one).
      const bool cleared =
          b.node->commands().stats().done > done_before[s] &&
          b.node->commands().stats().last_command == fw::command::Command::kClearFaults &&
          !stop_heard;
      if (b.must_hold) {
        for (int k = 0; k < 4; ++k) {
          fuzz::check(b.drives[k].rest_length_m() == before[s][k],
                      "a board that must hold moved a muscle");
        }
        fuzz::check(t.estop_holds, "a board that must hold is not held");
      }
      if (cleared) b.clear_pending = true;
      // Its frames reach the others at the next cycle.
      const std::size_t fresh = b.can.sent_total - b.sent_seen;
      for (std::size_t i = b.can.sent.size() - std::min(fresh, b.can.sent.size());
           i < b.can.sent.size(); ++i) {
        to_all(b.can.sent[i], s);
      }
      b.sent_seen = b.can.sent_total;
    }
  }

  fw::test::FakeClock clock;
  std::array<std::optional<Board>, kBoards> boards;
  const fw::test::FakeVerifier verifier;
  const hal::PublicKey key = fw::test::fake_key(3);
  int goal_due = 0;
  std::uint8_t goal_sequence = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Robot r;
  for (int s = 0; s < kBoards; ++s) r.boot(s);
  for (int c = 0; c < 20; ++c) r.cycle(false);
  for (int step = 0; step < 400 && !in.empty(); ++step) {
    const std::uint8_t op = in.u8();
    const int board = in.u8() % kBoards;
    bool stop_heard = false;
    switch (op % 10) {
      case 0:  // a stop from a node
        r.to_all(hal::CanFrame{
            .id = 0x000, .dlc = 3, .data = {1, in.u8(), static_cast<std::uint8_t>(in.u8() % 251)}});
        stop_heard = true;
        break;
      case 1: {  // anything else in the e-stop class: a release request or unreadable
        hal::CanFrame f{.id = static_cast<std::uint16_t>(in.u8() & 0x7F),
                        .dlc = static_cast<std::uint8_t>(in.u8() % 9)};
        for (auto& byte : f.data) byte = in.u8();
        proto::EstopMsg m;
        const bool release = f.id == 0 && proto::decode(f, m) && !m.stop &&
                             m.source_node < fw::kEstopSourceFirstReserved;
        r.to_all(f);
        stop_heard = !release;
        break;
      }
      case 2: {  // a forged status frame for any strut
        proto::StrutStatusMsg m;
        m.strut = board;
        m.sequence = in.u8();
        m.contact_lo = (in.u8() & 1) != 0;
        m.contact_valid = true;
        m.fault_word = in.u8();
        hal::CanFrame f;
        if (proto::encode(m, f)) r.to_all(f);
        break;
      }
      case 3:  // one board restarts
        r.at(board).node.reset();
        r.boot(board);
        break;
      case 4:  // every board restarts
        for (int s = 0; s < kBoards; ++s) r.at(s).node.reset();
        for (int s = 0; s < kBoards; ++s) r.boot(s);
        break;
      case 5: {  // a damaged record, seen at the next restart
        fw::test::FakeStore& st = r.at(board).store;
        std::array<std::uint8_t, hal::kSafetyRecordMaxBytes> bytes{};
        const std::size_t n = st.read_safety_record(bytes);
        if (n > 0) {
          bytes[in.u8() % n] ^= static_cast<std::uint8_t>(1u << (in.u8() % 8));
          st.safety.write(std::span<const std::uint8_t>(bytes.data(), n));
        }
        break;
      }
      case 6:  // the store stops (or starts again) writing
        r.at(board).store.fail_safety = !r.at(board).store.fail_safety;
        break;
      case 7: {  // a signed clear to every board, after the challenge round
        r.to_all(fw::test::challenge_query(0x3F));
        r.cycle(false);
        fw::command::SignedCommand cmd{.command = fw::command::Command::kClearFaults,
                                       .targets = 0x3F,
                                       .session = proto::kHostNode,
                                       .robot_id = fw::test::kTestRobot};
        for (int s = 0; s < kBoards; ++s) {
          cmd.challenges[static_cast<std::size_t>(s)] = fw::test::sent_challenge(r.at(s).can, s);
        }
        for (const hal::CanFrame& f : fw::test::fake_signed_command(cmd, r.key)) r.to_all(f);
        break;
      }
      case 8:  // time passes
        for (int k = in.u8() % 40; k > 0; --k) r.cycle(false);
        break;
      default:
        break;
    }
    r.cycle(stop_heard);
  }
  return 0;
}
