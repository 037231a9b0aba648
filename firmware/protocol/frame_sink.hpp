#pragma once
// Receives frames a StrutNode accepted but does not consume itself (its drives' feedback), so a
// CAN-backed drive can share the node's port without a second reader.
#include "hal/can_frame.hpp"

namespace sb::fw {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void on_frame(const hal::CanFrame& frame) = 0;
};

}  // namespace sb::fw
