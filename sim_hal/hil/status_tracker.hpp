#pragma once
// What the virtual robot knows about the six boards: their latest status frames, which of them are
// alive, and when they went missing or came back.
//
// The tracker is a measuring instrument, so a forged status frame (a garbage storm, a broken node)
// must not pass for a board's: a frame is taken only when its sequence continues the board's
// (last + 1 .. last + kMaxSequenceGap, allowing a few lost frames), and a board that restarted is
// followed again only after two frames with consecutive sequences. A random frame continues a
// sequence with odds of about 1 in 85, and two in a row about 1 in 65,000.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "firmware/protocol/messages.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::sim::hil {

struct AliveEvent {
  double time_s = 0.0;  // run time (since the server armed)
  int strut = 0;
  bool alive = false;
};

struct StrutRecord {
  bool heard = false;  // ever taken a status frame
  std::uint64_t last_rx_us = 0;
  fw::proto::StrutStatusMsg last{};
  std::uint64_t frames = 0;             // status frames taken
  std::uint64_t rejected_sequence = 0;  // frames on this strut's id that did not continue it
  std::uint64_t stale_reports = 0;      // taken frames with kFaultStaleContacts, since armed
  std::uint8_t fault_history = 0;       // every fault bit reported since armed
  int went_missing = 0;                 // alive -> missing transitions since armed
  int rejoined = 0;                     // missing -> alive transitions since armed
};

class StatusTracker {
 public:
  static constexpr int kMaxSequenceGap = 3;

  explicit StatusTracker(std::uint64_t alive_timeout_us) : alive_timeout_us_(alive_timeout_us) {}

  // A decoded status frame received at now_us; false when it was not taken.
  bool on_status(const fw::proto::StrutStatusMsg& msg, std::uint64_t now_us);

  // Once per server cycle: updates alive flags and records transitions (after arm()).
  void update(std::uint64_t now_us, double run_time_s);
  // From now on history (faults, stale reports, alive events) counts.
  void arm();

  bool alive(int strut) const { return alive_[static_cast<std::size_t>(strut)]; }
  int alive_count() const;
  const StrutRecord& record(int strut) const { return records_[static_cast<std::size_t>(strut)]; }
  const std::vector<AliveEvent>& events() const { return events_; }

 private:
  std::uint64_t alive_timeout_us_;
  bool armed_ = false;
  std::array<StrutRecord, topo::kRods> records_{};
  std::array<bool, topo::kRods> alive_{};
  std::array<bool, topo::kRods> reported_{};  // alive as last recorded in events_
  // A sequence seen that did not continue the board's: the next frame may confirm it.
  std::array<std::optional<std::uint8_t>, topo::kRods> candidate_{};
  std::vector<AliveEvent> events_;
};

}  // namespace sb::sim::hil
