#include "sim_hal/bus/in_process_bus.hpp"

#include "sim_hal/bus/frame_bits.hpp"

namespace sb::sim {

hal::CanStatus InProcessPort::send(const hal::CanFrame& frame, std::uint32_t /*timeout_us*/) {
  if (!attached_) return hal::CanStatus::kDown;
  bus_->enqueue(index_, frame);
  return hal::CanStatus::kOk;
}

hal::CanStatus InProcessPort::poll(hal::CanFrame& out) {
  if (!attached_) return hal::CanStatus::kDown;
  if (rx_size_ == 0) return hal::CanStatus::kWouldBlock;
  out = rx_[rx_head_];
  rx_head_ = (rx_head_ + 1) % kRxCapacity;
  --rx_size_;
  return hal::CanStatus::kOk;
}

bool InProcessPort::set_filters(std::span<const hal::CanFilter> filters) {
  if (filters.size() > filters_.size()) return false;
  filter_count_ = filters.size();
  for (std::size_t i = 0; i < filter_count_; ++i) filters_[i] = filters[i];
  return true;
}

bool InProcessPort::accepts(std::uint16_t id) const {
  if (filter_count_ == 0) return true;
  for (std::size_t i = 0; i < filter_count_; ++i) {
    if ((id & filters_[i].mask) == (filters_[i].id & filters_[i].mask)) return true;
  }
  return false;
}

void InProcessPort::receive(const hal::CanFrame& frame) {
  if (!attached_ || !accepts(frame.id)) return;
  if (rx_size_ == kRxCapacity) {
    ++counters_.rx_overruns;
    return;
  }
  rx_[(rx_head_ + rx_size_) % kRxCapacity] = frame;
  ++rx_size_;
}

InProcessBus::InProcessBus(int port_count, std::uint64_t seed, BusFaults faults, BusTiming timing)
    : ports_(static_cast<std::size_t>(port_count)), faults_(faults), timing_(timing), rng_(seed) {
  for (int i = 0; i < port_count; ++i) {
    ports_[i].bus_ = this;
    ports_[i].index_ = i;
  }
  in_flight_.reserve(1024);
  keep_.reserve(1024);
}

void InProcessBus::enqueue(int sender, const hal::CanFrame& frame) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ++stats_.frames_sent;
  stats_.bits_on_wire += static_cast<std::uint64_t>(can_frame_bits_on_wire(frame));
  if (faults_.drop_probability > 0.0 && unit(rng_) < faults_.drop_probability) {
    ++stats_.frames_dropped;
    return;
  }
  int extra_cycles = faults_.delay_cycles;
  if (faults_.late_probability > 0.0 && unit(rng_) < faults_.late_probability) {
    ++extra_cycles;
    ++stats_.frames_late;
  }
  // At send, a frame with no extra delay is read in this cycle by a board stepped later, in the
  // next by one stepped earlier: due at the next deliver() is one cycle late for either.
  const int base_cycles = timing_ == BusTiming::kAtSend ? 0 : 1;
  InFlight f{frame, sender, cycle_ + base_cycles + extra_cycles};
  if (faults_.corrupt_probability > 0.0 && unit(rng_) < faults_.corrupt_probability &&
      f.frame.dlc > 0) {
    const auto byte = static_cast<std::size_t>(rng_() % f.frame.dlc);
    f.frame.data[byte] ^= static_cast<std::uint8_t>(1u << (rng_() % 8));
    ++stats_.frames_corrupted;
  }
  if (f.due_cycle <= cycle_) {
    ++stats_.frames_delivered_at_send;
    deliver_now(f);
    return;
  }
  in_flight_.push_back(f);
}

void InProcessBus::deliver_now(const InFlight& f) {
  hal::CanFrame frame = f.frame;
  frame.timestamp_us = now_us_;
  for (int p = 0; p < port_count(); ++p) {
    if (p != f.sender) ports_[p].receive(frame);
  }
}

void InProcessBus::deliver(std::uint64_t now_us) {
  ++cycle_;
  now_us_ = now_us;
  keep_.clear();
  for (const InFlight& f : in_flight_) {
    if (f.due_cycle > cycle_) {
      keep_.push_back(f);
      continue;
    }
    deliver_now(f);
  }
  in_flight_.swap(keep_);
}

double InProcessBus::load(std::uint64_t bits, double duration_s) {
  if (duration_s <= 0.0) return 0.0;
  return static_cast<double>(bits) / (kCanBitrate_bps * duration_s);
}

}  // namespace sb::sim
