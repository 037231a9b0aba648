#include "sim_hal/episode/trajectory_logger.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "firmware/topology/geometry.hpp"

namespace sb::sim {
namespace {

void append(std::string& row, double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  row.append(buf, end);
  row.push_back(',');
}

void append(std::string& row, long v) {
  char buf[24];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  row.append(buf, end);
  row.push_back(',');
}

}  // namespace

TrajectoryLogger::TrajectoryLogger(const std::string& path, double rate_hz, double control_rate_hz,
                                   bool with_boards)
    : out_(path),
      periods_per_row_(std::max(1L, std::lround(control_rate_hz / rate_hz))),
      with_boards_(with_boards) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  std::string header = "time_s,com_x_m,com_y_m,com_z_m";
  for (int n = 0; n < topo::kNodes; ++n) {
    const std::string p = ",n" + std::to_string(n) + "_";
    header.append(p).append("x_m").append(p).append("y_m").append(p).append("z_m");
  }
  for (int c = 0; c < topo::kCables; ++c) header += ",rest" + std::to_string(c) + "_m";
  for (int c = 0; c < topo::kCables; ++c) header += ",tension" + std::to_string(c) + "_N";
  header += ",contacts,face_down";
  if (with_boards_) {
    for (int b = 0; b < topo::kRods; ++b) {
      const std::string p = ",b" + std::to_string(b) + "_";
      for (const char* field : {"alive", "face", "state", "fault", "recovery", "gave_up"}) {
        header.append(p).append(field);
      }
    }
  }
  out_ << header << '\n';
}

void TrajectoryLogger::record(const VirtualRobot& robot, const BoardTraces* boards) {
  if (++period_ % periods_per_row_ == 0) write_row(robot, boards);
}

void TrajectoryLogger::write_row(const VirtualRobot& robot, const BoardTraces* boards) {
  row_.clear();
  append(row_, robot.time_s());
  const Vec3 com = robot.com();
  for (double v : {com.x, com.y, com.z}) append(row_, v);
  for (int n = 0; n < topo::kNodes; ++n) {
    const Vec3 p = robot.node_position(n);
    for (double v : {p.x, p.y, p.z}) append(row_, v);
  }
  for (int c = 0; c < topo::kCables; ++c) append(row_, robot.cable(c).rest_length_m);
  for (int c = 0; c < topo::kCables; ++c) append(row_, robot.cable(c).tension_N);
  append(row_, static_cast<long>(robot.contact_bits()));
  append(row_, static_cast<long>(robot.face_down()));
  if (with_boards_) {
    static const BoardTraces kNoBoards{};
    for (const BoardTrace& b : boards != nullptr ? *boards : kNoBoards) {
      for (const long v : {long{b.alive}, long{b.face}, long{b.flop_state}, long{b.fault_word},
                           long{b.recovery}, long{b.recovery_gave_up}}) {
        append(row_, v);
      }
    }
  }
  row_.back() = '\n';
  out_ << row_;
}

}  // namespace sb::sim
