#pragma once
// When strut-fw kicks its watchdog: at the start of a cycle, only when the cycle before it kept its
// schedule (the pacer counted no missed deadline: the step, the flush and the send all ended within
// a period), and at most once per interval. A hung step or a loop that keeps overrunning stops the
// kicks, and the watchdog restarts the board. The interval is a share of the watchdog's timeout,
// since one datagram or ioctl per 10 ms cycle is a system call that buys nothing.
#include <algorithm>
#include <cstdint>

#include "hal/watchdog.hpp"

namespace sb::fw::app {

// Most time between two kicks; a quarter of the watchdog's timeout when that is shorter.
inline constexpr std::uint64_t kMaxWatchdogKickInterval_us = 100'000;

constexpr std::uint64_t watchdog_kick_interval_us(std::uint64_t watchdog_timeout_us) {
  return watchdog_timeout_us == 0 ? kMaxWatchdogKickInterval_us
                                  : std::min(kMaxWatchdogKickInterval_us, watchdog_timeout_us / 4);
}

class WatchdogKicker {
 public:
  // watchdog may be null (no watchdog): then nothing is kicked or counted.
  WatchdogKicker(hal::Watchdog* watchdog, std::uint64_t interval_us)
      : watchdog_(watchdog), interval_us_(interval_us) {}

  // At the start of every cycle; previous_in_time: the cycle before this one kept its deadline.
  void on_cycle_start(std::uint64_t now_us, bool previous_in_time) {
    if (watchdog_ == nullptr) return;
    if (!previous_in_time) {
      ++withheld_;
      return;
    }
    if (kicked_ && now_us - last_kick_us_ < interval_us_) return;
    kicked_ = true;
    last_kick_us_ = now_us;
    if (watchdog_->kick()) {
      ++kicks_;
    } else {
      ++failed_kicks_;
    }
  }

  std::uint64_t kicks() const { return kicks_; }
  std::uint64_t failed_kicks() const { return failed_kicks_; }
  // Cycles after a late one, on which no kick was allowed.
  std::uint64_t withheld() const { return withheld_; }

 private:
  hal::Watchdog* watchdog_;
  std::uint64_t interval_us_;
  bool kicked_ = false;
  std::uint64_t last_kick_us_ = 0;
  std::uint64_t kicks_ = 0;
  std::uint64_t failed_kicks_ = 0;
  std::uint64_t withheld_ = 0;
};

}  // namespace sb::fw::app
