#pragma once
// One StrutNode on fakes, with helpers that play the other five boards and the navigator.
#include <array>

#include "firmware/protocol/messages.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "firmware/strut_node.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"

namespace sb::fw::test {

inline PoolTargets ramp_targets(float first_m, float step_m) {
  PoolTargets t{};
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < topo::kCables; ++r) {
      t[k][r] = first_m + step_m * static_cast<float>(k * topo::kCables + r);
    }
  }
  return t;
}

// A board alone on the bus (every peer silenced) listens this many cycles for a repeating e-stop
// before its boot hold ends (estop_latch.hpp); with its peers it is released in the first cycle.
inline constexpr int kLoneBootHoldCycles = static_cast<int>(kEstopAssertTimeout_us / 10'000u);

struct StrutBench {
  explicit StrutBench(int strut, const Pool& builtin = make_pool(7, ramp_targets(0.62f, 0.009f)),
                      const FirmwareConfig& config = {})
      : drives{FakeDrive{clock}, FakeDrive{clock}, FakeDrive{clock}, FakeDrive{clock}},
        node(strut,
             StrutHardware{can,
                           clock,
                           {&drives[0], &drives[1], &drives[2], &drives[3]},
                           {&endcaps[0], &endcaps[1]},
                           store,
                           &entropy},
             builtin, config) {
    for (FakeEndcap& e : endcaps) e.clock = &clock;
    can.clock = &clock;
  }

  // The ground touches exactly the nodes in contacts: own endcaps read them, the other boards
  // report them (unless silenced) in a status frame this cycle.
  void set_contacts(unsigned contacts) { contacts_ = contacts; }
  // The navigator sends a new goal at once, then repeats it every goal period (rx_checks.hpp's
  // rate bound refuses more).
  // A navigator's direction is a unit vector (the board refuses others), so the bench sends one.
  void set_goal(Vec3f goal_body, bool valid = true) {
    const float n = norm(goal_body);
    goal_ = n > 0.0f ? (1.0f / n) * goal_body : goal_body;
    goal_valid_ = valid;
    have_goal_ = true;
    goal_due_in_ = 0;
  }
  void silence(int strut, bool silent = true) { silent_[strut] = silent; }
  void stop_goal() { have_goal_ = false; }

  void push(const hal::CanFrame& f) { can.rx.push(f); }
  // A signed command the way a host sends one: the challenge query, a cycle in which the board
  // answers, then `c` naming that challenge, signed by `key`, queued for the next cycle. It does
  // not allocate (the allocation test sends commands).
  void push_signed(const command::SignedCommand& c, const hal::PublicKey& key) {
    push(challenge_query(c.targets, c.session));
    cycle();
    const command::SignedCommand named =
        naming(c, node.strut_id(), sent_challenge(can, node.strut_id()));
    command::CommandFrames frames{};
    const int n = command::encode_command_frames(
        named, fake_sign(command::command_record(named), key), frames);
    for (int i = 0; i < n; ++i) push(frames[static_cast<std::size_t>(i)]);
  }
  template <typename Msg>
  void push_msg(const Msg& m) {
    hal::CanFrame f;
    if (proto::encode(m, f)) push(f);
  }

  void cycle(int n = 1) {
    for (int i = 0; i < n; ++i) {
      const int me = node.strut_id();
      for (int r = 0; r < topo::kRods; ++r) {
        if (r == me || silent_[r]) continue;
        proto::StrutStatusMsg s;
        s.strut = r;
        s.contact_lo = ((contacts_ >> (2 * r)) & 1u) != 0;
        s.contact_hi = ((contacts_ >> (2 * r + 1)) & 1u) != 0;
        s.contact_valid = true;
        s.drives_settled = peers_settled;
        s.fault_word = peer_fault_word;
        s.sequence = peer_sequence[static_cast<std::size_t>(r)]++;
        s.recovery = peer_recovery[static_cast<std::size_t>(r)];
        s.flop_state = peer_flop_state[static_cast<std::size_t>(r)];
        push_msg(s);
      }
      if (have_goal_ && goal_due_in_-- <= 0) {
        push_msg(proto::GoalMsg{
            .direction_body = goal_, .sequence = goal_sequence++, .valid = goal_valid_});
        goal_due_in_ = kGoalEveryCycles - 1;
      }
      endcaps[0].in_contact = ((contacts_ >> (2 * me)) & 1u) != 0;
      endcaps[1].in_contact = ((contacts_ >> (2 * me + 1)) & 1u) != 0;
      clock.advance_us(10'000);
      node.step();
    }
  }

  std::array<float, topo::kMusclesPerStrut> commanded() const {
    return {drives[0].last_command_m, drives[1].last_command_m, drives[2].last_command_m,
            drives[3].last_command_m};
  }

  // The other boards' drives_settled and fault word in their status frames.
  bool peers_settled = true;
  std::uint8_t peer_fault_word = 0;
  // The next sequence numbers the played boards and the navigator send.
  std::array<std::uint8_t, topo::kRods> peer_sequence{};
  std::uint8_t goal_sequence = 0;
  static constexpr int kGoalEveryCycles = static_cast<int>(kGoalPeriod_us / 10'000u);
  // Each other board's recovery kind and flop state in its status frame (none by default).
  std::array<std::uint8_t, topo::kRods> peer_recovery{};
  std::array<std::uint8_t, topo::kRods> peer_flop_state{proto::kUnknown8, proto::kUnknown8,
                                                        proto::kUnknown8, proto::kUnknown8,
                                                        proto::kUnknown8, proto::kUnknown8};

  FakeClock clock;
  FakeCanPort can;
  std::array<FakeDrive, topo::kMusclesPerStrut> drives;
  std::array<FakeEndcap, kEndcapsPerStrut> endcaps{};
  FakeStore store;
  FakeEntropy entropy;
  StrutNode node;

 private:
  unsigned contacts_ = 0;
  Vec3f goal_{};
  bool goal_valid_ = false;
  bool have_goal_ = false;
  int goal_due_in_ = 0;
  std::array<bool, topo::kRods> silent_{};
};

}  // namespace sb::fw::test
