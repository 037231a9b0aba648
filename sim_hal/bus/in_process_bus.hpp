#pragma once
// A CAN bus inside one process for the lockstep runner: every port is a hal::CanPort. By default
// frames sent during a control cycle are delivered to the other ports (through their acceptance
// filters) when the runner calls deliver(), so every board sees the same one-cycle latency
// whatever order the boards are stepped in. With BusTiming::kAtSend a frame reaches the other
// ports the moment it is sent, as on a real bus: a board stepped later in the cycle reads it in
// this cycle, one stepped earlier in the next (the runner's per-board phases, "jitter"). Faults
// (drop, late, delay, corrupt) are injected from a seeded generator.
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "hal/can_port.hpp"

namespace sb::sim {

struct BusFaults {
  double drop_probability = 0.0;     // a frame is lost for every receiver
  double corrupt_probability = 0.0;  // a node sends a wrong payload that still has a valid CRC
  double late_probability = 0.0;     // a frame arrives one cycle later than it would
  int delay_cycles = 0;              // extra cycles before delivery, for every frame
};

enum class BusTiming {
  kNextCycle,  // delivered at the next deliver(): one cycle of latency for every receiver
  kAtSend,     // delivered as it is sent: a receiver reads it at its next step
};

struct BusStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t frames_corrupted = 0;
  std::uint64_t frames_late = 0;               // by late_probability
  std::uint64_t frames_delivered_at_send = 0;  // BusTiming::kAtSend, not late or delayed
  std::uint64_t bits_on_wire = 0;
};

class InProcessBus;

class InProcessPort final : public hal::CanPort {
 public:
  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t timeout_us) override;
  hal::CanStatus poll(hal::CanFrame& out) override;
  bool set_filters(std::span<const hal::CanFilter> filters) override;
  hal::CanErrorCounters error_counters() const override { return counters_; }

  // A detached port neither sends nor receives: a board that has been unplugged or has died.
  void set_attached(bool attached) { attached_ = attached; }
  bool attached() const { return attached_; }

 private:
  friend class InProcessBus;
  static constexpr std::size_t kRxCapacity = hal::kRxQueueFrames;

  bool accepts(std::uint16_t id) const;
  void receive(const hal::CanFrame& frame);

  InProcessBus* bus_ = nullptr;
  int index_ = 0;
  bool attached_ = true;
  std::array<hal::CanFilter, hal::kMaxCanFilters> filters_{};
  std::size_t filter_count_ = 0;
  std::array<hal::CanFrame, kRxCapacity> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  hal::CanErrorCounters counters_{};
};

class InProcessBus {
 public:
  InProcessBus(int port_count, std::uint64_t seed, BusFaults faults = {},
               BusTiming timing = BusTiming::kNextCycle);
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  InProcessPort& port(int index) { return ports_[index]; }
  int port_count() const { return static_cast<int>(ports_.size()); }

  // Delivers the frames that are due; call once per control cycle. now_us stamps received frames.
  void deliver(std::uint64_t now_us);

  void set_faults(const BusFaults& faults) { faults_ = faults; }
  const BusStats& stats() const { return stats_; }
  // Share of the 1 Mbit/s budget used by the frames sent over the given time span.
  static double load(std::uint64_t bits, double duration_s);

 private:
  friend class InProcessPort;
  struct InFlight {
    hal::CanFrame frame;
    int sender = 0;
    int due_cycle = 0;
  };
  void enqueue(int sender, const hal::CanFrame& frame);
  void deliver_now(const InFlight& f);

  std::vector<InProcessPort> ports_;
  std::vector<InFlight> in_flight_;
  std::vector<InFlight> keep_;
  BusFaults faults_;
  BusTiming timing_;
  BusStats stats_;
  std::mt19937_64 rng_;
  int cycle_ = 0;
  std::uint64_t now_us_ = 0;  // of the last deliver(): stamps frames delivered at send
};

}  // namespace sb::sim
