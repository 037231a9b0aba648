#pragma once
// The six drive buses of `hil run` / `hil serve --drives cia402`: their SocketCAN ports and the
// 24 virtual CiA 402 drives on them, opened together. Throws one line when a bus cannot be opened.
#include <memory>
#include <string>
#include <vector>

#include "hal/linux/socketcan_port.hpp"
#include "sim_hal/hil/drive_buses.hpp"

namespace sb::cli {

class HilDriveBuses {
 public:
  HilDriveBuses(const std::vector<std::string>& names,
                const std::vector<sim::hil::DriveFaultSpec>& faults);
  sim::hil::DriveBuses& buses() { return *buses_; }

 private:
  std::vector<std::unique_ptr<hal::SocketCanPort>> ports_;
  std::unique_ptr<sim::hil::DriveBuses> buses_;
};

}  // namespace sb::cli
