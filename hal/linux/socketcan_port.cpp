// The SocketCAN I/O paths: no allocation, no exceptions, every loop bounded by a count or a
// deadline.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_buffers.hpp"
#include "hal/linux/socketcan_port.hpp"

namespace sb::hal {

namespace {

// A bounded number of non-data frames (error, extended, RTR, FD) poll() steps over before it
// gives the control step back; the rest wait for the next poll().
constexpr int kMaxSkippedPerPoll = 32;
// ENOBUFS (the device queue is full) does not wake poll(), so it is retried after a short sleep
// that grows up to a frame-time-scale ceiling.
constexpr std::uint32_t kFirstBackoffUs = 50;
constexpr std::uint32_t kMaxBackoffUs = 1000;
// Safety net for the wait loops on top of their deadlines.
constexpr int kMaxWaits = 10'000;
// How often (in stamp time) the realtime->monotonic offset for receive stamps is re-read; NTP
// slewing of at most 500 ppm moves the offset by at most 25 µs in that time.
constexpr std::int64_t kOffsetRefreshUs = 50'000;
constexpr int kOffsetSamples = 3;
// Stamps running backwards by more than this mean realtime was stepped back (more than the
// mapping's own jitter, far less than any real clock step).
constexpr std::int64_t kBackwardStepUs = 1000;

bool is_down_errno(int err) {
  return err == ENETDOWN || err == ENODEV || err == ENXIO;
}
bool is_full_errno(int err) {
  return err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS;
}

bool to_kernel(const CanFrame& in, can_frame& out) {
  if (in.id > kMaxStandardId || in.dlc > kMaxDataBytes) return false;
  std::memset(&out, 0, sizeof out);
  out.can_id = in.id;
  out.len = in.dlc;
  std::memcpy(out.data, in.data.data(), in.dlc);
  return true;
}

std::uint64_t realtime_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

timespec to_timespec(std::uint64_t us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / 1'000'000u);
  ts.tv_nsec = static_cast<long>((us % 1'000'000u) * 1000u);
  return ts;
}

}  // namespace

CanStatus SocketCanPort::send(const CanFrame& frame, std::uint32_t timeout_us) {
  can_frame& cf = buffers_->frames[0];
  if (!to_kernel(frame, cf)) return CanStatus::kError;
  std::uint64_t deadline_us = 0;  // set at the first full queue: most sends never read the clock
  std::uint32_t backoff_us = kFirstBackoffUs;
  for (int attempt = 0; attempt < kMaxWaits; ++attempt) {
    const ssize_t n = write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) return CanStatus::kOk;
    const int err = n < 0 ? errno : EIO;
    if (err == EINTR) continue;
    if (is_down_errno(err) || !is_full_errno(err)) {
      ++counters_.tx_dropped;
      return is_down_errno(err) ? CanStatus::kDown : CanStatus::kError;
    }
    if (deadline_us == 0 && timeout_us != 0) deadline_us = monotonic_now_us() + timeout_us;
    const CanStatus waited = wait_for_room(err, deadline_us, backoff_us);
    if (waited != CanStatus::kOk) return waited;
  }
  ++counters_.tx_dropped;
  return CanStatus::kWouldBlock;
}

// Waits for the transmit queue to have room, or gives up at deadline_us (0: no wait at all).
// kOk means "try again"; anything else is the final status of the send, already counted.
CanStatus SocketCanPort::wait_for_room(int send_errno, std::uint64_t deadline_us,
                                       std::uint32_t& backoff_us) {
  const std::uint64_t now_us = deadline_us ? monotonic_now_us() : 0;
  if (deadline_us == 0 || now_us >= deadline_us) {
    ++counters_.tx_dropped;
    return bus_off_ ? CanStatus::kBusOff : CanStatus::kWouldBlock;
  }
  const std::uint64_t left_us = deadline_us - now_us;
  if (send_errno == ENOBUFS) {
    const timespec nap = to_timespec(std::min<std::uint64_t>(backoff_us, left_us));
    ppoll(nullptr, 0, &nap, nullptr);
    backoff_us = std::min(backoff_us * 2, kMaxBackoffUs);
  } else {
    pollfd p{fd_, POLLOUT, 0};
    const timespec left = to_timespec(left_us);
    ppoll(&p, 1, &left, nullptr);
  }
  return CanStatus::kOk;
}

CanBatchResult SocketCanPort::send_batch(std::span<const CanFrame> frames,
                                         std::uint32_t timeout_us) {
  Buffers& b = *buffers_;
  std::uint64_t deadline_us = 0;  // as in send(): read the clock only once the queue is full
  std::uint32_t backoff_us = kFirstBackoffUs;
  CanBatchResult result;
  // Each pass sends at least one frame or waits once, so frames.size() + kMaxWaits passes suffice.
  for (std::size_t pass = 0; pass < frames.size() + kMaxWaits && result.frames < frames.size();
       ++pass) {
    const std::size_t want = std::min(frames.size() - result.frames, kBatchFrames);
    std::size_t valid = 0;
    while (valid < want && to_kernel(frames[result.frames + valid], b.frames[valid])) {
      b.iov[valid] = {&b.frames[valid], sizeof(can_frame)};
      b.msgs[valid] = {};
      b.msgs[valid].msg_hdr.msg_iov = &b.iov[valid];
      b.msgs[valid].msg_hdr.msg_iovlen = 1;
      ++valid;
    }
    if (valid == 0) {
      // The invalid frame is a caller's bug, not the bus's; the valid ones after it are dropped.
      counters_.tx_dropped += static_cast<std::uint32_t>(frames.size() - result.frames - 1);
      result.status = CanStatus::kError;
      return result;
    }
    const int n = sendmmsg(fd_, b.msgs.data(), static_cast<unsigned>(valid), MSG_DONTWAIT);
    if (n > 0) {
      result.frames += static_cast<std::size_t>(n);
      continue;
    }
    const int err = n < 0 ? errno : EIO;
    if (err == EINTR) continue;
    if (is_down_errno(err) || !is_full_errno(err)) {
      // Nothing more goes out this call: the frames not sent are lost like a full queue's.
      counters_.tx_dropped += static_cast<std::uint32_t>(frames.size() - result.frames);
      result.status = is_down_errno(err) ? CanStatus::kDown : CanStatus::kError;
      return result;
    }
    if (deadline_us == 0 && timeout_us != 0) deadline_us = monotonic_now_us() + timeout_us;
    const CanStatus waited = wait_for_room(err, deadline_us, backoff_us);
    if (waited != CanStatus::kOk) {
      // wait_for_room counted the frame it gave up on; the rest of the batch is dropped too.
      counters_.tx_dropped += static_cast<std::uint32_t>(frames.size() - result.frames - 1);
      result.status = waited;
      return result;
    }
  }
  if (result.frames < frames.size()) {
    counters_.tx_dropped += static_cast<std::uint32_t>(frames.size() - result.frames);
    result.status = CanStatus::kWouldBlock;
  }
  return result;
}

bool SocketCanPort::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxCanFilters) return false;
  std::copy(filters.begin(), filters.end(), user_filters_.begin());
  user_filter_count_ = filters.size();
  if ((missing_ & kMissingFilter) != 0) return true;  // take() applies them
  std::array<can_filter, kMaxCanFilters> kernel{};
  // The EFF and RTR bits are in every mask (and clear in every id), so the kernel itself drops
  // extended and remote frames and the process is not woken for them.
  constexpr canid_t kOnlyClassicData = CAN_EFF_FLAG | CAN_RTR_FLAG;
  std::size_t count = 0;
  if (filters.empty()) {
    kernel[count++] = {0, kOnlyClassicData};
  }
  for (const CanFilter& f : filters) {
    kernel[count++] = {static_cast<canid_t>(f.id & CAN_SFF_MASK),
                       static_cast<canid_t>((f.mask & CAN_SFF_MASK) | kOnlyClassicData)};
  }
  return setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kernel.data(),
                    static_cast<socklen_t>(count * sizeof(can_filter))) == 0;
}

bool SocketCanPort::accepted(std::uint16_t id) const {
  if (user_filter_count_ == 0) return true;
  return std::any_of(user_filters_.begin(), user_filters_.begin() + user_filter_count_,
                     [id](const CanFilter& f) { return ((id ^ f.id) & f.mask) == 0; });
}

CanStatus SocketCanPort::wait_readable(std::uint32_t timeout_us) const {
  const std::uint64_t deadline_us = monotonic_now_us() + timeout_us;
  for (int attempt = 0; attempt < kMaxWaits; ++attempt) {
    const std::uint64_t now_us = monotonic_now_us();
    const timespec left = to_timespec(deadline_us > now_us ? deadline_us - now_us : 0);
    pollfd p{fd_, POLLIN, 0};
    const int n = ppoll(&p, 1, &left, nullptr);
    if (n > 0) return CanStatus::kOk;  // POLLIN, or POLLERR that the next poll() reports
    if (n == 0) return CanStatus::kWouldBlock;
    if (errno != EINTR) return CanStatus::kError;
  }
  return CanStatus::kWouldBlock;
}

void SocketCanPort::prepare_rx(std::size_t count) {
  Buffers& b = *buffers_;
  for (std::size_t i = 0; i < count; ++i) {
    b.iov[i] = {&b.frames[i], sizeof(can_frame)};
    b.msgs[i] = {};
    b.msgs[i].msg_hdr.msg_iov = &b.iov[i];
    b.msgs[i].msg_hdr.msg_iovlen = 1;
    b.msgs[i].msg_hdr.msg_control = b.control[i].bytes.data();
    b.msgs[i].msg_hdr.msg_controllen = b.control[i].bytes.size();
  }
}

// Kernel stamps are CLOCK_REALTIME. The offset to the monotonic clock is read between two
// monotonic reads, taking the tightest of a few tries: clock reads are syscalls in the UML
// sandbox (tens of µs), and the midpoint halves what one of them costs in error.
void SocketCanPort::refresh_clock_offset() {
  std::uint64_t best_span_us = UINT64_MAX;
  for (int attempt = 0; attempt < kOffsetSamples; ++attempt) {
    const std::uint64_t before_us = monotonic_now_us();
    const std::uint64_t real_us = realtime_now_us();
    const std::uint64_t after_us = monotonic_now_us();
    if (after_us - before_us < best_span_us) {
      best_span_us = after_us - before_us;
      offset_sampled_us_ = before_us + (after_us - before_us) / 2;
      realtime_minus_monotonic_us_ =
          static_cast<std::int64_t>(real_us) - static_cast<std::int64_t>(offset_sampled_us_);
    }
  }
}

// Maps a kernel receive stamp onto the monotonic clock without reading a clock in the common
// case (a frame then costs one syscall, not two). The stamp itself says when the offset must be
// re-read: when it is kOffsetRefreshUs past the last reading (also what a forward realtime step
// looks like), or when it runs backwards (a backward step; one socket's stamps are in order).
std::uint64_t SocketCanPort::to_monotonic_us(std::int64_t realtime_us, bool& refreshed) {
  std::int64_t mono_us = realtime_us - realtime_minus_monotonic_us_;
  const auto sampled_us = static_cast<std::int64_t>(offset_sampled_us_);
  const bool stale = offset_sampled_us_ == 0 || mono_us >= sampled_us + kOffsetRefreshUs ||
                     mono_us + kBackwardStepUs < static_cast<std::int64_t>(last_timestamp_us_);
  if (stale && !refreshed) {
    refresh_clock_offset();
    refreshed = true;
    // Just read, so no frame can be later than offset_sampled_us_.
    mono_us = std::min(realtime_us - realtime_minus_monotonic_us_,
                       static_cast<std::int64_t>(offset_sampled_us_));
  }
  return mono_us > 0 ? static_cast<std::uint64_t>(mono_us) : 0;
}

SocketCanPort::Rx SocketCanPort::take(std::size_t i, CanFrame& out, bool& refreshed) {
  Buffers& b = *buffers_;
  msghdr& m = b.msgs[i].msg_hdr;
  const can_frame& cf = b.frames[i];

  std::uint64_t stamp_us = 0;  // no stamp (never seen on Linux): "now" below
  for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      stamp_us =
          to_monotonic_us(static_cast<std::int64_t>(tv.tv_sec) * 1'000'000 + tv.tv_usec, refreshed);
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      // The kernel's running count of frames this socket dropped because its queue was full.
      std::uint32_t dropped = 0;
      std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
      counters_.rx_overruns = std::max(counters_.rx_overruns, dropped);
    }
  }

  if (b.msgs[i].msg_len != sizeof(can_frame)) return Rx::kConsumed;  // CAN FD or truncated
  if (cf.can_id & CAN_ERR_FLAG) {
    ++counters_.error_frames;
    if (cf.can_id & CAN_ERR_RESTARTED) bus_off_ = false;
    if (cf.can_id & CAN_ERR_BUSOFF) {
      ++counters_.bus_off;
      bus_off_ = true;
      return Rx::kBusOff;
    }
    return Rx::kConsumed;
  }
  if ((cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) || cf.len > kMaxDataBytes) return Rx::kConsumed;
  if ((missing_ & kMissingFilter) != 0 && !accepted(static_cast<std::uint16_t>(cf.can_id))) {
    return Rx::kConsumed;
  }

  out.id = static_cast<std::uint16_t>(cf.can_id & CAN_SFF_MASK);
  out.dlc = cf.len;
  out.data = {};
  std::memcpy(out.data.data(), cf.data, cf.len);
  if (stamp_us == 0) stamp_us = monotonic_now_us();
  last_timestamp_us_ = std::max(last_timestamp_us_, stamp_us);
  out.timestamp_us = last_timestamp_us_;
  return Rx::kData;
}

CanStatus SocketCanPort::poll(CanFrame& out) {
  Buffers& b = *buffers_;
  for (int skipped = 0; skipped < kMaxSkippedPerPoll; ++skipped) {
    prepare_rx(1);
    const ssize_t n = recvmsg(fd_, &b.msgs[0].msg_hdr, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK) return CanStatus::kWouldBlock;
      if (err == EINTR) continue;
      return is_down_errno(err) ? CanStatus::kDown : CanStatus::kError;
    }
    b.msgs[0].msg_len = static_cast<unsigned>(n);
    bool refreshed = false;
    switch (take(0, out, refreshed)) {
      case Rx::kData:
        return CanStatus::kOk;
      case Rx::kBusOff:
        return CanStatus::kBusOff;
      case Rx::kConsumed:
        break;
    }
  }
  return CanStatus::kWouldBlock;
}

CanBatchResult SocketCanPort::recv_batch(std::span<CanFrame> out) {
  Buffers& b = *buffers_;
  CanBatchResult result;
  result.status = CanStatus::kWouldBlock;
  // Non-data frames take batch slots without filling out, hence the extra calls in the bound.
  const std::size_t max_calls = out.size() / kBatchFrames + 4;
  for (std::size_t call = 0; call < max_calls && result.frames < out.size(); ++call) {
    const std::size_t want = std::min(out.size() - result.frames, kBatchFrames);
    prepare_rx(want);
    const int n = recvmmsg(fd_, b.msgs.data(), static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      if (err != EAGAIN && err != EWOULDBLOCK) {
        result.status = is_down_errno(err) ? CanStatus::kDown : CanStatus::kError;
      }
      break;
    }
    bool bus_off_seen = false;
    bool refreshed = false;  // at most one offset re-read per call
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      const Rx rx = take(i, out[result.frames], refreshed);
      if (rx == Rx::kData) ++result.frames;
      if (rx == Rx::kBusOff) bus_off_seen = true;
    }
    if (result.frames > 0) result.status = CanStatus::kOk;
    if (bus_off_seen) {
      result.status = CanStatus::kBusOff;
      break;
    }
    if (static_cast<std::size_t>(n) < want) break;  // the queue is empty
  }
  return result;
}

}  // namespace sb::hal
