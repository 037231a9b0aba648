#pragma once
// StrutNode has one FrameSink; a strut whose drives and sensors both sit on the bus needs the
// frames handed to both. Each sink ignores the ids that are not its own.
#include <array>
#include <cstddef>

#include "firmware/protocol/frame_sink.hpp"

namespace sb::fw {

template <std::size_t N>
class FrameFanout final : public FrameSink {
 public:
  explicit FrameFanout(const std::array<FrameSink*, N>& sinks) : sinks_(sinks) {}
  void on_frame(const hal::CanFrame& frame) override {
    for (FrameSink* s : sinks_) {
      if (s != nullptr) s->on_frame(frame);
    }
  }

 private:
  std::array<FrameSink*, N> sinks_;
};

}  // namespace sb::fw
