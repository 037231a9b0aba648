#pragma once
// hal::CanPort on a Linux SocketCAN raw socket: a real controller on a strut board, or vcan in HIL.
//
// - Only classic frames with 11-bit ids are delivered; extended, RTR and CAN FD frames are dropped
//   by the kernel filter or skipped, so they never reach the firmware.
// - Acceptance filters run in the kernel, so a process is not woken for frames it does not want.
// - Error frames are consumed and counted; a bus-off report makes poll()/recv_batch() say kBusOff.
// - Receive timestamps are the kernel's (SO_TIMESTAMP, taken when the frame reached the socket
//   layer), mapped from CLOCK_REALTIME onto CLOCK_MONOTONIC (monotonic_now_us()) through an offset
//   re-read every 50 ms of traffic and after a realtime step; they never decrease on one port.
//   Error of the mapping: half a clock read (sub-µs on a host, tens of µs under UML); a forward
//   realtime step of under 50 ms can show in the stamps until the next re-read.
// - Nothing allocates after open(); every call is non-blocking or bounded by its timeout.
// - Syscalls are what costs (about 30x more inside the UML vcan sandbox than on a host), so
//   send_batch()/recv_batch() move up to kBatchFrames frames per sendmmsg/recvmmsg.
// - A socket layer that refuses a CAN option with ENOPROTOOPT (qemu-user 7.2 translates no
//   SOL_CAN_RAW option and not SO_RXQ_OVFL, so a cross-built board image under emulation) still
//   opens, with what it lost in open()'s warning and missing(): no kernel filter -> the same
//   filters applied in take(); no error filter -> no error frames, so no bus-off report; no
//   SO_RXQ_OVFL -> rx_overruns stays 0; no SO_TIMESTAMP -> frames stamped when read. Loopback on
//   and own frames off are the kernel's defaults; asking for own frames where refused fails.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hal/can_port.hpp"
#include "hal/linux/open_error.hpp"

namespace sb::hal {

enum class CanOpenFailure : std::uint8_t {
  kNone,
  kBadName,          // empty or longer than IFNAMSIZ-1
  kNoKernelCan,      // socket(PF_CAN) is not supported by this kernel
  kNoSuchInterface,  // no network interface of that name
  kNotCan,           // the interface exists but is not a CAN interface
  kInterfaceDown,    // the interface is administratively down
  kSystem,           // any other failing call; see error.errno_value
};

struct SocketCanOptions {
  int rcvbuf_bytes = 0;  // 0: the kernel default (about 200 frames); raised past rmem_max as root
  int sndbuf_bytes = 0;  // 0: the kernel default
  bool receive_own_frames = false;  // a board never needs to read back what it sent itself
};

class SocketCanPort;

// Socket options the socket layer refused with ENOPROTOOPT (a bit each); see the fallbacks above.
enum CanMissingOption : std::uint8_t {
  kMissingFilter = 1u << 0,     // CAN_RAW_FILTER
  kMissingErrFilter = 1u << 1,  // CAN_RAW_ERR_FILTER
  kMissingLoopback = 1u << 2,   // CAN_RAW_LOOPBACK
  kMissingRecvOwn = 1u << 3,    // CAN_RAW_RECV_OWN_MSGS
  kMissingTimestamp = 1u << 4,  // SO_TIMESTAMP
  kMissingOverflow = 1u << 5,   // SO_RXQ_OVFL
};

struct SocketCanOpenResult {
  std::unique_ptr<SocketCanPort> port;  // null when opening failed
  CanOpenFailure failure = CanOpenFailure::kNone;
  OpenError error;
  OpenError warning;  // opened, but with refused options: one line naming them and the fallbacks
};

class SocketCanPort final : public CanBatchPort {
 public:
  static constexpr std::size_t kBatchFrames = 64;  // frames per sendmmsg/recvmmsg call

  // Opens a raw CAN socket bound to iface (e.g. "can0", "vcan0"). Non-blocking.
  static SocketCanOpenResult open(const char* iface, const SocketCanOptions& options = {});

  ~SocketCanPort() override;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // kOk; kWouldBlock when the queue stayed full for timeout_us; kBusOff when that happened while
  // the controller is bus-off; kDown when the interface is down or gone; kError for a frame that
  // is not a classic 11-bit frame (not counted: no bus was asked) or another failing call. Every
  // frame that was valid but not sent counts in tx_dropped.
  CanStatus send(const CanFrame& frame, std::uint32_t timeout_us) override;
  // kOk with a frame; kWouldBlock when none is queued; kBusOff once per bus-off report;
  // kDown once when the interface went down (the port works again when it comes back up).
  CanStatus poll(CanFrame& out) override;
  bool set_filters(std::span<const CanFilter> filters) override;
  CanErrorCounters error_counters() const override { return counters_; }

  // Sends frames in order, in sendmmsg calls, with one timeout_us budget for the whole batch.
  // frames says how many went out; the rest count in tx_dropped (interface down and failing
  // calls too), except an invalid frame, at which the batch stops with kError.
  CanBatchResult send_batch(std::span<const CanFrame> frames, std::uint32_t timeout_us) override;
  // Takes up to out.size() queued frames without blocking; kOk, or kWouldBlock when none was
  // queued. kBusOff when a bus-off report was among them and kDown as for poll(): out[0, frames)
  // then still holds every data frame taken (from a batch the kernel has already handed over).
  CanBatchResult recv_batch(std::span<CanFrame> out) override;

  // Waits up to timeout_us for something to read (a frame, or an error poll() will report).
  // kOk when readable, kWouldBlock when the time ran out.
  CanStatus wait_readable(std::uint32_t timeout_us) const;

  // For callers that wait on several descriptors with poll()/epoll.
  int fd() const { return fd_; }
  // True from a bus-off report until the controller reports it restarted.
  bool bus_off() const { return bus_off_; }
  // CanMissingOption bits: what the socket layer refused at open().
  std::uint8_t missing() const { return missing_; }

 private:
  struct Buffers;
  enum class Rx : std::uint8_t { kData, kBusOff, kConsumed };

  SocketCanPort(int fd, std::unique_ptr<Buffers> buffers, std::uint8_t missing);
  // Without a kernel filter (kMissingFilter): the filters set_filters() was given.
  bool accepted(std::uint16_t id) const;
  // Decodes message i of the receive buffers into out; refreshed: see to_monotonic_us().
  Rx take(std::size_t i, CanFrame& out, bool& refreshed);
  // Resets the buffers of messages [0, count) for a receive call.
  void prepare_rx(std::size_t count);
  void refresh_clock_offset();
  std::uint64_t to_monotonic_us(std::int64_t realtime_us, bool& refreshed);
  CanStatus wait_for_room(int send_errno, std::uint64_t deadline_us, std::uint32_t& backoff_us);

  int fd_ = -1;
  std::unique_ptr<Buffers> buffers_;
  std::uint8_t missing_ = 0;
  std::array<CanFilter, kMaxCanFilters> user_filters_{};
  std::size_t user_filter_count_ = 0;  // 0: accept every classic data frame
  CanErrorCounters counters_{};
  bool bus_off_ = false;
  std::int64_t realtime_minus_monotonic_us_ = 0;
  std::uint64_t last_timestamp_us_ = 0;
  std::uint64_t offset_sampled_us_ = 0;
};

}  // namespace sb::hal
