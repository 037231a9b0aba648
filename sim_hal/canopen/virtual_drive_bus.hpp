#pragma once
// The four virtual CiA 402 drives of one strut (nodes 1..4, drive k = node k + 1, in the order of
// topo::kStrutMuscles) on the strut's drive bus: every frame on the bus reaches each drive, and
// what they answer is collected in the order they answer. The HIL server runs one per strut.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "sim_hal/canopen/virtual_cia402_drive.hpp"

namespace sb::sim {

struct VirtualDriveBusConfig {
  // Drive k's configuration; its node_id is set to k + 1 whatever it says.
  std::array<VirtualDriveConfig, fw::cia402::kDrivesPerBus> drives{};
};

class VirtualDriveBus {
 public:
  explicit VirtualDriveBus(const VirtualDriveBusConfig& config = {});

  // A frame from the board (or another node) on this bus; the drives' answers go to out.
  void on_frame(const hal::CanFrame& frame, std::uint64_t now_us, std::vector<hal::CanFrame>& out);
  void tick(std::uint64_t now_us, std::vector<hal::CanFrame>& out);

  // The motor coupling of drive k (0..3).
  double commanded_rest_length_m(int k) const { return drive(k).commanded_rest_length_m(); }
  void set_measured(int k, double rest_length_m, double tension_N, bool stalled) {
    drive(k).set_measured(rest_length_m, tension_N, stalled);
  }

  VirtualCia402Drive& drive(int k) { return *drives_.at(static_cast<std::size_t>(k)); }
  const VirtualCia402Drive& drive(int k) const { return *drives_.at(static_cast<std::size_t>(k)); }
  static constexpr int size() { return fw::cia402::kDrivesPerBus; }

 private:
  std::vector<std::unique_ptr<VirtualCia402Drive>> drives_;
};

}  // namespace sb::sim
