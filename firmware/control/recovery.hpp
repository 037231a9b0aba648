#pragma once
// Recoveries: what a board does when a stable situation that the pools do not cover would
// otherwise hold the robot for ever ("hold when unknown" stays the answer to missing or stale
// data, not to a stable rest that names no face).
//
// Every input is shared by all six boards (the face estimate from the common contact word, the
// accepted word itself, the navigator's goal, and timers started by changes of those), so all six
// take the same decision in the same cycle without a coordinator.
//
//   faceless rest    unknown for unknown_rest_timeout_us and no face fits the contacts: every
//                    muscle moves toward the neutral shape, where every rest is on a face; ends
//                    when a face is named, gives up after neutral_timeout_us.
//   two-face rest    unknown, and two or more faces are fully in contact (complete data): the
//   ambiguous face   same, with a silent strut: two faces fit the known bits. Candidates are
//                    tried in the order of how well their best flop edge points to the goal
//                    (ties: the lower face); each is taken as the estimate and rolled from, and
//                    must lead to a face outside the candidates within guess_timeout_us, else the
//                    next is tried; after the last, give up. A flop under way at the bound (the
//                    guess was taken, the face is unknown now) is waited for, up to
//                    unknown_rest_timeout_us; if no face comes the guess ends, neither
//                    succeeded nor given up, and the faceless-rest recovery takes over.
//   stalled flop     on one face with every board's drives settled for flop_timeout_us (or
//                    on it for flop_hard_timeout_us, or fallen back onto it flop_fallbacks
//                    times from one of its edges): release toward the neutral shape for
//                    release_us, then try the next best edge under the same bounds, and so on
//                    through the face's other edges, the best one last; gives up after the
//                    last edge. An attempt ends when the robot leaves the face: another face
//                    is its success; back on it after flop_return_unknown_us unknown (no other
//                    face between) it failed outright, and the next edge is tried at once, as
//                    the next attempt; back after a moment, it ended, and the normal rules roll.
//                    A flop that leaves a face and comes back like that starts the recovery.
//                    A board that restarted mid-recovery (its timers afresh) or fell a cycle
//                    behind joins the attempt that more boards roll than roll its own choice
//                    (RecoveryInputs::join_stall_rank, from the status frames' recovery and flop
//                    state), so one board cannot roll another edge than the rest.
//
// Giving up holds the muscles (the status frame says so) until the face estimate changes, or a
// host clear_faults. A recovery is also ended, neither succeeded nor given up, when the data stops
// being fit to act on (e-stop, stale contacts, no goal, no drive feedback): then the faults hold.
#include <array>
#include <cstdint>

#include "firmware/common/vec3.hpp"
#include "firmware/config.hpp"
#include "firmware/control/recovery_kind.hpp"
#include "firmware/state/face_rule.hpp"
#include "firmware/topology/faces.hpp"

namespace sb::fw {

struct RecoveryInputs {
  std::uint64_t now_us = 0;
  int face = kNoFace;  // the board's face estimate this cycle (kNoFace when unknown)
  // Fresh enough to act on: at most one strut's bits unknown, own sensors, drives and goal fine,
  // no e-stop.
  bool may_recover = false;
  // Every live board's drives settled (own and the status frames' `drives_settled`).
  bool drives_settled = false;
  bool have_word = false;  // the face estimator has an accepted (debounced) contact word
  std::uint16_t contacts = 0;
  std::uint16_t known = 0;
  Vec3f goal_body{};
  // The edge rank (0 the best toward the goal) of a stalled-flop attempt on this face that more
  // boards reported rolling last cycle than reported this board's own (recovery, flop state);
  // -1 when there is none (StrutNode::stall_rank_to_join()).
  int join_stall_rank = -1;
};

enum class RecoveryAction : std::uint8_t {
  kRoll,     // the pool's targets for (face, edge_rank)
  kNeutral,  // every muscle toward the neutral rest length
  kHold,     // gave up: hold where the muscles are
};

struct RecoveryDecision {
  RecoveryAction action = RecoveryAction::kRoll;
  int edge_rank = 0;         // kRoll: 0 the best edge toward the goal, 1 the next best, ...
  int adopt_face = kNoFace;  // a face: take this face as the estimate (a guess), then roll from it
  constexpr bool operator==(const RecoveryDecision&) const = default;
};

class RecoverySupervisor {
 public:
  explicit RecoverySupervisor(const RecoveryConfig& config) : config_(config) {}

  RecoveryDecision update(const RecoveryInputs& in);
  // Host clear_faults: forget a give-up and any recovery in progress.
  void reset();

  RecoveryKind kind() const { return kind_; }
  bool gave_up() const { return gave_up_; }
  int attempt() const { return attempt_; }
  const RecoveryCounters& counters() const { return counters_; }

 private:
  RecoveryDecision start(const RecoveryInputs& in);
  RecoveryDecision guess(int index);
  RecoveryDecision step_guess(const RecoveryInputs& in);
  RecoveryDecision step_stall(const RecoveryInputs& in);
  // The stalled-flop recovery's roll for attempt_.
  RecoveryDecision roll_attempt() const;
  // The stalled-flop bounds, counted from since_us at the latest.
  bool stalled(std::uint64_t since_us, std::uint64_t now_us) const;
  // Counts the robot falling back onto its named face from one of the face's edges.
  void note_fallback(const RecoveryInputs& in);
  // Tracks the face estimate's changes; true when it is back on the face it left, after being
  // unknown for flop_return_unknown_us with no other face between: that flop failed.
  bool note_face_change(const RecoveryInputs& in);
  // A failed flop: the stalled-flop recovery's next edge at once (no release), or give up.
  RecoveryDecision retry_next_edge(const RecoveryInputs& in);
  // A stalled-flop attempt that left its face succeeded when the robot lands on another one.
  void judge_left_stall(const RecoveryInputs& in, bool returned);
  void finish(bool succeeded);
  RecoveryDecision give_up(int face);
  // The stalled-flop attempt on in.face that rolls edge rank `rank`, joined from where this
  // board is (see join_stall_rank).
  RecoveryDecision join_stall(const RecoveryInputs& in, int rank);
  // Rolling the stalled-flop attempt on `face` whose edge is `rank` already.
  bool rolls_attempt(int face, int rank) const;

  RecoveryConfig config_;
  RecoveryKind kind_ = RecoveryKind::kNone;
  bool gave_up_ = false;
  int gave_up_face_ = kNoFace;
  int attempt_ = 0;
  std::uint64_t phase_start_us_ = 0;
  bool releasing_ = false;  // stalled flop: in the release phase before attempt_'s edge
  int stall_face_ = kNoFace;
  int stall_edges_ = 0;
  std::array<std::int8_t, topo::kFaces> candidates_{};
  int candidate_count_ = 0;
  std::uint32_t candidate_mask_ = 0;
  bool guess_taken_ = false;  // the estimate has been this attempt's guess
  bool off_rest_ = false;     // unknown since off_rest_since_us_, after the guess was taken
  std::uint64_t off_rest_since_us_ = 0;

  int last_face_ = kNoFace;
  bool seen_face_ = false;
  std::uint64_t face_since_us_ = 0;
  std::uint64_t settled_since_us_ = 0;  // on this face with the drives settled since
  bool was_settled_ = false;
  int fallback_face_ = kNoFace;  // a brief unknown between two cycles on it does not reset this
  bool lifted_ = false;          // an endcap of fallback_face_ is off the ground
  int fallbacks_ = 0;
  int left_face_ = kNoFace;  // the last face the estimate left
  std::uint64_t left_at_us_ = 0;
  int returns_ = 0;             // failed flops from left_face_ in a row
  int stall_left_attempt_ = 0;  // the stalled-flop attempt that left stall_face_, until judged
  bool unknown_tracked_ = false;
  std::uint64_t unknown_since_us_ = 0;
  RecoveryCounters counters_{};
};

}  // namespace sb::fw
