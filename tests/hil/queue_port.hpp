#pragma once
// A CanPort for tests that feed a node frames by hand: poll() hands out `rx` in order, sends are
// taken and dropped.
#include <deque>
#include <span>

#include "hal/can_port.hpp"

namespace sb::test {

class QueuePort final : public hal::CanPort {
 public:
  hal::CanStatus send(const hal::CanFrame& /*frame*/, std::uint32_t /*timeout_us*/) override {
    return hal::CanStatus::kOk;
  }
  hal::CanStatus poll(hal::CanFrame& out) override {
    if (rx.empty()) return hal::CanStatus::kWouldBlock;
    out = rx.front();
    rx.pop_front();
    return hal::CanStatus::kOk;
  }
  bool set_filters(std::span<const hal::CanFilter> /*filters*/) override { return true; }
  hal::CanErrorCounters error_counters() const override { return {}; }
  std::deque<hal::CanFrame> rx;
};

}  // namespace sb::test
