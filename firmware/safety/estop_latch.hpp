#pragma once
// The e-stop latch. An e-stop frame with stop = 1 latches it; only a clear faults command signed
// with the robot key (firmware/command, checked there) releases it (so does a restart: the latch
// is RAM). A frame with stop = 0 changes nothing: releasing must be a deliberate, separate act.
#include "firmware/protocol/messages.hpp"

namespace sb::fw {

class EstopLatch {
 public:
  void on_estop(const proto::EstopMsg& m) {
    if (m.stop) latched_ = true;
  }
  // A clear faults command the board accepted.
  void clear() { latched_ = false; }
  bool latched() const { return latched_; }

 private:
  bool latched_ = false;
};

}  // namespace sb::fw
