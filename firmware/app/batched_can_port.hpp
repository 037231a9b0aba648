#pragma once
// A CanPort over SocketCAN that moves frames in batches: one recvmmsg at the start of a cycle fills
// a receive ring that poll() then serves, and the frames a cycle sends go out in one sendmmsg at
// its end. A board then makes two or three system calls per cycle instead of one per frame — the
// difference between holding 100 Hz and not inside the one-CPU vcan sandbox. Also counts traffic
// for strut-fw's final statistics.
#include <array>
#include <cstdint>

#include "hal/can_port.hpp"
#include "hal/linux/socketcan_port.hpp"

namespace sb::fw::app {

class BatchedCanPort final : public hal::CanPort {
 public:
  explicit BatchedCanPort(hal::SocketCanPort& port) : port_(port) {}

  // Takes what the kernel has queued, as far as the ring has room.
  void begin_cycle();
  // Sends what the cycle queued; frames the bus did not take in time count as failures.
  void end_cycle(std::uint32_t timeout_us);

  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t timeout_us) override;
  hal::CanStatus poll(hal::CanFrame& out) override;
  bool set_filters(std::span<const hal::CanFilter> filters) override {
    return port_.set_filters(filters);
  }
  hal::CanErrorCounters error_counters() const override { return port_.error_counters(); }

  std::uint64_t tx_frames() const { return tx_frames_; }
  std::uint64_t tx_failures() const { return tx_failures_; }
  std::uint64_t rx_frames() const { return rx_frames_; }

 private:
  static constexpr std::size_t kRxCapacity = 256;
  static constexpr std::size_t kTxCapacity = 16;
  static constexpr std::size_t kRecvChunk = 64;

  hal::SocketCanPort& port_;
  std::array<hal::CanFrame, kRxCapacity> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  // A bus-off or interface-down report seen while batching, handed to the next poll().
  hal::CanStatus pending_status_ = hal::CanStatus::kOk;
  std::array<hal::CanFrame, kTxCapacity> tx_{};
  std::size_t tx_size_ = 0;
  std::uint64_t tx_frames_ = 0;
  std::uint64_t tx_failures_ = 0;
  std::uint64_t rx_frames_ = 0;
};

}  // namespace sb::fw::app
