#include "firmware/control/recovery.hpp"

#include <utility>

#include "firmware/control/flop_edge.hpp"
#include "firmware/state/contact_assembler.hpp"

namespace sb::fw {
namespace {

constexpr int index_of(RecoveryKind k) {
  return static_cast<int>(k);
}

bool reached(std::uint64_t since_us, std::uint64_t now_us, std::uint32_t bound_us) {
  return now_us >= since_us && now_us - since_us >= bound_us;
}

constexpr RecoveryDecision kRollBest{};
constexpr RecoveryDecision kNeutral{RecoveryAction::kNeutral, 0, kNoFace};
constexpr RecoveryDecision kHold{RecoveryAction::kHold, 0, kNoFace};

// The stalled-flop attempt whose edge is `rank`: attempts 1.. roll ranks 1..; the last attempt,
// number `edges`, the best edge (rank 0) again.
int attempt_of_rank(int face, int rank) {
  return rank == 0 ? topo::kFaceList[face].flop_edge_count() : rank;
}

}  // namespace

void RecoverySupervisor::reset() {
  const RecoveryCounters counters = counters_;
  *this = RecoverySupervisor(config_);
  counters_ = counters;
}

void RecoverySupervisor::finish(bool succeeded) {
  if (succeeded) ++counters_.succeeded[index_of(kind_)];
  kind_ = RecoveryKind::kNone;
  attempt_ = 0;
  releasing_ = false;
  candidate_count_ = 0;
  candidate_mask_ = 0;
}

RecoveryDecision RecoverySupervisor::give_up(int face) {
  ++counters_.gave_up[index_of(kind_)];
  gave_up_ = true;
  gave_up_face_ = face;
  return kHold;
}

RecoveryDecision RecoverySupervisor::guess(int index) {
  return {RecoveryAction::kRoll, 0, candidates_[index]};
}

RecoveryDecision RecoverySupervisor::start(const RecoveryInputs& in) {
  const std::uint32_t fitting = in.have_word ? faces_fitting(in.contacts, in.known) : 0u;
  attempt_ = 1;
  phase_start_us_ = in.now_us;
  guess_taken_ = false;
  off_rest_ = false;
  candidate_count_ = 0;
  candidate_mask_ = fitting;
  for (int f = 0; f < topo::kFaces; ++f) {
    if (((fitting >> f) & 1u) != 0) candidates_[candidate_count_++] = static_cast<std::int8_t>(f);
  }
  if (candidate_count_ < 2) {
    // No face fits (or one, which the face rule would already have named).
    kind_ = RecoveryKind::kFacelessRest;
    candidate_count_ = 0;
    candidate_mask_ = 0;
    ++counters_.started[index_of(kind_)];
    return kNeutral;
  }
  kind_ = in.known == kAllNodesMask ? RecoveryKind::kTwoFaceRest : RecoveryKind::kAmbiguousFace;
  ++counters_.started[index_of(kind_)];
  // Best flop edge toward the goal first; the insertion keeps the lower face first on equal
  // scores, so every board orders the same candidates the same way.
  std::array<float, topo::kFaces> score{};
  for (int i = 0; i < candidate_count_; ++i) {
    score[i] = rank_flop_slots(candidates_[i], in.goal_body).best_cos;
    for (int j = i; j > 0 && score[j] > score[j - 1]; --j) {
      std::swap(score[j], score[j - 1]);
      std::swap(candidates_[j], candidates_[j - 1]);
    }
  }
  return guess(0);
}

RecoveryDecision RecoverySupervisor::step_guess(const RecoveryInputs& in) {
  if (in.face != kNoFace && ((candidate_mask_ >> in.face) & 1u) == 0) {
    finish(true);  // the robot rolled off the rest onto a face of its own
    return kRollBest;
  }
  if (in.face == candidates_[attempt_ - 1]) guess_taken_ = true;
  if (in.face != kNoFace) {
    off_rest_ = false;
  } else if (guess_taken_ && !off_rest_) {
    off_rest_ = true;
    off_rest_since_us_ = in.now_us;
  }
  if (reached(phase_start_us_, in.now_us, config_.guess_timeout_us)) {
    if (off_rest_) {
      // The guess was taken and the robot has left the rest since: a flop in progress is not cut
      // short. If no face follows within the unknown bound the robot is off the rest but on no
      // face; the faceless-rest recovery takes over from there.
      if (!reached(off_rest_since_us_, in.now_us, config_.unknown_rest_timeout_us)) {
        return guess(attempt_ - 1);
      }
      finish(false);  // off the rest but onto no face: not a success, not given up either
      return kRollBest;
    }
    if (attempt_ >= candidate_count_) return give_up(in.face);
    ++attempt_;
    phase_start_us_ = in.now_us;
    guess_taken_ = false;
    return guess(attempt_ - 1);
  }
  // The estimate can lose the guess (the contacts moved under it), or not take it in the cycle it
  // was made (a flickering contact had the debouncer start over): take it again.
  if (in.face != candidates_[attempt_ - 1]) return guess(attempt_ - 1);
  return kRollBest;
}

RecoveryDecision RecoverySupervisor::roll_attempt() const {
  // Attempts 1.. take the next best edges, the last attempt the best one again.
  return {RecoveryAction::kRoll, attempt_ < stall_edges_ ? attempt_ : 0, kNoFace};
}

bool RecoverySupervisor::stalled(std::uint64_t since_us, std::uint64_t now_us) const {
  const std::uint64_t settled_from = since_us > settled_since_us_ ? since_us : settled_since_us_;
  return (was_settled_ && reached(settled_from, now_us, config_.flop_timeout_us)) ||
         reached(since_us, now_us, config_.flop_hard_timeout_us) ||
         fallbacks_ >= config_.flop_fallbacks;
}

void RecoverySupervisor::note_fallback(const RecoveryInputs& in) {
  if (in.face == kNoFace) return;
  if (in.face != fallback_face_) {
    fallback_face_ = in.face;
    lifted_ = false;
    fallbacks_ = 0;
  }
  if (!in.have_word) return;
  // A silent strut's endcaps count as down: only what is known can show a lift.
  const unsigned face_known = topo::face_node_mask(in.face) & in.known;
  if ((in.contacts & face_known) != face_known) {
    lifted_ = true;
  } else if (lifted_) {
    lifted_ = false;
    ++fallbacks_;
  }
}

RecoveryDecision RecoverySupervisor::step_stall(const RecoveryInputs& in) {
  if (in.face == kNoFace) {
    // Off the face: a flop under way, or one that failed. The normal rules take over (a faceless
    // rest may follow), and where the robot lands judges the attempt (judge_left_stall()).
    stall_left_attempt_ = attempt_;
    unknown_tracked_ = true;
    unknown_since_us_ = in.now_us;
    kind_ = RecoveryKind::kNone;
    attempt_ = 0;
    releasing_ = false;
    return kRollBest;
  }
  if (in.face != stall_face_) {
    finish(true);  // a flop: whatever the robot landed on is the normal rules' again
    return kRollBest;
  }
  if (releasing_) {
    if (!reached(phase_start_us_, in.now_us, config_.release_us)) return kNeutral;
    releasing_ = false;
    phase_start_us_ = in.now_us;
    fallbacks_ = 0;
  } else if (stalled(phase_start_us_, in.now_us)) {
    if (attempt_ >= stall_edges_) return give_up(in.face);
    ++attempt_;
    releasing_ = true;
    phase_start_us_ = in.now_us;
    return kNeutral;
  }
  return roll_attempt();
}

bool RecoverySupervisor::note_face_change(const RecoveryInputs& in) {
  if (seen_face_ && in.face == last_face_) return false;
  bool returned = false;
  if (seen_face_) {
    if (last_face_ != kNoFace) {
      left_face_ = last_face_;
      left_at_us_ = in.now_us;
    }
    if (in.face != kNoFace && in.face != left_face_) {
      returns_ = 0;
    } else if (in.face != kNoFace && last_face_ == kNoFace) {
      returned = reached(left_at_us_, in.now_us, config_.flop_return_unknown_us);
    }
  }
  if (in.face != kNoFace) unknown_tracked_ = false;
  seen_face_ = true;
  last_face_ = in.face;
  face_since_us_ = in.now_us;
  settled_since_us_ = in.now_us;
  return returned;
}

void RecoverySupervisor::judge_left_stall(const RecoveryInputs& in, bool returned) {
  if (stall_left_attempt_ == 0 || in.face == kNoFace) return;
  if (in.face == stall_face_) {
    // Back after a moment: the attempt ended, neither succeeded nor failed, and the normal rules
    // roll on (a new stall restarts from the best edge). A return is a failed attempt: kept for
    // retry_next_edge().
    if (!returned) stall_left_attempt_ = 0;
    return;
  }
  ++counters_.succeeded[index_of(RecoveryKind::kStalledFlop)];  // it left the face for another
  stall_left_attempt_ = 0;
}

RecoveryDecision RecoverySupervisor::retry_next_edge(const RecoveryInputs& in) {
  if (kind_ == RecoveryKind::kFacelessRest) finish(true);  // it did put the robot on a face
  if (kind_ == RecoveryKind::kStalledFlop && stall_face_ == in.face) {
    ++attempt_;
  } else if (stall_left_attempt_ > 0 && stall_face_ == in.face) {
    // Back from an attempt that left the face: the same recovery, its next attempt.
    kind_ = RecoveryKind::kStalledFlop;
    attempt_ = stall_left_attempt_ + 1 > returns_ ? stall_left_attempt_ + 1 : returns_;
  } else {
    kind_ = RecoveryKind::kStalledFlop;
    ++counters_.started[index_of(kind_)];
    stall_face_ = in.face;
    stall_edges_ = topo::kFaceList[in.face].flop_edge_count();
    attempt_ = returns_;
  }
  stall_left_attempt_ = 0;
  if (attempt_ > stall_edges_) return give_up(in.face);
  releasing_ = false;
  phase_start_us_ = in.now_us;
  fallbacks_ = 0;
  return roll_attempt();
}

bool RecoverySupervisor::rolls_attempt(int face, int rank) const {
  return kind_ == RecoveryKind::kStalledFlop && stall_face_ == face && !releasing_ &&
         attempt_ == attempt_of_rank(face, rank);
}

RecoveryDecision RecoverySupervisor::join_stall(const RecoveryInputs& in, int rank) {
  const int edges = topo::kFaceList[in.face].flop_edge_count();
  if (kind_ != RecoveryKind::kStalledFlop || stall_face_ != in.face) {
    // A faceless rest that has a face now did its job; anything else ends unjudged.
    if (kind_ != RecoveryKind::kNone) finish(kind_ == RecoveryKind::kFacelessRest);
    kind_ = RecoveryKind::kStalledFlop;
    ++counters_.started[index_of(kind_)];
    stall_face_ = in.face;
    stall_edges_ = edges;
  }
  attempt_ = attempt_of_rank(in.face, rank);
  releasing_ = false;
  phase_start_us_ = in.now_us;
  fallbacks_ = 0;
  stall_left_attempt_ = 0;
  return roll_attempt();
}

RecoveryDecision RecoverySupervisor::update(const RecoveryInputs& in) {
  const bool returned = note_face_change(in);
  if (returned) ++returns_;
  judge_left_stall(in, returned);
  note_fallback(in);
  // Settled time runs from the first settled sample on this face.
  if (!in.drives_settled) {
    was_settled_ = false;
  } else if (!was_settled_) {
    was_settled_ = true;
    if (settled_since_us_ < in.now_us) settled_since_us_ = in.now_us;
  }
  if (!config_.enabled) return kRollBest;
  if (gave_up_) {
    if (in.face == gave_up_face_) return kHold;
    gave_up_ = false;
    finish(false);
  }
  if (!in.may_recover) {
    // Missing or stale data: the faults hold the robot; a recovery cannot be judged on it.
    if (kind_ != RecoveryKind::kNone) finish(false);
    unknown_tracked_ = false;
    face_since_us_ = in.now_us;
    settled_since_us_ = in.now_us;
    return kRollBest;
  }
  const bool retry =
      returned && (kind_ == RecoveryKind::kNone || kind_ == RecoveryKind::kFacelessRest ||
                   kind_ == RecoveryKind::kStalledFlop);
  if (retry) return retry_next_edge(in);
  if (in.join_stall_rank >= 0 && in.face != kNoFace &&
      !rolls_attempt(in.face, in.join_stall_rank)) {
    return join_stall(in, in.join_stall_rank);
  }
  switch (kind_) {
    case RecoveryKind::kNone:
      break;
    case RecoveryKind::kFacelessRest:
      if (in.face != kNoFace) {
        finish(true);
        return kRollBest;
      }
      if (reached(phase_start_us_, in.now_us, config_.neutral_timeout_us)) return give_up(in.face);
      return kNeutral;
    case RecoveryKind::kTwoFaceRest:
    case RecoveryKind::kAmbiguousFace:
      return step_guess(in);
    case RecoveryKind::kStalledFlop:
      return step_stall(in);
  }

  if (in.face == kNoFace) {
    if (!unknown_tracked_) {
      unknown_tracked_ = true;
      unknown_since_us_ = in.now_us;
    }
    if (reached(unknown_since_us_, in.now_us, config_.unknown_rest_timeout_us)) {
      unknown_tracked_ = false;
      return start(in);
    }
    return kRollBest;
  }
  unknown_tracked_ = false;
  if (stalled(face_since_us_, in.now_us)) {
    kind_ = RecoveryKind::kStalledFlop;
    ++counters_.started[index_of(kind_)];
    stall_face_ = in.face;
    stall_edges_ = topo::kFaceList[in.face].flop_edge_count();
    attempt_ = 1;
    releasing_ = true;
    fallbacks_ = 0;
    phase_start_us_ = in.now_us;
    return kNeutral;
  }
  return kRollBest;
}

}  // namespace sb::fw
