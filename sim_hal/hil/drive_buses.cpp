#include "sim_hal/hil/drive_buses.hpp"

#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "firmware/topology/ownership.hpp"
#include "sim_hal/bus/frame_bits.hpp"
#include "sim_hal/canopen/virtual_cia402_drive.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim::hil {
namespace {

namespace co = fw::canopen;
namespace ds = fw::cia402;
using Kind = DriveFaultSpec::Kind;

constexpr int kDrives = ds::kDrivesPerBus;
constexpr int kMaxRxBatches = 4;
constexpr std::uint32_t kSendBudget_us = 1000;

std::size_t index_of(int strut, int k) {
  return static_cast<std::size_t>(strut * kDrives + k);
}

// An RPDO1 whose controlword (its first mapped object) is the quick stop command: bits 2..1 = 01.
bool is_quick_stop_rpdo(const hal::CanFrame& f) {
  static_assert(ds::kRpdo1Map[0].index == ds::kObjControlword);
  if ((f.id & co::kFunctionMask) != co::kCobRpdo1Base || f.dlc < 2) return false;
  const auto cw = static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
  return (cw & (ds::kCwEnableVoltage | ds::kCwQuickStop)) == ds::kCwEnableVoltage;
}

}  // namespace

DriveBuses::DriveBuses(std::array<hal::CanPort*, topo::kRods> ports,
                       std::vector<DriveFaultSpec> faults)
    : faults_(std::move(faults)) {
  ports_.reserve(ports.size());
  for (hal::CanPort* port : ports) ports_.emplace_back(*port);
  for (int s = 0; s < topo::kRods; ++s) {
    for (int k = 0; k < kDrives; ++k) {
      VirtualDriveConfig c;
      c.node_id = ds::drive_node_id(k);
      for (const DriveFaultSpec& f : faults_) {
        if (f.strut != s || f.drive != k) continue;
        if (f.kind == Kind::kSdoAbort) c.sdo_abort_on = f.object;
        // The error stays present until the drive's own error-reset EMCY (0x0000) at until_s.
        if (f.kind == Kind::kEmcy) c.emcy_duration_s = f.until_s >= 0 ? f.until_s - f.at_s : 1e9;
        if (f.kind == Kind::kBootFault) {
          c.power_up_in_fault = true;
          if (f.code != 0) c.power_up_error_code = f.code;
        }
      }
      drives_.push_back(std::make_unique<VirtualCia402Drive>(c));
    }
  }
}

DriveBuses::~DriveBuses() = default;

const VirtualCia402Drive& DriveBuses::drive(int strut, int k) const {
  return *drives_[index_of(strut, k)];
}

void DriveBuses::receive(std::uint64_t now_us) {
  for (int s = 0; s < topo::kRods; ++s) {
    const auto i = static_cast<std::size_t>(s);
    // A drive bus carries a handful of frames a cycle; the bound only stops a flood.
    ports_[i].drain(kMaxRxBatches, [&](const hal::CanFrame& frame) {
      ++counters_[i].frames_received;
      counters_[i].bits += static_cast<std::uint64_t>(can_frame_bits_on_wire(frame));
      if (quick_stop_after_us_ != 0 && frame.id == co::kCobSync &&
          frame.timestamp_us >= quick_stop_after_us_) {
        for (int k = 0; k < kDrives; ++k) {
          if (quick_stop_rx_us_[index_of(s, k)] == 0) ++syncs_before_quick_stop_[index_of(s, k)];
        }
      }
      if (quick_stop_after_us_ != 0 && is_quick_stop_rpdo(frame)) {
        const int node = frame.id & co::kNodeIdMask;
        if (node >= 1 && node <= kDrives) {
          std::uint64_t& at = quick_stop_rx_us_[index_of(s, node - 1)];
          if (at == 0 && frame.timestamp_us >= quick_stop_after_us_) at = frame.timestamp_us;
        }
      }
      for (int k = 0; k < kDrives; ++k) drives_[index_of(s, k)]->on_frame(frame, now_us, out_[i]);
    });
  }
}

void DriveBuses::command(VirtualRobot& robot) const {
  for (int s = 0; s < topo::kRods; ++s) {
    for (int k = 0; k < kDrives; ++k) {
      const VirtualCia402Drive& d = *drives_[index_of(s, k)];
      robot.set_motor_powered(topo::kStrutMuscles[s][k], d.motor_powered());
      robot.command_rest_length(topo::kStrutMuscles[s][k], d.commanded_rest_length_m());
    }
  }
}

void DriveBuses::measure(const VirtualRobot& robot) {
  for (int s = 0; s < topo::kRods; ++s) {
    for (int k = 0; k < kDrives; ++k) {
      const CableState c = robot.cable(topo::kStrutMuscles[s][k]);
      drives_[index_of(s, k)]->set_measured(c.rest_length_m, c.tension_N, c.stalled);
    }
  }
}

void DriveBuses::apply_faults(double run_time_s) {
  if (run_time_s < 0.0) return;
  for (DriveFaultSpec& f : faults_) {
    VirtualCia402Drive& d = *drives_[index_of(f.strut, f.drive)];
    const auto i = static_cast<std::size_t>(f.strut);
    if (!f.done && run_time_s >= f.at_s) {
      switch (f.kind) {
        case Kind::kFault:
          d.inject_fault(f.code);
          f.done = true;
          break;
        case Kind::kHeartbeatLost:
          d.set_heartbeat_lost(true);
          f.done = true;
          break;
        case Kind::kEmcy:
          d.send_emcy(f.code, out_[i]);
          f.done = true;
          break;
        case Kind::kSdoAbort:
        case Kind::kBootFault:
          f.done = true;  // at power-up, in the constructor
          break;
      }
    }
    if (f.kind == Kind::kHeartbeatLost && f.done && !f.ended && f.until_s >= 0 &&
        run_time_s >= f.until_s) {
      if (f.kind == Kind::kHeartbeatLost) d.set_heartbeat_lost(false);
      f.ended = true;
    }
  }
}

void DriveBuses::send(std::uint64_t now_us, double run_time_s) {
  apply_faults(run_time_s);
  for (int s = 0; s < topo::kRods; ++s) {
    const auto i = static_cast<std::size_t>(s);
    for (int k = 0; k < kDrives; ++k) drives_[index_of(s, k)]->tick(now_us, out_[i]);
    std::vector<hal::CanFrame>& out = out_[i];
    if (out.empty()) continue;
    const SentFrames sent = ports_[i].send(out, kSendBudget_us);
    counters_[i].frames_sent += sent.frames;
    counters_[i].send_failures += out.size() - sent.frames;
    counters_[i].bits += sent.bits;
    out.clear();
  }
}

}  // namespace sb::sim::hil
