#include "tools/cli/hil_drive_buses.hpp"

#include <array>
#include <stdexcept>

namespace sb::cli {

HilDriveBuses::HilDriveBuses(const std::vector<std::string>& names,
                             const std::vector<sim::hil::DriveFaultSpec>& faults) {
  std::array<hal::CanPort*, topo::kRods> ports{};
  if (names.size() != ports.size()) throw std::runtime_error("six drive buses are needed");
  for (std::size_t i = 0; i < names.size(); ++i) {
    hal::SocketCanOpenResult opened = hal::SocketCanPort::open(names[i].c_str());
    if (!opened.port) {
      throw std::runtime_error("drive bus of strut " + std::to_string(i) + ": " +
                               opened.error.message());
    }
    ports[i] = opened.port.get();
    ports_.push_back(std::move(opened.port));
  }
  buses_ = std::make_unique<sim::hil::DriveBuses>(ports, faults);
}

}  // namespace sb::cli
