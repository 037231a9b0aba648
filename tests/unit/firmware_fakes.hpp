#pragma once
// In-memory hal fakes for firmware tests. They never allocate after construction (fixed rings),
// so they can run inside the no-allocation test.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <span>

#include "hal/background_worker.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/endcap_sensor.hpp"
#include "hal/entropy.hpp"
#include "hal/muscle_drive.hpp"
#include "hal/policy_store.hpp"
#include "hal/ram_record.hpp"

namespace sb::fw::test {

class FakeClock : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_; }
  void advance_us(std::uint64_t dt) { now_ += dt; }
  std::uint64_t now_ = 1'000'000;
};

template <std::size_t N>
class FrameRing {
 public:
  bool push(const hal::CanFrame& f) {
    if (size_ == N) return false;
    buf_[(head_ + size_) % N] = f;
    ++size_;
    return true;
  }
  bool pop(hal::CanFrame& out) {
    if (size_ == 0) return false;
    out = buf_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return true;
  }
  std::size_t size() const { return size_; }
  const hal::CanFrame& operator[](std::size_t i) const { return buf_[(head_ + i) % N]; }
  void clear() { head_ = size_ = 0; }

 private:
  std::array<hal::CanFrame, N> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

// A port whose receive queue the test fills; applies acceptance filters like the kernel does.
class FakeCanPort : public hal::CanPort {
 public:
  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t /*timeout_us*/) override {
    if (fail_sends) return hal::CanStatus::kWouldBlock;
    if (!sent.push(frame)) {
      sent.clear();
      sent.push(frame);
    }
    ++sent_total;
    return hal::CanStatus::kOk;
  }
  hal::CanStatus poll(hal::CanFrame& out) override {
    while (rx.pop(out)) {
      // Stamped like a real port's receive: a frame the test queued without a stamp arrived just
      // now; one with a stamp (an old frame, a queue that filled) keeps it.
      if (out.timestamp_us == 0 && clock != nullptr) out.timestamp_us = clock->now_us();
      if (accepts(out.id)) return hal::CanStatus::kOk;
      ++filtered_out;
    }
    return hal::CanStatus::kWouldBlock;
  }
  bool set_filters(std::span<const hal::CanFilter> f) override {
    if (f.size() > hal::kMaxCanFilters) return false;
    filter_count = f.size();
    std::copy(f.begin(), f.end(), filters.begin());
    return true;
  }
  hal::CanErrorCounters error_counters() const override { return counters; }

  bool accepts(std::uint16_t id) const {
    if (filter_count == 0) return true;
    for (std::size_t i = 0; i < filter_count; ++i) {
      if ((id & filters[i].mask) == (filters[i].id & filters[i].mask)) return true;
    }
    return false;
  }
  // The most recent sent frame with this id, or nullptr.
  const hal::CanFrame* last_sent(std::uint16_t id) const {
    for (std::size_t i = sent.size(); i > 0; --i) {
      if (sent[i - 1].id == id) return &sent[i - 1];
    }
    return nullptr;
  }

  FrameRing<512> rx;
  FrameRing<512> sent;
  std::size_t sent_total = 0;
  std::size_t filtered_out = 0;
  std::array<hal::CanFilter, hal::kMaxCanFilters> filters{};
  std::size_t filter_count = 0;
  hal::CanErrorCounters counters{};
  bool fail_sends = false;
  const hal::Clock* clock = nullptr;  // stamps received frames when set (the node ages by stamps)
};

// A drive that reaches its target instantly, or stays put when frozen; feedback is stamped by the
// shared clock.
class FakeDrive : public hal::MuscleDrive {
 public:
  explicit FakeDrive(const FakeClock& clock, float rest_length_m = 0.85f)
      : clock_(clock), rest_length_m_(rest_length_m) {}
  void command_rest_length(float target_m) override {
    last_command_m = target_m;
    ++commands;
    if (!frozen) rest_length_m_ = target_m;
  }
  hal::MuscleFeedback feedback() const override {
    hal::MuscleFeedback fb;
    fb.rest_length_m = rest_length_m_;
    fb.length_m = rest_length_m_;
    fb.valid = online;
    fb.stamp_us = clock_.now_us();
    return fb;
  }
  float rest_length_m() const { return rest_length_m_; }

  bool online = true;
  bool frozen = false;
  float last_command_m = -1.0f;
  int commands = 0;

 private:
  const FakeClock& clock_;
  float rest_length_m_;
};

class FakeEndcap : public hal::EndcapSensor {
 public:
  hal::ContactReading read() const override {
    return {in_contact, valid, clock != nullptr ? clock->now_us() : 0};
  }
  bool in_contact = false;
  bool valid = true;
  const FakeClock* clock = nullptr;  // stamps readings when set
};

// Keeps hal::PolicyStore's contract as FilePolicyStore does (the active slot is never written,
// activation order with one previous slot, a key record), in memory.
class FakeStore : public hal::PolicyStore {
 public:
  int active_slot() const override { return active; }
  int previous_slot() const override { return previous; }
  std::size_t read(int slot, std::span<std::uint8_t> out) const override {
    ++reads;
    if (slot < 0 || slot >= hal::kPolicySlots) return 0;
    const std::size_t n = std::min(out.size(), sizes[slot]);
    std::memcpy(out.data(), slots[slot].data(), n);
    return sizes[slot];
  }
  bool write(int slot, std::span<const std::uint8_t> bytes) override {
    if (slot < 0 || slot >= hal::kPolicySlots || bytes.size() > hal::kPolicySlotBytes) return false;
    if (slot == active) return false;
    if (slot == previous) previous = -1;
    std::memcpy(slots[slot].data(), bytes.data(), bytes.size());
    sizes[slot] = bytes.size();
    return true;
  }
  bool activate(int slot) override {
    if (slot < 0 || slot >= hal::kPolicySlots) return false;
    if (slot != active) previous = active;
    active = slot;
    return true;
  }
  bool activate_builtin() override {
    active = previous = -1;
    return true;
  }
  bool order_damaged() const override { return damaged_order; }
  std::size_t read_key_record(std::span<std::uint8_t> out) const override {
    const std::size_t n = std::min(out.size(), key_size);
    std::memcpy(out.data(), key_record.data(), n);
    return key_size;
  }
  bool write_key_record(std::span<const std::uint8_t> bytes) override {
    if (bytes.size() > key_record.size()) return false;
    std::memcpy(key_record.data(), bytes.data(), bytes.size());
    key_size = bytes.size();
    return true;
  }

  std::size_t read_safety_record(std::span<std::uint8_t> out) const override {
    return safety.read(out);
  }
  bool write_safety_record(std::span<const std::uint8_t> bytes) override {
    return !fail_safety && safety.write(bytes);
  }
  bool blank() const override { return blank_store && !safety.written(); }

  int active = -1;
  int previous = -1;
  bool damaged_order = false;
  mutable int reads = 0;  // read() calls: what a test proves the control step never does
  hal::RamRecord<hal::kSafetyRecordMaxBytes> safety;
  bool fail_safety = false;
  bool blank_store = true;  // false: a store with history, whose missing record was lost
  std::array<std::array<std::uint8_t, hal::kPolicySlotBytes>, hal::kPolicySlots> slots{};
  std::array<std::size_t, hal::kPolicySlots> sizes{};
  std::array<std::uint8_t, hal::kKeyRecordMaxBytes> key_record{};
  std::size_t key_size = 0;
};

// Entropy a test can predict (splitmix64 from a seed); `fail` refuses, as getrandom does before the
// kernel's pool is ready.
class FakeEntropy final : public hal::Entropy {
 public:
  explicit FakeEntropy(std::uint64_t seed = 1) : state(seed) {}
  bool fill(std::span<std::uint8_t> out) override {
    if (fail) return false;
    ++fills;
    for (std::size_t i = 0; i < out.size(); i += 8) {
      state += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = state;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      for (std::size_t k = i; k < out.size() && k < i + 8; ++k, z >>= 8) {
        out[k] = static_cast<std::uint8_t>(z);
      }
    }
    return true;
  }
  std::uint64_t state;
  bool fail = false;
  int fills = 0;
};

#if defined(__clang__)
#define SB_TEST_NO_VPTR_CHECK __attribute__((no_sanitize("vptr")))
#else
#define SB_TEST_NO_VPTR_CHECK
#endif

// A worker that runs its job only when the test says so: step() goes on meanwhile.
class ManualWorker final : public hal::BackgroundWorker {
 public:
  bool start(hal::BackgroundJob& job) override {
    if (pending_ != nullptr) return false;
    pending_ = &job;
    ++started;
    return true;
  }
  bool idle() const override { return pending_ == nullptr; }
  bool pending() const { return pending_ != nullptr; }
  // The jobs are the firmware's, built without RTTI, so UBSan's vptr check (which needs their
  // typeinfo) cannot judge this call; everything else about it is still checked.
  SB_TEST_NO_VPTR_CHECK void run_pending() {
    if (pending_ == nullptr) return;
    pending_->run();
    pending_ = nullptr;
  }
  int started = 0;

 private:
  hal::BackgroundJob* pending_ = nullptr;
};

}  // namespace sb::fw::test
