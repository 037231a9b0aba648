// strut-m4: one StrutNode (strut 0, the built-in pool) on in-memory ports, stepped as a board
// would at 100 Hz while the other five boards and the navigator talk to it. It proves that the
// core links and runs without an OS, heap or exceptions, and measures one step() with SysTick:
// under qemu-system-arm -icount shift=0 one instruction takes 1 ns of virtual time, so SysTick at
// the board's 25 MHz counts one tick per 40 instructions.
#include <array>
#include <cstdint>
#include <new>

#include "firmware/app/null_policy_store.hpp"
#include "firmware/baremetal/semihosting.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "policies/generated_pool.hpp"

namespace {

using namespace sb;

// The frames of one cycle: five peers' status and the goal (the node drains the whole queue).
class RingCanPort final : public hal::CanPort {
 public:
  hal::CanStatus send(const hal::CanFrame& frame, std::uint32_t /*timeout_us*/) override {
    last_sent = frame;
    ++sent;
    return hal::CanStatus::kOk;
  }
  hal::CanStatus poll(hal::CanFrame& out) override {
    if (head_ == size_) return hal::CanStatus::kWouldBlock;
    out = rx_[head_++];
    return hal::CanStatus::kOk;
  }
  bool set_filters(std::span<const hal::CanFilter> /*filters*/) override { return true; }
  hal::CanErrorCounters error_counters() const override { return {}; }

  void push(const hal::CanFrame& f) {
    if (head_ == size_) head_ = size_ = 0;
    if (size_ < rx_.size()) rx_[size_++] = f;
  }

  hal::CanFrame last_sent{};
  std::uint32_t sent = 0;

 private:
  std::array<hal::CanFrame, 16> rx_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

class TickClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now_us_; }
  void advance_us(std::uint64_t dt_us) { now_us_ += dt_us; }

 private:
  std::uint64_t now_us_ = 1'000'000;
};

// A motor that reaches its target by the next cycle.
class InstantDrive final : public hal::MuscleDrive {
 public:
  explicit InstantDrive(const TickClock& clock) : clock_(clock) {}
  void command_rest_length(float target_m) override { rest_length_m_ = target_m; }
  hal::MuscleFeedback feedback() const override {
    return {.rest_length_m = rest_length_m_,
            .length_m = rest_length_m_,
            .tension_N = 0.0f,
            .stalled = false,
            .valid = true,
            .stamp_us = clock_.now_us()};
  }

 private:
  const TickClock& clock_;
  float rest_length_m_ = 0.85f;
};

class FixedEndcap final : public hal::EndcapSensor {
 public:
  FixedEndcap(const TickClock& clock, bool in_contact) : clock_(clock), in_contact_(in_contact) {}
  hal::ContactReading read() const override { return {in_contact_, true, clock_.now_us()}; }

 private:
  const TickClock& clock_;
  bool in_contact_;
};

// SysTick: a 24-bit down counter on the processor clock, free running.
struct SysTick {
  static volatile std::uint32_t& csr() { return reg(0xE000E010u); }
  static volatile std::uint32_t& rvr() { return reg(0xE000E014u); }
  static volatile std::uint32_t& cvr() { return reg(0xE000E018u); }
  static volatile std::uint32_t& reg(std::uintptr_t a) {
    return *reinterpret_cast<volatile std::uint32_t*>(a);
  }
  static void start() {
    rvr() = 0x00FFFFFFu;
    cvr() = 0;
    csr() = 0x5u;  // processor clock, no interrupt, enabled
  }
  static std::uint32_t elapsed(std::uint32_t from, std::uint32_t to) {
    return (from - to) & 0x00FFFFFFu;
  }
};

void write_number(const char* label, std::uint32_t v) {
  std::array<char, 12> digits{};
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && n < 11);
  std::array<char, 96> line{};
  std::size_t k = 0;
  for (const char* p = label; *p != '\0' && k < 80; ++p) line[k++] = *p;
  while (n > 0) line[k++] = digits[--n];
  line[k++] = '\n';
  sb::baremetal::semihost_write(line.data());
}

// Storage for one T, constructed once by make() and never destroyed, so no destructor is
// registered with atexit (which would pull in newlib's exit machinery for an image that never exits
// but through semihosting).
template <typename T>
struct Uninitialised {
  template <typename... Args>
  T& make(Args&&... args) {
    return *new (bytes) T(static_cast<Args&&>(args)...);
  }
  alignas(T) unsigned char bytes[sizeof(T)];
};

constexpr int kStrut = 0;
// The face is debounced and the flop state known after a few cycles; the targets then slew at
// 5 mm a cycle. The fake robot never flops, so after the drives stand still for 1.5 s the node
// would start a stalled-flop recovery: the measured cycles end before that, all of them rolling.
constexpr int kWarmupCycles = 20;
constexpr int kMeasuredCycles = 100;

}  // namespace

extern "C" int strut_m4_main() {
  // In static storage, not on the 16 KiB stack, and never destroyed: the image never returns.
  static Uninitialised<TickClock> clock_storage;
  static Uninitialised<RingCanPort> can_storage;
  static Uninitialised<std::array<InstantDrive, 4>> drive_storage;
  static Uninitialised<FixedEndcap> lo_storage, hi_storage;
  static Uninitialised<fw::app::NullPolicyStore> store_storage;
  static Uninitialised<fw::StrutNode> node_storage;
  TickClock& clock = clock_storage.make();
  RingCanPort& can = can_storage.make();
  auto& drives = drive_storage.make(std::array<InstantDrive, 4>{
      InstantDrive{clock}, InstantDrive{clock}, InstantDrive{clock}, InstantDrive{clock}});
  const int face = 0;
  const unsigned contacts = topo::face_node_mask(face);
  FixedEndcap& lo = lo_storage.make(clock, (contacts & 1u) != 0);
  FixedEndcap& hi = hi_storage.make(clock, (contacts & 2u) != 0);
  // A bench image with no flash driver: its safety record lives in RAM (volatile, as said).
  fw::app::NullPolicyStore& store = store_storage.make(true);
  fw::StrutNode& node = node_storage.make(
      kStrut,
      fw::StrutHardware{
          can, clock, {&drives[0], &drives[1], &drives[2], &drives[3]}, {&lo, &hi}, store},
      policies::kBuiltinPool);
  node.init();

  // A navigator's goal is a unit vector (the board refuses any other where it enters).
  const fw::Vec3f edge = fw::to_vec3f(topo::kFaceList[face].edge_outward_x6(0));
  const fw::Vec3f goal = (1.0f / fw::norm(edge)) * edge;
  std::uint8_t seq = 0;
  const auto feed_peers = [&] {
    for (int r = 0; r < topo::kRods; ++r) {
      if (r == kStrut) continue;
      fw::proto::StrutStatusMsg s{};
      s.strut = r;
      s.contact_lo = ((contacts >> (2 * r)) & 1u) != 0;
      s.contact_hi = ((contacts >> (2 * r + 1)) & 1u) != 0;
      s.contact_valid = true;
      s.drives_settled = true;
      s.sequence = seq;
      hal::CanFrame f;
      if (fw::proto::encode(s, f)) {
        f.timestamp_us = clock.now_us();  // received during the cycle before the step
        can.push(f);
      }
    }
    hal::CanFrame g;
    if (fw::proto::encode(
            fw::proto::GoalMsg{.direction_body = goal, .sequence = seq, .valid = true}, g)) {
      g.timestamp_us = clock.now_us();
      can.push(g);
    }
    ++seq;
  };

  SysTick::start();
  std::uint32_t total_ticks = 0;
  std::uint32_t max_ticks = 0;
  for (int c = 0; c < kWarmupCycles + kMeasuredCycles; ++c) {
    feed_peers();
    clock.advance_us(10'000);
    const std::uint32_t t0 = SysTick::cvr();
    node.step();
    const std::uint32_t ticks = SysTick::elapsed(t0, SysTick::cvr());
    if (c >= kWarmupCycles) {
      total_ticks += ticks;
      if (ticks > max_ticks) max_ticks = ticks;
    }
  }

  // The frame codec converts in double (one codec for board and host tools, rounding alike): on
  // this FPU-single core that is soft-float, so its share of a step is measured on its own. One
  // goal frame decoded, as every board does every 100 ms (strut-m4 sends one every cycle).
  hal::CanFrame goal_frame;
  fw::proto::encode(fw::proto::GoalMsg{.direction_body = goal, .sequence = 0, .valid = true},
                    goal_frame);
  const std::uint32_t d0 = SysTick::cvr();
  constexpr int kDecodes = 100;
  for (int i = 0; i < kDecodes; ++i) {
    fw::proto::GoalMsg decoded;
    fw::proto::decode(goal_frame, decoded);
    asm volatile("" : : "r"(&decoded) : "memory");  // keep every decode
  }
  const std::uint32_t decode_ticks = SysTick::elapsed(d0, SysTick::cvr());
  // With the drives on CAN a board also encodes a setpoint and decodes a rest-length frame every
  // cycle (and a tension frame every fifth): four scaled signals each.
  const std::uint32_t s0 = SysTick::cvr();
  for (int i = 0; i < kDecodes; ++i) {
    hal::CanFrame f;
    fw::proto::encode(
        fw::proto::MuscleSetpointMsg{.strut = kStrut, .rest_length_m = {0.8f, 0.81f, 0.82f, 0.83f}},
        f);
    fw::proto::MuscleRestLengthMsg fb;
    fw::proto::decode(f, fb);  // same layout as the setpoint; only the id differs
    asm volatile("" : : "r"(&fb), "r"(&f) : "memory");
  }
  const std::uint32_t setpoint_ticks = SysTick::elapsed(s0, SysTick::cvr());

  const fw::StrutTelemetry& t = node.telemetry();
  write_number("strut-m4: face ", static_cast<std::uint32_t>(t.face.face));
  write_number("strut-m4: flop_state ", static_cast<std::uint32_t>(t.flop_state));
  write_number("strut-m4: fault_word ", t.fault_word);
  write_number("strut-m4: recovery ", static_cast<std::uint32_t>(t.recovery));
  write_number("strut-m4: frames_sent ", can.sent);
  // With -icount shift=0 a tick is 40 instructions (see the top of this file).
  write_number("strut-m4: systick_per_step_mean ", total_ticks / kMeasuredCycles);
  write_number("strut-m4: systick_per_step_max ", max_ticks);
  write_number("strut-m4: instructions_per_step_mean ", total_ticks * 40 / kMeasuredCycles);
  write_number("strut-m4: instructions_per_goal_decode ", decode_ticks * 40 / kDecodes);
  write_number("strut-m4: instructions_per_setpoint_encode_and_decode ",
               setpoint_ticks * 40 / kDecodes);
  // Rolling on the face it was given, with no fault: the run is valid only then.
  const bool ok = t.face.face == face && t.flop_state >= 0 && t.fault_word == 0 &&
                  t.recovery == fw::RecoveryKind::kNone;
  return ok ? 0 : 1;
}
