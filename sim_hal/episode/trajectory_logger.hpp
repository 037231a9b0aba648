#pragma once
// Writes a run as CSV, one row per logged control period: time_s, com_{x,y,z}_m,
// n<k>_{x,y,z}_m for the 12 nodes, rest<c>_m and tension<c>_N for the 24 cables, contacts (the
// 12-bit word, decimal), face_down; with boards, then b<s>_{alive,face,state,fault,recovery,
// gave_up} for the six boards (what each one's status frame said: face and flop state -1 when
// unknown, the fault word and recovery kind as integers). Numbers are written in shortest
// round-trip form. `superball replay` (tools/replay) turns the file into a 3D page.
#include <array>
#include <fstream>
#include <string>

#include "firmware/topology/geometry.hpp"
#include "sim_hal/virtual_robot.hpp"

namespace sb::sim {

// Rows per second a person can watch in the replay without the file getting large (33 at
// 100 Hz control: one row every 3 periods).
inline constexpr double kTrajectoryRate_hz = 30.0;

// One board in one cycle, as its status frame says (telemetry in process).
struct BoardTrace {
  bool alive = false;
  int face = -1;
  int flop_state = -1;
  int fault_word = 0;
  int recovery = 0;
  bool recovery_gave_up = false;
};
using BoardTraces = std::array<BoardTrace, topo::kRods>;

class TrajectoryLogger {
 public:
  // Logs every max(1, round(control_rate / rate_hz)) control periods; with_boards adds the board
  // columns. Throws std::runtime_error when the file cannot be opened.
  TrajectoryLogger(const std::string& path, double rate_hz, double control_rate_hz,
                   bool with_boards = false);
  // Call after each control period; writes a row when one is due. boards: required when the
  // logger was made with_boards, ignored otherwise.
  void record(const VirtualRobot& robot, const BoardTraces* boards = nullptr);
  // Writes a row now (e.g. the state at release, before the first period).
  void write_row(const VirtualRobot& robot, const BoardTraces* boards = nullptr);

 private:
  std::ofstream out_;
  long periods_per_row_;
  long period_ = 0;
  bool with_boards_;
  std::string row_;
};

}  // namespace sb::sim
