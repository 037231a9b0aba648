#include "tools/cli/hil_monitor.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <ctime>
#include <span>
#include <stdexcept>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "sim_hal/bus/frame_bits.hpp"

namespace sb::cli {
namespace {

// Enough for about a second of a saturated bus, so a descheduled monitor loses nothing.
constexpr int kMonitorRcvbuf_bytes = 8 << 20;
constexpr std::size_t kLogBuffer_bytes = 1 << 20;

std::int64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

}  // namespace

BusMonitor::BusMonitor(const std::string& iface, const std::string& candump_path) : iface_(iface) {
  hal::SocketCanOptions options;
  options.rcvbuf_bytes = kMonitorRcvbuf_bytes;
  hal::SocketCanOpenResult r = hal::SocketCanPort::open(iface.c_str(), options);
  if (!r.port) throw std::runtime_error(std::string("bus monitor: ") + r.error.message());
  port_ = std::move(r.port);
  // candump -L stamps are wall-clock; the port's are monotonic.
  realtime_minus_monotonic_us_ = realtime_us() - static_cast<std::int64_t>(hal::monotonic_now_us());
  if (!candump_path.empty()) {
    log_ = std::fopen(candump_path.c_str(), "w");
    if (log_ == nullptr) {
      throw std::runtime_error(candump_path + ": cannot open for writing: " + std::strerror(errno));
    }
    std::setvbuf(log_, nullptr, _IOFBF, kLogBuffer_bytes);
  }
  rx_.resize(hal::SocketCanPort::kBatchFrames);
}

BusMonitor::~BusMonitor() {
  if (log_ != nullptr) std::fclose(log_);
}

void BusMonitor::log(const hal::CanFrame& f) {
  const std::int64_t t_us =
      static_cast<std::int64_t>(f.timestamp_us) + realtime_minus_monotonic_us_;
  std::array<char, 2 * hal::kMaxDataBytes + 1> data{};
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::size_t dlc = std::min<std::size_t>(f.dlc, hal::kMaxDataBytes);
  for (std::size_t i = 0; i < dlc; ++i) {
    data[2 * i] = kHex[f.data[i] >> 4];
    data[2 * i + 1] = kHex[f.data[i] & 0xF];
  }
  data[2 * dlc] = '\0';
  if (std::fprintf(log_, "(%" PRId64 ".%06" PRId64 ") %s %03X#%s\n", t_us / 1'000'000,
                   t_us % 1'000'000, iface_.c_str(), static_cast<unsigned>(f.id),
                   data.data()) < 0) {
    log_failed_ = true;
  }
}

void BusMonitor::drain() {
  // Bounded: a storm far beyond the bus's capacity still lets the caller's loop run.
  for (int b = 0; b < 64; ++b) {
    const hal::CanBatchResult r = port_->recv_batch(std::span(rx_));
    for (std::size_t i = 0; i < r.frames; ++i) {
      const hal::CanFrame& f = rx_[i];
      ++counts_.frames;
      counts_.bits += static_cast<std::uint64_t>(sim::can_frame_bits_on_wire(f));
      const fw::proto::MessageDesc* m = fw::proto::find_message(f.id);
      if (m != nullptr) {
        ++counts_.by_message[static_cast<std::size_t>(m->key)];
      } else {
        ++counts_.not_in_table;
      }
      if (log_ != nullptr) log(f);
    }
    if (r.frames < rx_.size()) break;
  }
  counts_.overruns = port_->error_counters().rx_overruns;
}

bool BusMonitor::finish() {
  if (log_ == nullptr) return true;
  const bool ok = std::fflush(log_) == 0 && !log_failed_;
  return ok;
}

}  // namespace sb::cli
