#pragma once
// The unfiltered listener of `hil run`: sees every frame on the bus (the server's, the boards',
// a storm's), counts them by message and by exact on-wire bits for the bus load, and writes them
// as a `candump -L` log. It sleeps between drains and takes frames in recvmmsg batches, so it
// costs a syscall or two per 10 ms rather than one per frame.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "firmware/protocol/message_table.hpp"
#include "hal/can_frame.hpp"

namespace sb::hal {
class SocketCanPort;
}

namespace sb::cli {

struct MonitorCounts {
  std::uint64_t frames = 0;
  std::uint64_t bits = 0;
  std::array<std::uint64_t, fw::proto::kMessageCount> by_message{};
  std::uint64_t not_in_table = 0;
  std::uint32_t overruns = 0;  // frames the kernel dropped because the monitor fell behind
};

class BusMonitor {
 public:
  // candump_path empty: no log. Throws std::runtime_error (one line) when the bus or the log
  // cannot be opened.
  BusMonitor(const std::string& iface, const std::string& candump_path);
  ~BusMonitor();
  BusMonitor(const BusMonitor&) = delete;
  BusMonitor& operator=(const BusMonitor&) = delete;

  // Takes everything queued.
  void drain();
  // Flushes the log; false when writing failed.
  bool finish();

  const MonitorCounts& counts() const { return counts_; }

 private:
  void log(const hal::CanFrame& f);

  std::string iface_;
  std::unique_ptr<hal::SocketCanPort> port_;
  std::FILE* log_ = nullptr;
  bool log_failed_ = false;
  std::int64_t realtime_minus_monotonic_us_ = 0;
  std::vector<hal::CanFrame> rx_;
  MonitorCounts counts_;
};

}  // namespace sb::cli
