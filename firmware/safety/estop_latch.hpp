#pragma once
// The e-stop latch, persisted in the board's store, and the boot hold (docs/ARCHITECTURE.md,
// "E-stop semantics", where every rule is written down; tests/unit/test_safety.cpp and
// test_strut_node_estop.cpp hold them as tables).
//
// Holding is immediate and never waits for storage; releasing is the other way round: the board
// rolls only while the store holds the very state it runs (persisted()), so no restart of any
// number of boards can end a stop. A lost, damaged or unwritable record latches.
#include <cstdint>

#include "firmware/common/freshness.hpp"
#include "firmware/protocol/message_table.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/safety_record.hpp"

namespace sb::fw {

inline constexpr std::uint32_t kEstopRepeatPeriod_us =
    std::uint32_t{proto::message(proto::MsgId::kEstop).period_ms} * 1000u;
// A source asserts while its frame was heard within three repeat periods: one or two lost frames
// do not end it.
inline constexpr std::uint32_t kEstopAssertTimeout_us = 3u * kEstopRepeatPeriod_us;
static_assert(kEstopRepeatPeriod_us > 0, "the estop frame must repeat (message table period)");
// After a failed write of the safety record, the next try (the board holds meanwhile).
inline constexpr std::uint32_t kSafetyWriteRetry_us = 1'000'000;

// estop_source values that are not a node id (the heartbeat's estop_source signal). A frame whose
// source_node is one of them cannot be read.
inline constexpr std::uint8_t kEstopSourceFirstReserved = 0xFB;
inline constexpr std::uint8_t kEstopSourcePeer = 0xFB;        // a peer's e-stop bit, while booting
inline constexpr std::uint8_t kEstopSourceSafetyLost = 0xFC;  // safety record lost or unwritable
inline constexpr std::uint8_t kEstopSourceUnreadable = 0xFD;  // an e-stop-class frame unread
inline constexpr std::uint8_t kEstopSourceBootHold = 0xFE;
inline constexpr std::uint8_t kEstopSourceNone = 0xFF;

class EstopLatch {
 public:
  // At init(), with what the store held: the board holds from its first cycle, latched when the
  // record says so or cannot be trusted.
  void on_boot(std::uint64_t now_us, const PersistedEstop& stored) {
    boot_us_ = now_us;
    boot_held_ = true;
    boot_state_ = stored.state;
    if (stored.state == SafetyState::kOk || stored.state == SafetyState::kBlank) {
      latched_ = stored.state == SafetyState::kOk && stored.record.latched;
      source_ = latched_ ? stored.record.source : kEstopSourceNone;
      // Written again before the board may roll: a store that cannot keep a latch stops it.
      persisted_ = false;
    } else {
      latch(kEstopSourceSafetyLost);
    }
  }

  void on_estop(const proto::EstopMsg& m, std::uint64_t now_us) {
    if (!m.stop) return;
    heard(m.source_node, now_us);
  }
  // A frame in the e-stop class that cannot be read: it may have been a stop.
  void on_unreadable(std::uint64_t now_us) { heard(kEstopSourceUnreadable, now_us); }

  // A stop source's frame was heard within kEstopAssertTimeout_us.
  bool asserted(std::uint64_t now_us) const { return heard_.fresh(now_us, kEstopAssertTimeout_us); }

  // Once per cycle, after the bus was drained. A booting board latches on a fresh peer's e-stop
  // bit (it missed the stop), and is released once it heard the robot clear.
  void update(std::uint64_t now_us, bool any_peer_fresh, bool fresh_peer_reports_estop) {
    if (!boot_held_) return;
    if (fresh_peer_reports_estop) {
      latch(kEstopSourcePeer);
      boot_held_ = false;
      return;
    }
    const bool heard_robot =
        any_peer_fresh || (now_us >= boot_us_ && now_us - boot_us_ >= kEstopAssertTimeout_us);
    if (heard_robot && !asserted(now_us)) boot_held_ = false;
  }

  // Frames counted since boot: a clear judged at `judged_events` is void when one came after.
  std::uint32_t events() const { return events_; }

  // A clear faults the board accepted, whose unlatched record the store now holds. False (still
  // latched, the record to be written again) when a frame was heard after the clear was judged.
  bool clear(std::uint32_t judged_events) {
    if (judged_events != events_) {
      persisted_ = false;
      ++generation_;
      return false;
    }
    latched_ = false;
    boot_held_ = false;
    source_ = kEstopSourceNone;
    ++generation_;
    persisted_ = true;
    write_failed_ = false;
    return true;
  }

  // The record the store should hold, and whether it must still be written now.
  EstopRecord record() const { return {.latched = latched_, .source = source_}; }
  std::uint32_t generation() const { return generation_; }
  // Never for a store that could not be opened: there is nothing to write to.
  bool persist_due(std::uint64_t now_us) const {
    return !persisted_ && boot_state_ != SafetyState::kStoreUnavailable &&
           (!write_failed_ || older_than(failed_us_, now_us, kSafetyWriteRetry_us));
  }
  // The write of generation `generation` ended. A record the store cannot keep latches.
  void on_persisted(std::uint32_t generation, bool ok, std::uint64_t now_us) {
    write_failed_ = !ok;
    if (!ok) {
      failed_us_ = now_us;
      if (!latched_) latch(kEstopSourceSafetyLost);
      return;
    }
    if (generation == generation_) persisted_ = true;
  }

  bool latched() const { return latched_; }
  bool boot_held() const { return boot_held_; }
  bool persisted() const { return persisted_; }
  bool write_failed() const { return write_failed_; }
  SafetyState boot_state() const { return boot_state_; }
  bool holds() const { return latched_ || boot_held_ || !persisted_; }
  // Who stopped the board: the latching frame's source_node or a reserved source value.
  std::uint8_t source() const {
    if (latched_) return source_;
    return holds() ? kEstopSourceBootHold : kEstopSourceNone;
  }

 private:
  void heard(std::uint8_t source, std::uint64_t now_us) {
    latch(source);
    heard_.note(now_us);
    ++events_;
  }
  void latch(std::uint8_t source) {
    if (latched_) return;  // the first source is the one that stopped it
    latched_ = true;
    source_ = source;
    persisted_ = false;
    ++generation_;
  }

  bool latched_ = false;
  bool boot_held_ = false;
  bool persisted_ = false;
  bool write_failed_ = false;
  SafetyState boot_state_ = SafetyState::kRecordMissing;
  RxStamp heard_;
  std::uint8_t source_ = kEstopSourceNone;
  std::uint64_t boot_us_ = 0;
  std::uint64_t failed_us_ = 0;
  std::uint32_t events_ = 0;
  std::uint32_t generation_ = 0;
};

}  // namespace sb::fw
