#pragma once
// The e-stop latch and the boot hold (docs/ARCHITECTURE.md, "E-stop semantics").
//
// A stop source repeats its estop frame (stop = 1) every message-table period while it asserts.
// A frame latches the board and names its source; only a clear faults command signed with the
// robot key (firmware/command) releases it, and that command is refused while a frame was heard
// within kEstopAssertTimeout_us. A frame with stop = 0 changes nothing: releasing must be a
// deliberate, separate act.
//
// The latch is RAM, so a board that restarts while the others are latched must not roll: it boots
// held, and stays held until its first cycle in which it has heard the robot (a fresh peer's
// status, or, alone on the bus, kEstopAssertTimeout_us of listening), no fresh peer reports the
// e-stop bit and no frame was heard within the timeout. Once released (or cleared) it never looks
// at the peers' bits again: after a legitimate clear those bits are stale for a cycle or two, and
// re-latching from them would leave the robot stopped. The boot hold is not reported as the e-stop
// bit, or six boards booting together would hold each other forever; the heartbeat's
// estop_source says it. Six boards that boot together while a source repeats are held by its
// next frame, within a repeat period; until then the face is still being debounced.
#include <cstdint>

#include "firmware/common/freshness.hpp"
#include "firmware/protocol/message_table.hpp"
#include "firmware/protocol/messages.hpp"

namespace sb::fw {

inline constexpr std::uint32_t kEstopRepeatPeriod_us =
    std::uint32_t{proto::message(proto::MsgId::kEstop).period_ms} * 1000u;
// A source asserts while its frame was heard within three repeat periods: one or two lost frames
// do not end it.
inline constexpr std::uint32_t kEstopAssertTimeout_us = 3u * kEstopRepeatPeriod_us;
static_assert(kEstopRepeatPeriod_us > 0, "the estop frame must repeat (message table period)");

// estop_source values that are not a node id (the heartbeat's estop_source signal).
inline constexpr std::uint8_t kEstopSourceBootHold = 0xFE;
inline constexpr std::uint8_t kEstopSourceNone = 0xFF;

class EstopLatch {
 public:
  // At init(): the board holds from its first cycle.
  void on_boot(std::uint64_t now_us) {
    boot_us_ = now_us;
    boot_held_ = true;
  }

  void on_estop(const proto::EstopMsg& m, std::uint64_t now_us) {
    if (!m.stop) return;
    if (!latched_) source_ = m.source_node;  // the first source is the one that stopped it
    latched_ = true;
    heard_.note(now_us);
  }

  // A stop source's frame was heard within kEstopAssertTimeout_us.
  bool asserted(std::uint64_t now_us) const { return heard_.fresh(now_us, kEstopAssertTimeout_us); }

  // Once per cycle, after the bus was drained: ends the boot hold when the robot is clear.
  void update(std::uint64_t now_us, bool any_peer_fresh, bool fresh_peer_reports_estop) {
    if (!boot_held_) return;
    const bool heard_robot =
        any_peer_fresh || (now_us >= boot_us_ && now_us - boot_us_ >= kEstopAssertTimeout_us);
    if (heard_robot && !fresh_peer_reports_estop && !asserted(now_us)) boot_held_ = false;
  }

  // A clear faults command the board accepted (the caller checked asserted()).
  void clear() {
    latched_ = false;
    boot_held_ = false;
    source_ = kEstopSourceNone;
  }

  bool latched() const { return latched_; }
  bool boot_held() const { return boot_held_; }
  bool holds() const { return latched_ || boot_held_; }
  // Who stopped the board: the latching frame's source_node, kEstopSourceBootHold or
  // kEstopSourceNone.
  std::uint8_t source() const {
    if (latched_) return source_;
    return boot_held_ ? kEstopSourceBootHold : kEstopSourceNone;
  }

 private:
  bool latched_ = false;
  bool boot_held_ = false;
  RxStamp heard_;
  std::uint8_t source_ = kEstopSourceNone;
  std::uint64_t boot_us_ = 0;
};

}  // namespace sb::fw
