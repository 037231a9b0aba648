#pragma once
// A CanPort that counts what passes through it, for strut-fw's final statistics; everything else
// goes straight to the port underneath.
#include <cstdint>

#include "hal/can_port.hpp"

namespace sb::fw::app {

class CountingCanPort final : public hal::CanPort {
 public:
  explicit CountingCanPort(hal::CanPort& port) : port_(port) {}

  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t timeout_us) override {
    const hal::CanStatus st = port_.send(frame, timeout_us);
    if (st == hal::CanStatus::kOk) {
      ++tx_frames_;
    } else {
      ++tx_failures_;
    }
    return st;
  }
  hal::CanStatus poll(hal::CanFrame& out) override {
    const hal::CanStatus st = port_.poll(out);
    if (st == hal::CanStatus::kOk) ++rx_frames_;
    return st;
  }
  bool set_filters(std::span<const hal::CanFilter> filters) override {
    return port_.set_filters(filters);
  }
  hal::CanErrorCounters error_counters() const override { return port_.error_counters(); }

  std::uint64_t tx_frames() const { return tx_frames_; }
  std::uint64_t tx_failures() const { return tx_failures_; }
  std::uint64_t rx_frames() const { return rx_frames_; }

 private:
  hal::CanPort& port_;
  std::uint64_t tx_frames_ = 0;
  std::uint64_t tx_failures_ = 0;
  std::uint64_t rx_frames_ = 0;
};

}  // namespace sb::fw::app
