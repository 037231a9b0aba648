#pragma once
// The e-stop latch. An e-stop frame with stop = 1 latches it; only a host-control clear_faults
// frame carrying the key, addressed to this strut or to every board, releases it (so does a
// restart: the latch is RAM). A frame with stop = 0 changes nothing: releasing must be a
// deliberate, separate act.
#include "firmware/protocol/messages.hpp"

namespace sb::fw {

class EstopLatch {
 public:
  void on_estop(const proto::EstopMsg& m) {
    if (m.stop) latched_ = true;
  }
  // True when the frame is a valid clear for this strut (the caller also clears its fault history).
  bool on_host_control(const proto::HostControlMsg& m, int strut) {
    const bool for_me = m.target == proto::kBroadcastTarget || m.target == strut;
    if (m.command != proto::HostCommand::kClearFaults || m.key != proto::kHostControlKey ||
        !for_me) {
      return false;
    }
    latched_ = false;
    return true;
  }
  bool latched() const { return latched_; }

 private:
  bool latched_ = false;
};

}  // namespace sb::fw
