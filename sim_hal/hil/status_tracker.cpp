#include "sim_hal/hil/status_tracker.hpp"

#include "firmware/common/freshness.hpp"
#include "firmware/safety/fault_word.hpp"

namespace sb::sim::hil {
namespace {

// Distance from `from` forward to `to` in 8-bit sequence space.
int forward_gap(std::uint8_t from, std::uint8_t to) {
  return static_cast<std::uint8_t>(to - from);
}

}  // namespace

bool StatusTracker::on_status(const fw::proto::StrutStatusMsg& msg, std::uint64_t now_us) {
  if (msg.strut < 0 || msg.strut >= topo::kRods) return false;
  const auto s = static_cast<std::size_t>(msg.strut);
  StrutRecord& r = records_[s];
  const bool following = r.heard && alive_[s];
  bool take = false;
  if (following) {
    const int gap = forward_gap(r.last.sequence, msg.sequence);
    take = gap >= 1 && gap <= kMaxSequenceGap;
  }
  if (!take) {
    // Not the followed sequence: a restarted board, or a forgery. Two in a row decide.
    if (candidate_[s] && forward_gap(*candidate_[s], msg.sequence) == 1) {
      take = true;
    } else {
      candidate_[s] = msg.sequence;
      if (following) ++r.rejected_sequence;
      return false;
    }
  }
  candidate_[s].reset();
  r.heard = true;
  r.last = msg;
  r.last_rx_us = now_us;
  ++r.frames;
  alive_[s] = true;  // update() decides when it stops being
  if (armed_) {
    r.fault_history = static_cast<std::uint8_t>(r.fault_history | msg.fault_word);
    if ((msg.fault_word & fw::kFaultStaleContacts) != 0) ++r.stale_reports;
  }
  return true;
}

void StatusTracker::update(std::uint64_t now_us, double run_time_s) {
  for (int i = 0; i < topo::kRods; ++i) {
    const auto s = static_cast<std::size_t>(i);
    StrutRecord& r = records_[s];
    const bool now_alive = r.heard && fw::fresh(r.last_rx_us, now_us, alive_timeout_us_);
    if (armed_ && now_alive != reported_[s]) {
      events_.push_back({run_time_s, i, now_alive});
      if (now_alive) {
        ++r.rejoined;
      } else {
        ++r.went_missing;
      }
    }
    alive_[s] = now_alive;
    reported_[s] = now_alive;
  }
}

void StatusTracker::arm() {
  armed_ = true;
  reported_ = alive_;
}

int StatusTracker::alive_count() const {
  int n = 0;
  for (bool a : alive_) n += a ? 1 : 0;
  return n;
}

}  // namespace sb::sim::hil
