#pragma once
// Writes a run as CSV, one row per logged control period: time_s, com_{x,y,z}_m,
// n<k>_{x,y,z}_m for the 12 nodes, rest<c>_m and tension<c>_N for the 24 cables, contacts (the
// 12-bit word, decimal), face_down. Numbers are written in shortest round-trip form.
#include <fstream>
#include <string>

#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {

class TrajectoryLogger {
 public:
  // Logs every max(1, round(control_rate / rate_hz)) control periods. Throws std::runtime_error
  // when the file cannot be opened.
  TrajectoryLogger(const std::string& path, double rate_hz, double control_rate_hz);
  // Call after each control period; writes a row when one is due.
  void record(const VirtualRobot& robot);
  // Writes a row now (e.g. the state at release, before the first period).
  void write_row(const VirtualRobot& robot);

 private:
  std::ofstream out_;
  long periods_per_row_;
  long period_ = 0;
  std::string row_;
};

}  // namespace sb::sim
