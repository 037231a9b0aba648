#pragma once
// Checks a frame passes where it enters a board (docs/ARCHITECTURE.md, "Receive discipline"):
// its sender's sequence and its class's rate. Each bound comes from the CAN map's periods.
//
// Sequence (per sender, 8 bits): the next number is taken; a jump (frames lost) is counted and
// taken; a repeat (a duplicated frame, or a second node using the sender's id) is counted and not
// taken; a number up to kSequenceBehindWindow behind the last is an older frame than the one
// taken (late, replayed) and is counted and not taken. Further behind is a sender that restarted:
// counted as a jump and taken, so a rebooted board is followed again within that window's frames.
//
// Rate (per class): at most max_frames in a window of period_us that starts at the first frame
// after the last window; the extra ones are counted (by the caller) and not taken.
#include <cstdint>

#include "firmware/command/signed_command.hpp"
#include "firmware/common/freshness.hpp"
#include "firmware/protocol/message_table.hpp"

namespace sb::fw {

constexpr std::uint64_t period_us(proto::MsgId id) {
  return std::uint64_t{proto::message(id).period_ms} * 1000u;
}

inline constexpr std::uint64_t kStatusPeriod_us = period_us(proto::MsgId::kStrutStatus);
inline constexpr std::uint64_t kGoalPeriod_us = period_us(proto::MsgId::kGoal);
// The navigator sends one goal a period; a second allows for its timing jitter. More is a flood
// that could steer the robot faster than any navigator does.
inline constexpr int kGoalFramesPerPeriod = 2;
// A signed command is at most kMaxCommandFrames frames sent in one burst; two hosts' whole commands
// may land in one status period (one cycle). More is a flood aimed at the signature checks.
inline constexpr int kCommandFramesPerCycle = 2 * command::kMaxCommandFrames;
// A pool query is one frame, answered over the next cycles from a summary (upload_server.hpp);
// a host sends one and repeats it only after a timeout. Two hosts' in one status period (one
// cycle) are allowed; more is a flood.
inline constexpr int kPoolQueryFramesPerCycle = 2;
// Older than this many numbers behind the last: the sender restarted. At the status period, the
// window is 160 ms of a rebooted board's frames.
inline constexpr int kSequenceBehindWindow = 16;
static_assert(kStatusPeriod_us > 0 && kGoalPeriod_us > 0, "periodic frames need a period");

enum class SeqVerdict : std::uint8_t { kNext, kJump, kRepeat, kBehind };

struct SequenceCounters {
  std::uint32_t jumps = 0;
  std::uint32_t repeats = 0;
  std::uint32_t behind = 0;  // older than the last taken: not taken
  constexpr std::uint32_t not_taken() const { return repeats + behind; }
};

class SequenceCheck {
 public:
  // A frame's number against the last taken one; the first frame heard is kNext.
  constexpr SeqVerdict classify(std::uint8_t sequence) const {
    if (!heard_) return SeqVerdict::kNext;
    const int gap = static_cast<std::uint8_t>(sequence - last_);
    if (gap == 0) return SeqVerdict::kRepeat;
    if (gap >= 256 - kSequenceBehindWindow) return SeqVerdict::kBehind;
    return gap > 1 ? SeqVerdict::kJump : SeqVerdict::kNext;
  }
  static constexpr bool taken(SeqVerdict v) {
    return v == SeqVerdict::kNext || v == SeqVerdict::kJump;
  }
  static constexpr void count(SeqVerdict v, SequenceCounters& counters) {
    if (v == SeqVerdict::kRepeat) ++counters.repeats;
    if (v == SeqVerdict::kBehind) ++counters.behind;
    if (v == SeqVerdict::kJump) ++counters.jumps;
  }
  // The frame was taken: the next one is checked against it.
  constexpr void take(std::uint8_t sequence) {
    heard_ = true;
    last_ = sequence;
  }
  // Classifies, counts, and takes the number when the verdict takes the frame.
  SeqVerdict on(std::uint8_t sequence, SequenceCounters& counters) {
    const SeqVerdict v = classify(sequence);
    count(v, counters);
    if (taken(v)) take(sequence);
    return v;
  }

 private:
  bool heard_ = false;
  std::uint8_t last_ = 0;
};

class RateLimit {
 public:
  constexpr RateLimit(std::uint64_t period_us, int max_frames)
      : period_us_(period_us), max_frames_(max_frames) {}
  // Whether a frame received at rx_us is within the rate.
  bool take(std::uint64_t rx_us) {
    if (count_ == 0 || !fresh(window_us_, rx_us, period_us_ - 1)) {
      window_us_ = rx_us;
      count_ = 0;
    }
    if (count_ >= max_frames_) return false;
    ++count_;
    return true;
  }

 private:
  std::uint64_t period_us_;
  int max_frames_;
  std::uint64_t window_us_ = 0;
  int count_ = 0;
};

}  // namespace sb::fw
