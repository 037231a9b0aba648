#pragma once
// The robot's yaw and planar position in the start frame, from the faces it lands on.
//
// The start frame is the ground frame of the face the robot rests on at reset (see
// flop_odometry.hpp). A landing is explained by the faces alone: across an edge (the one the
// board aimed for or another), that edge's step; onto a face sharing one vertex with the old one,
// the shorter way around that vertex (2 flops against 3: a pivot on an endcap, the face between
// too brief to be named). Any other landing is counted and only moves the face, since nothing
// says how far or which way the robot went.
#include <cstdint>

#include "firmware/navigation/flop_odometry.hpp"

namespace sb::fw::nav {

enum class LandingResult : std::uint8_t {
  kApplied = 0,          // across edge_slot
  kAppliedOtherEdge,     // across another edge of the old face than edge_slot
  kAppliedAroundVertex,  // two flops around the one vertex the faces share
  kNotStarted,           // no reset to a face yet: nothing to add the step to
  kOldFaceMismatch,      // the landing leaves a face other than the one held (one was missed)
  kNotAdjacent,          // the faces share no vertex (a tumble, or bad data)
  kBadArgument,          // a face or edge slot out of range
};

constexpr bool applied(LandingResult r) {
  return r == LandingResult::kApplied || r == LandingResult::kAppliedOtherEdge ||
         r == LandingResult::kAppliedAroundVertex;
}

class OdometryEstimate {
 public:
  // `table` must outlive the estimate; one table serves every board's estimates.
  OdometryEstimate(const FlopOdometryTable& table, float rod_length_m)
      : table_(&table), rod_length_m_(rod_length_m) {}

  void reset(int start_face);
  LandingResult on_landing(int old_face, int edge_slot, int new_face);

  bool started() const { return face_ >= 0; }
  int face() const { return face_; }
  // The current face's ground frame in the start frame: yaw in (-pi, pi], position in metres.
  float yaw_rad() const { return yaw_rad_; }
  float x_m() const { return x_m_; }
  float y_m() const { return y_m_; }
  std::uint32_t flops() const { return flops_; }  // edge steps applied (2 per vertex landing)
  std::uint32_t vertex_landings() const { return vertex_landings_; }
  std::uint32_t unexplained_landings() const { return unexplained_; }
  // Body -> start frame: the face down fixes all but yaw, the odometry gives the yaw.
  Mat3f start_from_body() const;

 private:
  const FlopOdometryTable* table_;
  float rod_length_m_;
  int face_ = -1;
  float yaw_rad_ = 0.0f;
  float x_m_ = 0.0f;
  float y_m_ = 0.0f;
  void apply(const FlopStep& step);

  std::uint32_t flops_ = 0;
  std::uint32_t vertex_landings_ = 0;
  std::uint32_t unexplained_ = 0;
};

// a wrapped into (-pi, pi].
float wrap_angle_rad(float a);

}  // namespace sb::fw::nav
