#pragma once
// How long the robot stood: the times behind "a stop", shared by the lockstep runner and the HIL
// server. Fed once per cycle with the time of the cycle; the time since the previous update is
// charged to this cycle's state.
#include "sim_hal/lockstep/board_report.hpp"
#include "sim_hal/vec3.hpp"

namespace sb::sim {

struct StopStats {
  double unknown_state_s = 0.0;   // at least one live board reported its face unknown
  double unknown_at_end_s = 0.0;  // the same, in the run that lasts to the end
  // Between changes of the ground-truth resting face (a flop): a rest on no face never ends an
  // interval, and the interval still open at the end counts.
  double longest_without_state_change_s = 0.0;
  double without_state_change_at_end_s = 0.0;
  // The centre of mass stayed within kStillRadius_m (horizontal) of where the interval began.
  double longest_still_s = 0.0;
};

class StopMeter {
 public:
  static constexpr double kStillRadius_m = 0.1;

  // The run's clock starts at start_s with the centre of mass at com.
  void start(double start_s, const Vec3& com);
  // rest_truth: AgreementMeter::rest_truth of this cycle (a face, or not one).
  void update(double t_s, int rest_truth, const Vec3& com, const BoardReports& boards);
  StopStats stats() const;

 private:
  double last_t_s_ = 0.0;
  StopStats stats_{};
  int rest_face_ = -1;
  double changed_at_s_ = 0.0;
  Vec3 still_anchor_{};
  double still_since_s_ = 0.0;
};

}  // namespace sb::sim
