// libFuzzer target: one StrutNode, as strut-fw wires it (its drives a CanMuscleDriveBank fed by
// the node's frame sink, the bank's setpoint frame flushed after every step), against a fake
// robot: four winches that move toward the last setpoint at 3 mm per cycle and report over the
// bus, five peers' status frames naming a face, the navigator's goal. The input interleaves
// those nominal cycles with arbitrary frames (a forged muscle_rest_length among them), e-stops,
// silent drives and clock jumps. After every step, for every muscle, both at the drive interface
// and on the wire (the setpoint frame):
//   - every length is within the rest-length limits, or -- a muscle first reported outside
//     narrower limits -- on its way into them, never farther out than it was;
//   - a command changes by at most FirmwareConfig::max_target_step_m per cycle, the first one
//     included (within a step of the report it starts from).
// ASan and UBSan check the rest: no crash, no overflow, no undefined behaviour.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/drives/can_muscle_drive_bank.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/strut_node.hpp"
#include "firmware/topology/faces.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/strut_bench.hpp"

namespace {

using namespace sb;
namespace proto = fw::proto;
constexpr int kStrut = 2;
constexpr std::uint64_t kCycle_us = 10'000;
constexpr float kWinchStep_m = 0.003f;  // 0.3 m/s, the fastest motor
// Float rounding of a sum of two lengths, and the wire's 0.1 mm quantisation.
constexpr float kEps_m = 1e-5f;
constexpr float kWireEps_m = 0.5e-4f + kEps_m;
constexpr float kTravelMin_m = static_cast<float>(hal::kMinRestLength_m);
constexpr float kTravelMax_m = static_cast<float>(hal::kMaxRestLength_m);

float outside_by(float v, const fw::RestLengthLimits& l) {
  if (v < l.min_m) return l.min_m - v;
  if (v > l.max_m) return v - l.max_m;
  return 0.0f;
}

// The history of one muscle's commands, at one place (drive interface or wire).
struct CommandTrack {
  bool started = false;
  float last_m = 0.0f;
  const char* where = "";
  int muscle = 0;

  void check(bool ok, const char* what) const {
    if (ok) return;
    std::fprintf(stderr, "%s, muscle %d: previous %s%.5f m\n", where, muscle,
                 started ? "" : "(none) ", static_cast<double>(last_m));
    fuzz::fail(what);
  }

  void take(float v, float report_m, bool report_ok, const fw::RestLengthLimits& limits,
            float step_m, float eps_m) {
    if (!std::isfinite(v) || std::fabs(v - (started ? last_m : report_m)) > step_m + eps_m ||
        v < kTravelMin_m - eps_m || v > kTravelMax_m + eps_m) {
      std::fprintf(stderr, "%s, muscle %d: command %.5f m, report %.5f m (%s), limits %.3f-%.3f\n",
                   where, muscle, static_cast<double>(v), static_cast<double>(report_m),
                   report_ok ? "fresh" : "stale or invalid", static_cast<double>(limits.min_m),
                   static_cast<double>(limits.max_m));
    }
    check(std::isfinite(v), "a command is not a number");
    check(v >= kTravelMin_m - eps_m && v <= kTravelMax_m + eps_m,
          "a command outside the drive's travel");
    if (!started) {
      check(report_ok, "a first command without a fresh report");
      check(std::fabs(v - report_m) <= step_m + eps_m,
            "a first command more than a step from the report");
      check(outside_by(v, limits) <= outside_by(report_m, limits) + eps_m,
            "a first command farther outside the limits than the muscle");
    } else {
      check(std::fabs(v - last_m) <= step_m + eps_m, "a command faster than the slew limit");
      check(outside_by(v, limits) <= outside_by(last_m, limits) + eps_m,
            "a command moved out of the rest-length limits");
    }
    started = true;
    last_m = v;
  }
};

// What the node's drives are told, before the bank turns it into a frame.
class SpyDrive final : public hal::MuscleDrive {
 public:
  void command_rest_length(float target_m) override {
    const hal::MuscleFeedback fb = inner->feedback();
    track.take(target_m, fb.rest_length_m, fb.valid, *limits, *step_m, kEps_m);
    inner->command_rest_length(target_m);
  }
  hal::MuscleFeedback feedback() const override { return inner->feedback(); }

  hal::MuscleDrive* inner = nullptr;
  const fw::RestLengthLimits* limits = nullptr;
  const float* step_m = nullptr;
  CommandTrack track;
};

fw::FirmwareConfig config_from(fuzz::Input& in) {
  fw::FirmwareConfig c;
  const std::uint8_t b = in.u8();
  if ((b & 1u) != 0) c.rest_length = {0.7f, 1.0f};  // narrower limits, as a config file may set
  constexpr std::array<float, 4> kSteps{0.005f, 0.001f, 0.02f, 0.0f};
  c.max_target_step_m = kSteps[(b >> 1) & 3u];
  return c;
}

struct Rig {
  explicit Rig(const fw::FirmwareConfig& cfg)
      : config(cfg),
        bank(kStrut, clock, cfg.feedback_timeout_us),
        node(kStrut,
             fw::StrutHardware{can,
                               clock,
                               {&spies[0], &spies[1], &spies[2], &spies[3]},
                               {&endcaps[0], &endcaps[1]},
                               store},
             fw::make_pool(7, fw::test::ramp_targets(0.62f, 0.009f)), cfg) {
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
      spies[k].track.where = "drive interface";
      spies[k].track.muscle = k;
      wire[k].where = "setpoint frame";
      wire[k].muscle = k;
      spies[k].inner = &bank.drive(k);
      spies[k].limits = &config.rest_length;
      spies[k].step_m = &config.max_target_step_m;
    }
    for (auto& e : endcaps) e.clock = &clock;
    node.set_frame_sink(&bank);
    node.init();
  }

  template <typename Msg>
  void push(const Msg& m) {
    hal::CanFrame f;
    if (proto::encode(m, f)) push_frame(f);
  }
  void push_frame(hal::CanFrame f) {
    f.timestamp_us = clock.now_us();
    can.rx.push(f);
  }

  // The other boards, the navigator and the winches, one cycle's worth.
  void nominal(fuzz::Input& in) {
    const topo::Face& face = topo::kFaceList[in.u8() % topo::kFaces];
    for (int r = 0; r < topo::kRods; ++r) {
      if (r == kStrut) continue;
      proto::StrutStatusMsg s;
      s.strut = r;
      s.contact_lo = face.has(2 * r);
      s.contact_hi = face.has(2 * r + 1);
      s.contact_valid = true;
      s.drives_settled = true;
      s.sequence = ++peer_sequence[r];
      push(s);
    }
    endcaps[0].in_contact = face.has(2 * kStrut);
    endcaps[1].in_contact = face.has(2 * kStrut + 1);
    const int axis = in.u8() % 6;
    fw::Vec3f goal{};
    (axis % 3 == 0 ? goal.x : axis % 3 == 1 ? goal.y : goal.z) = axis < 3 ? 1.0f : -1.0f;
    push(proto::GoalMsg{.direction_body = goal, .sequence = ++goal_sequence, .valid = true});
    if (drives_talk) report_winches();
  }

  void report_winches() {
    proto::MuscleRestLengthMsg m;
    m.strut = kStrut;
    m.rest_length_m = winch_m;
    push(m);
  }

  void step(std::uint64_t dt_us) {
    clock.advance_us(dt_us);
    node.step();
    const fw::FlushResult r = bank.flush(can);
    if (r != fw::FlushResult::kSent) return;
    const hal::CanFrame* f =
        can.last_sent(proto::message(proto::MsgId::kMuscleSetpoint).can_id(kStrut));
    fuzz::check(f != nullptr, "a sent setpoint frame is not on the bus");
    proto::MuscleSetpointMsg sp;
    fuzz::check(proto::decode(*f, sp), "the bank's setpoint frame does not decode");
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
      // A commanded muscle's first frame carries its command (which may have been started from
      // an earlier report than the one now); an uncommanded one's, where it is (the bank's echo).
      const CommandTrack& told = spies[k].track;
      const hal::MuscleFeedback fb = bank.drive(k).feedback();
      wire[k].take(sp.rest_length_m[k], told.started ? told.last_m : fb.rest_length_m,
                   told.started || fb.valid, config.rest_length, config.max_target_step_m,
                   kWireEps_m);
      // The winch moves toward its setpoint at its own speed.
      const float d = std::clamp(sp.rest_length_m[k] - winch_m[k], -kWinchStep_m, kWinchStep_m);
      winch_m[k] += d;
    }
  }

  fw::FirmwareConfig config;
  fw::test::FakeClock clock;
  fw::test::FakeCanPort can;
  fw::CanMuscleDriveBank bank;
  std::array<SpyDrive, topo::kMusclesPerStrut> spies{};
  std::array<fw::test::FakeEndcap, fw::kEndcapsPerStrut> endcaps{};
  fw::test::FakeStore store;
  fw::StrutNode node;
  std::array<CommandTrack, topo::kMusclesPerStrut> wire{};
  std::array<float, topo::kMusclesPerStrut> winch_m{};
  std::array<std::uint8_t, topo::kRods> peer_sequence{};
  std::uint8_t goal_sequence = 0;
  bool drives_talk = true;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Rig rig(config_from(in));
  // Where the winches boot: anywhere from 0.5 to 1.2 m, outside the travel too.
  for (float& w : rig.winch_m) w = 0.5f + 0.7f * static_cast<float>(in.u8()) / 255.0f;
  for (int op = 0; op < 2000 && !in.empty(); ++op) {
    const std::uint8_t kind = in.u8();
    switch (kind % 8) {
      case 0:
      case 1:
      case 2:  // nominal cycles, the bulk of a run
        for (int n = 1 + (kind >> 3) % 8; n > 0; --n) {
          rig.nominal(in);
          rig.step(kCycle_us);
        }
        break;
      case 3: {  // any frame at all
        hal::CanFrame f;
        f.id = static_cast<std::uint16_t>(in.u16() & hal::kMaxStandardId);
        f.dlc = static_cast<std::uint8_t>(in.u8() % (hal::kMaxDataBytes + 1));
        for (auto& b : f.data) b = in.u8();
        rig.push_frame(f);
        break;
      }
      case 4: {  // a forged or garbled feedback frame of this strut's drives
        hal::CanFrame f;
        f.id = proto::message(proto::MsgId::kMuscleRestLength).can_id(kStrut);
        f.dlc = hal::kMaxDataBytes;
        for (auto& b : f.data) b = in.u8();
        rig.push_frame(f);
        break;
      }
      case 5:  // an e-stop from some node
        rig.push(proto::EstopMsg{.stop = (kind & 8u) != 0,
                                 .sequence = in.u8(),
                                 .source_node = static_cast<std::uint8_t>(in.u8() & 0x7Fu)});
        break;
      case 6:  // the drives fall silent, or speak again; an endcap sensor fails
        rig.drives_talk = (kind & 8u) != 0;
        rig.endcaps[(kind >> 4) & 1u].valid = (kind & 32u) == 0;
        break;
      case 7:  // a late or early cycle: 0 to 255 ms
        rig.step(std::uint64_t{in.u8()} * 1000u);
        break;
    }
  }
  return 0;
}
