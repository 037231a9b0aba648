#include "sim_hal/canopen/virtual_drive_bus.hpp"

namespace sb::sim {

VirtualDriveBus::VirtualDriveBus(const VirtualDriveBusConfig& config) {
  for (int k = 0; k < size(); ++k) {
    VirtualDriveConfig c = config.drives[static_cast<std::size_t>(k)];
    c.node_id = fw::cia402::drive_node_id(k);
    drives_.push_back(std::make_unique<VirtualCia402Drive>(c));
  }
}

void VirtualDriveBus::on_frame(const hal::CanFrame& frame, std::uint64_t now_us,
                               std::vector<hal::CanFrame>& out) {
  for (auto& d : drives_) d->on_frame(frame, now_us, out);
}

void VirtualDriveBus::tick(std::uint64_t now_us, std::vector<hal::CanFrame>& out) {
  for (auto& d : drives_) d->tick(now_us, out);
}

}  // namespace sb::sim
