#pragma once
// The CAN port a board sees: non-blocking receive, send with a bounded wait, id/mask acceptance
// filters and error counters. Implemented by SocketCAN (real or vcan) and by the in-process bus.
#include <cstdint>
#include <span>

#include "hal/can_frame.hpp"

namespace sb::hal {

// Accept a frame when (frame.id & mask) == (id & mask).
struct CanFilter {
  std::uint16_t id = 0;
  std::uint16_t mask = 0;
};

enum class CanStatus : std::uint8_t {
  kOk,
  kWouldBlock,  // nothing to receive / transmit queue full and the wait ran out
  kBusOff,      // the controller left the bus
  kDown,        // the interface is down or gone
  kError,       // any other failure; see error counters
};

struct CanErrorCounters {
  std::uint32_t tx_dropped = 0;    // frames the port could not send in time
  std::uint32_t rx_overruns = 0;   // frames lost because the receiver fell behind
  std::uint32_t error_frames = 0;  // error frames reported by the controller
  std::uint32_t bus_off = 0;       // times the controller went bus-off
};

inline constexpr std::size_t kMaxCanFilters = 16;

// The most received frames a port holds between two cycles: above SocketCAN's default receive
// buffer (about 200 frames), so a board that drains this many a cycle drains all a socket queues.
inline constexpr std::size_t kRxQueueFrames = 256;

// How many frames a batch call moved, and how it ended (kOk, or why it stopped early).
struct CanBatchResult {
  std::size_t frames = 0;
  CanStatus status = CanStatus::kOk;
};

class CanPort {
 public:
  virtual ~CanPort() = default;
  // Sends one frame, waiting at most timeout_us for room in the transmit queue (0: do not wait).
  virtual CanStatus send(const CanFrame& frame, std::uint32_t timeout_us) = 0;
  // Takes one received frame if there is one; never blocks.
  virtual CanStatus poll(CanFrame& out) = 0;
  // Replaces the acceptance filters (at most kMaxCanFilters); an empty list accepts everything.
  virtual bool set_filters(std::span<const CanFilter> filters) = 0;
  virtual CanErrorCounters error_counters() const = 0;
};

// A port that also moves many frames per call (SocketCAN's sendmmsg/recvmmsg), for a process that
// batches a cycle's traffic (strut-fw's BatchedCanPort). Every valid frame a send does not put on
// the bus counts in error_counters().tx_dropped, whatever the reason (full queue, interface down,
// bus-off, a failing call); a frame that is not a classic 11-bit frame is kError, uncounted.
class CanBatchPort : public CanPort {
 public:
  // Sends frames in order with one timeout_us budget for the whole batch; frames says how many
  // went out, status why the rest did not.
  virtual CanBatchResult send_batch(std::span<const CanFrame> frames, std::uint32_t timeout_us) = 0;
  // Takes up to out.size() queued frames without blocking; kOk, or kWouldBlock when none was.
  virtual CanBatchResult recv_batch(std::span<CanFrame> out) = 0;
};

}  // namespace sb::hal
