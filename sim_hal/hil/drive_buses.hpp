#pragma once
// The 24 muscle drives of HIL as CiA 402 drives: four virtual drives (nodes 1-4) on each strut's
// own drive bus, six buses, moving the virtual robot's motors. The boards run `strut-fw --drives
// cia402 --drive-bus vcanN`; the robot bus then carries no muscle frames.
//
// Per server cycle: receive() hands every drive its bus's frames (NMT, SDO, RPDOs; a SYNC makes it
// sample and answer with its TPDO), command() passes what each drive commands to its motor, the
// server steps the physics, measure() gives each drive its cable's new rest length and tension,
// and send() adds heartbeats and scheduled faults and puts every answer on the bus.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/topology/geometry.hpp"
#include "hal/can_port.hpp"
#include "sim_hal/hil/server_port.hpp"

namespace sb::sim {
class VirtualRobot;
class VirtualCia402Drive;
}  // namespace sb::sim

namespace sb::sim::hil {

// A fault the server injects into one drive. kSdoAbort and kBootFault take effect at power-up;
// the others at armed run time at_s (kHeartbeatLost until until_s, when given; kEmcy: the
// error stays present, and the drive sends its error-reset EMCY, code 0x0000, at until_s).
struct DriveFaultSpec {
  enum class Kind { kFault, kHeartbeatLost, kEmcy, kSdoAbort, kBootFault };
  int strut = 0;
  int drive = 0;  // 0..3, node drive + 1
  Kind kind = Kind::kFault;
  double at_s = 0.0;
  double until_s = -1.0;     // kHeartbeatLost: heartbeats resume; kEmcy: error reset; < 0: never
  std::uint16_t code = 0;    // kFault / kEmcy / kBootFault: the error code (0: a default)
  std::uint16_t object = 0;  // kSdoAbort: the object whose SDO access is aborted
  bool done = false;
  bool ended = false;
};

struct DriveBusCounters {
  std::uint64_t frames_received = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t bits = 0;  // both directions, on the wire
};

class DriveBuses {
 public:
  DriveBuses(std::array<hal::CanPort*, topo::kRods> ports, std::vector<DriveFaultSpec> faults);
  ~DriveBuses();
  DriveBuses(const DriveBuses&) = delete;
  DriveBuses& operator=(const DriveBuses&) = delete;

  void receive(std::uint64_t now_us);
  void command(VirtualRobot& robot) const;
  void measure(const VirtualRobot& robot);
  // run_time_s: armed run time (< 0 before the boards armed), for the fault schedule.
  void send(std::uint64_t now_us, double run_time_s);

  const DriveBusCounters& counters(int strut) const {
    return counters_[static_cast<std::size_t>(strut)];
  }
  const std::vector<DriveFaultSpec>& faults() const { return faults_; }
  const VirtualCia402Drive& drive(int strut, int k) const;
  // Kernel receive time of the first quick stop each drive was sent after `after_us` (0: none).
  std::uint64_t quick_stop_rx_us(int strut, int k) const {
    return quick_stop_rx_us_[static_cast<std::size_t>(strut * 4 + k)];
  }
  // SYNC frames (board cycles) on the strut's drive bus between the e-stop frame and drive k's
  // first quick stop: 0 when the e-stop came between two cycles, 1 when it came during one (that
  // cycle had drained its queue already), more when the board let a cycle pass.
  int syncs_before_quick_stop(int strut, int k) const {
    return syncs_before_quick_stop_[static_cast<std::size_t>(strut * 4 + k)];
  }
  // Start watching for quick stops (the time of the first e-stop frame heard).
  void watch_quick_stop(std::uint64_t after_us) { quick_stop_after_us_ = after_us; }

 private:
  void apply_faults(double run_time_s);

  std::vector<ServerPort> ports_;  // strut s's drive bus
  std::vector<DriveFaultSpec> faults_;
  std::vector<std::unique_ptr<VirtualCia402Drive>> drives_;  // strut * 4 + k
  std::array<std::uint64_t, topo::kRods * 4> quick_stop_rx_us_{};
  std::array<int, topo::kRods * 4> syncs_before_quick_stop_{};
  std::uint64_t quick_stop_after_us_ = 0;
  std::array<std::vector<hal::CanFrame>, topo::kRods> out_;
  std::array<DriveBusCounters, topo::kRods> counters_{};
};

}  // namespace sb::sim::hil
