#include "firmware/strut_node.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <span>

namespace sb::fw {
namespace {

constexpr std::uint64_t kHeartbeatPeriod_us =
    std::uint64_t{proto::message(proto::MsgId::kHeartbeat).period_ms} * 1000u;

// The heartbeat's uptime signal saturates rather than wraps.
constexpr std::uint64_t kHeartbeatUptimeMax_s =
    (std::uint64_t{1} << proto::message(proto::MsgId::kHeartbeat)
                             .signals[proto::signal_index(proto::MsgId::kHeartbeat, "uptime")]
                             .bit_length) -
    1u;

constexpr hal::CanFilter whole_class(proto::MsgClass c) {
  return {proto::make_can_id(c, 0), proto::kClassMask};
}
constexpr hal::CanFilter exactly(std::uint16_t id) {
  return {id, hal::kMaxStandardId};
}

// The ranges a peer's status fields and a goal are checked against where they enter.
constexpr bool face_in_range(std::uint8_t v) {
  return v == proto::kUnknown8 || v < topo::kFaces;
}
constexpr bool flop_state_in_range(std::uint8_t v) {
  return v == proto::kUnknown8 || v < pool::kFlopStates;
}
// A goal to roll toward is a unit vector: its quantisation (1/32767 a component) moves the norm by
// under 1e-4; anything further off is not a navigator's.
constexpr float kGoalUnitTolerance = 1e-3f;
bool goal_in_range(const proto::GoalMsg& g) {
  if (!g.valid) return true;  // "stop and hold": the direction is not used
  return is_finite(g.direction_body) &&
         std::fabs(norm(g.direction_body) - 1.0f) <= kGoalUnitTolerance;
}

constexpr std::uint8_t to_u8_or_unknown(int v) {
  return (v >= 0 && v < proto::kUnknown8) ? static_cast<std::uint8_t>(v) : proto::kUnknown8;
}

}  // namespace

StrutNode::StrutNode(int strut_id, const StrutHardware& hardware, const Pool& builtin_pool,
                     const FirmwareConfig& config)
    : strut_(strut_id),
      valid_id_(strut_id >= 0 && strut_id < topo::kRods),
      hw_(hardware),
      config_(config),
      contacts_(strut_id, config.status_timeout_us),
      faces_(FaceEstimatorConfig{config.face_debounce_samples, config.face_hold_timeout_us,
                                 config.face_landing_window_us}),
      safety_job_(hardware.store),
      guard_(config.rest_length, config.max_target_step_m, config.feedback_timeout_us),
      recovery_(config.recovery),
      upload_(strut_id, hardware.can, hardware.store, trust_, config.rest_length, config.upload),
      command_(strut_id, hardware.can, hardware.store, trust_, config.rest_length, config.command,
               hardware.entropy) {
  // The settle window in cycles, within what the ring holds.
  const std::uint32_t period_us = config_.cycle_period_us > 0 ? config_.cycle_period_us : 1u;
  const std::uint32_t window = config_.recovery.settled_window_us / period_us;
  settle_window_cycles_ =
      window < 1 ? 1 : (window > kSettleRing - 1 ? kSettleRing - 1 : static_cast<int>(window));
  // Quantise and validate the built-in pool exactly as a stored one, so both report the same
  // CRC for the same targets.
  const Pool normalised = make_pool(builtin_pool.version, builtin_pool.targets_m);
  std::array<std::uint8_t, kPoolRecordBytes> record{};
  serialize_pool(normalised, record);
  builtin_valid_ = parse_pool(record, config_.rest_length, builtin_) == PoolError::kOk;
  if (!builtin_valid_) builtin_ = normalised;  // still used, clamped by the agents, and flagged
  pool_ = builtin_;
  telemetry_.pool_version = pool_.version;
  telemetry_.pool_crc32 = pool_.crc32;
}

bool StrutNode::init() {
  if (!valid_id_) return false;  // no filters, no pool, no cycles: a board without an id is off
  using proto::message;
  using proto::MsgClass;
  using proto::MsgId;
  const std::array<hal::CanFilter, 8> filters{
      whole_class(MsgClass::kEstop),
      whole_class(MsgClass::kStrutStatus),
      exactly(message(MsgId::kGoal).can_id(0)),
      // The host's half of class 9 (nodes 0..63), not the other boards' replies (64..).
      hal::CanFilter{proto::make_can_id(MsgClass::kSignedCommand, 0),
                     static_cast<std::uint16_t>(proto::kClassMask | 0x40u)},
      exactly(message(MsgId::kMuscleRestLength).can_id(strut_)),
      exactly(message(MsgId::kMuscleTension).can_id(strut_)),
      whole_class(MsgClass::kUploadRequest),
      // Last: only a board with a sink (sensors on the bus) wakes for its endcap readings.
      exactly(message(MsgId::kEndcapContacts).can_id(strut_)),
  };
  static_assert(filters.size() <= hal::kMaxCanFilters);
  const std::size_t used = sink_ != nullptr ? filters.size() : filters.size() - 1;
  const bool filtered = hw_.can.set_filters(std::span(filters.data(), used));
  load_pool();
  upload_.store_changed();  // the key just adopted judges the slots that pool_query reports
  last_counters_ = hw_.can.error_counters();
  init_us_ = hw_.clock.now_us();
  estop_.on_boot(init_us_, read_persisted_estop(hw_.store));
  telemetry_.safety_boot_state = estop_.boot_state();
  next_heartbeat_us_ = init_us_ + kHeartbeatPeriod_us;
  initialised_ = true;
  return filtered;
}

void StrutNode::load_pool() {
  key_error_ = load_rotated_key(hw_.store, trust_);
  apply_boot_pool(select_boot_pool(hw_.store, config_.rest_length, trust_, slot_buffer_));
}

void StrutNode::apply_boot_pool(const BootPool& boot) {
  const PoolError key_error = key_error_;
  pool_ = boot.slot >= 0 ? boot.record.pool : builtin_;
  telemetry_.pool_source = boot.slot >= 0 ? PoolSource::kStore : PoolSource::kBuiltIn;
  // A board without any stored pool is normal; one whose newest pool or second key is unusable
  // (or whose store cannot be opened) is not, even when it runs an older stored pool.
  const bool key_bad = key_error != PoolError::kOk && key_error != PoolError::kEmpty;
  pool_fault_ = (boot.error != PoolError::kOk && boot.error != PoolError::kNoActiveSlot) ||
                key_bad || (telemetry_.pool_source == PoolSource::kBuiltIn && !builtin_valid_);
  telemetry_.pool_error =
      (boot.error == PoolError::kOk || boot.error == PoolError::kNoActiveSlot) && key_bad
          ? key_error
          : boot.error;
  telemetry_.pool_version = pool_.version;
  telemetry_.pool_crc32 = pool_.crc32;
}

void StrutNode::clear_faults() {
  // An e-stop frame heard after the clear was judged survives it.
  if (!estop_.clear(command_.clear_judged_events())) ++telemetry_.clears_overtaken;
  telemetry_.fault_history = 0;
  bus_error_ = false;
  recovery_.reset();
}

// Fail-safe: a frame of the e-stop class that cannot be read (another id of the class, short,
// a reserved source) may have been a stop, so it latches and is counted.
void StrutNode::on_estop_frame(const hal::CanFrame& frame, std::uint64_t rx_us) {
  proto::EstopMsg msg;
  if (frame.id != proto::message(proto::MsgId::kEstop).can_id(0) || !proto::decode(frame, msg) ||
      msg.source_node >= kEstopSourceFirstReserved) {
    ++telemetry_.estop_unreadable;
    estop_.on_unreadable(rx_us);
    return;
  }
  if (msg.source_node != estop_seq_source_) {
    estop_seq_ = SequenceCheck{};
    estop_seq_source_ = msg.source_node;
  }
  estop_.on_estop(msg, rx_us);
  estop_seq_.on(msg.sequence, telemetry_.estop_sequence);
}

void StrutNode::persist_estop(std::uint64_t now_us) {
  if (safety_job_started_) {
    if (!worker_->idle()) return;
    safety_job_started_ = false;
    estop_.on_persisted(safety_job_.generation, safety_job_.ok, now_us);
  }
  if (!estop_.persist_due(now_us) || !worker_->idle()) return;
  safety_job_.record = estop_.record();
  safety_job_.generation = estop_.generation();
  if (!worker_->start(safety_job_)) return;
  safety_job_started_ = true;
  if (worker_->idle()) persist_estop(now_us);  // an inline worker: done already
}

void StrutNode::handle_frame(const hal::CanFrame& frame) {
  // Every age is counted from the port's receive stamp (the kernel's, on SocketCAN), not from the
  // cycle start: a frame that waited in the queue is that much older.
  const std::uint64_t rx_us = frame.timestamp_us;
  if (proto::class_of(frame.id) == proto::MsgClass::kEstop) {
    on_estop_frame(frame, rx_us);
    return;
  }
  int instance = -1;
  const proto::MessageDesc* m = proto::find_message(frame.id, &instance);
  if (m == nullptr) return;
  bool ok = true;
  switch (m->key) {
    case proto::MsgId::kStrutStatus: {
      proto::StrutStatusMsg msg;
      ok = proto::decode(frame, msg);
      if (ok) on_status(msg, rx_us);
      break;
    }
    case proto::MsgId::kGoal: {
      proto::GoalMsg msg;
      ok = proto::decode(frame, msg);
      if (ok) on_goal(msg, rx_us);
      break;
    }
    case proto::MsgId::kCommandBegin:
    case proto::MsgId::kCommandArgs:
    case proto::MsgId::kCommandNonce:
    case proto::MsgId::kCommandSignature:
      if (command_rate_.take(rx_us)) {
        command_.on_frame(frame, rx_us);
      } else {
        ++telemetry_.command_rate_refused;
      }
      break;
    case proto::MsgId::kUploadBegin:
    case proto::MsgId::kUploadData:
    case proto::MsgId::kUploadEnd:
    case proto::MsgId::kUploadCancel:
      upload_.on_frame(frame, rx_us);
      break;
    case proto::MsgId::kPoolQuery:
      if (pool_query_rate_.take(rx_us)) {
        upload_.on_frame(frame, rx_us);
      } else {
        ++telemetry_.pool_query_rate_refused;
      }
      break;
    case proto::MsgId::kMuscleRestLength:
    case proto::MsgId::kMuscleTension:
    case proto::MsgId::kEndcapContacts:
      if (instance == strut_ && sink_ != nullptr) sink_->on_frame(frame);
      break;
    default:
      break;
  }
  if (!ok) ++telemetry_.rx_rejected;
}

void StrutNode::on_status(const proto::StrutStatusMsg& msg, std::uint64_t rx_us) {
  if (msg.strut == strut_) {
    // A board never hears its own frames (SocketCAN does not loop a socket's frames back to it,
    // the in-process bus skips the sender): another node claims this id.
    ++telemetry_.duplicate_id_frames;
    duplicate_rx_.note(rx_us);
    return;
  }
  if (msg.strut < 0 || msg.strut >= topo::kRods || !face_in_range(msg.face) ||
      !flop_state_in_range(msg.flop_state)) {
    ++telemetry_.rx_out_of_range;
    return;
  }
  // Before the sequence check: a node forging a peer's stream can make the real frames look like
  // repeats, but cannot unsend them, so a booting board hears the e-stop bit whatever it forges.
  if ((msg.fault_word & kFaultEstop) != 0) peer_estop_rx_.note(rx_us);
  const auto s = static_cast<std::size_t>(msg.strut);
  if (!SequenceCheck::taken(status_seq_[s].on(msg.sequence, telemetry_.peer_status_sequence)))
    return;
  contacts_.on_status(msg.strut, msg.contact_lo, msg.contact_hi, msg.contact_valid, rx_us);
  reported_face_[s] = msg.face == proto::kUnknown8 ? kNoFace : msg.face;
  reported_rx_[s].note(rx_us);
  reported_settled_[s] = msg.drives_settled;
  reported_recovery_[s] =
      msg.recovery < kRecoveryKinds ? static_cast<RecoveryKind>(msg.recovery) : RecoveryKind::kNone;
  reported_flop_state_[s] = msg.flop_state == proto::kUnknown8 ? kNoFlopState : msg.flop_state;
}

void StrutNode::on_goal(const proto::GoalMsg& msg, std::uint64_t rx_us) {
  if (!goal_in_range(msg)) {
    ++telemetry_.rx_out_of_range;
    return;
  }
  // A frame the rate refuses leaves the sequence as it was: it was never taken.
  const SeqVerdict v = goal_seq_.classify(msg.sequence);
  if (SequenceCheck::taken(v) && !goal_rate_.take(rx_us)) {
    ++telemetry_.goal_rate_refused;
    return;
  }
  SequenceCheck::count(v, telemetry_.goal_sequence);
  if (!SequenceCheck::taken(v)) return;
  goal_seq_.take(msg.sequence);
  goal_ = msg;
  goal_rx_.note(rx_us);
}

void StrutNode::drain_bus() {
  for (int i = 0; i < config_.max_rx_frames_per_cycle; ++i) {
    hal::CanFrame frame;
    const hal::CanStatus st = hw_.can.poll(frame);
    if (st == hal::CanStatus::kWouldBlock) return;
    if (st != hal::CanStatus::kOk) {
      bus_error_ = true;
      return;
    }
    ++telemetry_.rx_frames;
    handle_frame(frame);
  }
  // Stopped at the bound: whatever is still queued waits a cycle (and ages by its stamp).
  ++telemetry_.rx_bound_cycles;
}

bool StrutNode::read_endcaps(std::uint64_t now_us) {
  std::array<hal::ContactReading, kEndcapsPerStrut> r{};
  for (int e = 0; e < kEndcapsPerStrut; ++e) {
    if (hw_.endcaps[e] != nullptr) r[e] = hw_.endcaps[e]->read();
    if (r[e].valid) {
      last_valid_reading_[e] = r[e];
    } else if (last_valid_reading_[e].valid &&
               !older_than(last_valid_reading_[e].stamp_us, now_us, config_.sensor_timeout_us)) {
      r[e] = last_valid_reading_[e];
    }
  }
  own_lo_ = r[0].in_contact;
  own_hi_ = r[1].in_contact;
  own_valid_ = r[0].valid && r[1].valid;
  return own_valid_;
}

bool StrutNode::read_feedback(std::uint64_t now_us,
                              std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback) {
  bool all_ok = true;
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    if (hw_.drives[k] == nullptr) {
      feedback[k] = hal::MuscleFeedback{};
      all_ok = false;
      continue;
    }
    feedback[k] = hw_.drives[k]->feedback();
    if (!feedback[k].valid ||
        older_than(feedback[k].stamp_us, now_us, config_.feedback_timeout_us)) {
      all_ok = false;
    }
  }
  return all_ok;
}

// Where the contacts leave a choice (a flop pivoting on an edge, a strut missing), a board keeps
// its own last face, and boards whose histories differ by one lost frame, or by a landing one of
// them saw a cycle before the others, could stay apart for as long as the choice lasts. So the
// lowest-numbered fresh board that names a face leads: a board takes that face whenever the shared
// contacts support it just as well as its own. A board naming no face leads nobody, a leader's own
// choice is never overridden, and a face the contacts contradict is never taken.
FaceEstimate StrutNode::follow_leader(FaceEstimate mine, std::uint64_t now_us) {
  for (int s = 0; s < topo::kRods; ++s) {
    if (s == strut_) {
      if (mine.known()) return mine;
      continue;
    }
    if (!peer_fresh(s, now_us) || reported_face_[s] == kNoFace) continue;
    if (reported_face_[s] != mine.face && faces_.follow(reported_face_[s], now_us)) {
      return faces_.estimate();
    }
    return mine;
  }
  return mine;
}

int StrutNode::stall_rank_to_join(int face, std::uint64_t now_us) const {
  if (face == kNoFace || !goal_.valid) return -1;
  // This board's own choice as it published it last cycle, against the peers' of that cycle.
  int mine = 1;
  const RankedSlots ranked = rank_flop_slots(face, goal_.direction_body);
  std::array<int, topo::kMaxFlopEdges> votes{};
  for (int s = 0; s < topo::kRods; ++s) {
    if (s == strut_ || !peer_fresh(s, now_us)) continue;
    if (reported_recovery_[s] == telemetry_.recovery &&
        reported_flop_state_[s] == telemetry_.flop_state) {
      ++mine;
    }
    if (reported_recovery_[s] != RecoveryKind::kStalledFlop) continue;
    const int rank = flop_edge_rank(ranked, face, reported_flop_state_[s]);
    if (rank >= 0) ++votes[static_cast<std::size_t>(rank)];
  }
  int best = 0;
  for (int r = 1; r < topo::kMaxFlopEdges; ++r) {
    if (votes[static_cast<std::size_t>(r)] > votes[static_cast<std::size_t>(best)]) best = r;
  }
  return votes[static_cast<std::size_t>(best)] > mine ? best : -1;
}

bool StrutNode::peer_fresh(int strut, std::uint64_t now_us) const {
  return reported_rx_[strut].fresh(now_us, config_.status_timeout_us);
}

bool StrutNode::note_settled(
    const std::array<hal::MuscleFeedback, topo::kMusclesPerStrut>& feedback, bool feedback_ok) {
  if (!feedback_ok) {
    settle_count_ = 0;
    return false;
  }
  const int window = settle_window_cycles_;
  auto& slot = settle_ring_[static_cast<std::size_t>(settle_head_)];
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) slot[k] = feedback[k].rest_length_m;
  const int newest = settle_head_;
  settle_head_ = (settle_head_ + 1) % kSettleRing;
  if (settle_count_ <= window) ++settle_count_;
  if (settle_count_ <= window) return false;
  const auto& old =
      settle_ring_[static_cast<std::size_t>((newest - window + kSettleRing) % kSettleRing)];
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    const float moved = slot[k] - old[k];
    if (moved > config_.recovery.settled_tolerance_m ||
        moved < -config_.recovery.settled_tolerance_m) {
      return false;
    }
  }
  return true;
}

bool StrutNode::any_peer_fresh(std::uint64_t now_us) const {
  for (int s = 0; s < topo::kRods; ++s) {
    if (s != strut_ && peer_fresh(s, now_us)) return true;
  }
  return false;
}

bool StrutNode::peer_reports_estop(std::uint64_t now_us) const {
  return peer_estop_rx_.fresh(now_us, config_.status_timeout_us);
}

bool StrutNode::all_settled(std::uint64_t now_us) const {
  if (!settled_published_) return false;
  for (int s = 0; s < topo::kRods; ++s) {
    if (s == strut_ || !peer_fresh(s, now_us)) continue;  // a silent board's drives are held
    if (!reported_settled_[s]) return false;
  }
  return true;
}

void StrutNode::send_status() {
  proto::StrutStatusMsg msg;
  msg.strut = strut_;
  msg.contact_lo = own_lo_;
  msg.contact_hi = own_hi_;
  msg.contact_valid = own_valid_;
  msg.recovery = static_cast<std::uint8_t>(telemetry_.recovery);
  msg.recovery_gave_up = telemetry_.recovery_gave_up;
  msg.drives_settled = settled_;
  msg.sequence = telemetry_.status_sequence;
  msg.face = to_u8_or_unknown(telemetry_.face.face);
  msg.flop_state = to_u8_or_unknown(telemetry_.flop_state);
  msg.pool_version = static_cast<std::uint16_t>(pool_.version & 0xFFFFu);
  msg.pool_crc8 = static_cast<std::uint8_t>(pool_.crc32 & 0xFFu);
  msg.fault_word = telemetry_.fault_word;
  hal::CanFrame frame;
  // Never wait: a full transmit queue costs this cycle's status, not the control loop's timing.
  if (!proto::encode(msg, frame) || hw_.can.send(frame, 0) != hal::CanStatus::kOk) {
    ++telemetry_.tx_failures;
    bus_error_ = true;
  }
  telemetry_.status_sequence = static_cast<std::uint8_t>(telemetry_.status_sequence + 1u);
}

void StrutNode::send_heartbeat(std::uint64_t now_us) {
  proto::HeartbeatMsg msg;
  msg.node = strut_;
  if (telemetry_.estop_latched || telemetry_.estop_boot_held) {
    msg.state = proto::NodeState::kEstopped;
  } else if (telemetry_.duplicate_id) {
    // Both boards that use this id say so on the bus (each hears the other's status frames).
    msg.state = proto::NodeState::kDuplicateId;
  } else if (telemetry_.fault_word != 0 || telemetry_.recovery_gave_up) {
    msg.state = proto::NodeState::kHolding;
  } else {
    msg.state = proto::NodeState::kRunning;
  }
  msg.sequence = heartbeat_sequence_;
  msg.uptime_s = static_cast<std::uint32_t>(
      std::min<std::uint64_t>((now_us - init_us_) / 1'000'000u, kHeartbeatUptimeMax_s));
  msg.estop_source = estop_.source();
  msg.firmware_version = firmware_version_;
  hal::CanFrame frame;
  if (!proto::encode(msg, frame) || hw_.can.send(frame, 0) != hal::CanStatus::kOk) {
    ++telemetry_.tx_failures;
    bus_error_ = true;
  }
  heartbeat_sequence_ = static_cast<std::uint8_t>(heartbeat_sequence_ + 1u);
}

void StrutNode::note_bus_counters() {
  const hal::CanErrorCounters c = hw_.can.error_counters();
  if (c.tx_dropped != last_counters_.tx_dropped || c.rx_overruns != last_counters_.rx_overruns ||
      c.error_frames != last_counters_.error_frames || c.bus_off != last_counters_.bus_off) {
    bus_error_ = true;
  }
  last_counters_ = c;
}

void StrutNode::step() {
  if (!initialised_) return;
  const std::uint64_t now_us = hw_.clock.now_us();

  drain_bus();
  estop_.update(now_us, any_peer_fresh(now_us), peer_reports_estop(now_us));
  persist_estop(now_us);
  // The own bits in the word are the ones this board published last cycle, not the fresh sample:
  // the other boards hold exactly those, so on a clean bus all six evaluate the same 12-bit word in
  // the same cycle and never disagree about the state, even while the robot lands on a new face.
  if (published_) contacts_.set_own(own_lo_, own_hi_, own_valid_, published_us_);
  const bool sensors_ok = read_endcaps(now_us);
  published_ = true;
  published_us_ = now_us;
  const ContactSnapshot snap = contacts_.snapshot(now_us);
  const std::uint8_t unknown = contacts_.unknown_struts(now_us);
  FaceEstimate face = follow_leader(faces_.update(snap, now_us), now_us);
  // With one strut missing the known bits still name the face (face_rule.hpp). With two, a flop
  // across a cable edge whose two apexes are both unknown changes no known bit, so the estimate
  // could be stale while looking right: the board claims no state (kFaultUnknownState holds).
  if (std::popcount(static_cast<unsigned>(unknown)) >= 2) face = FaceEstimate{};

  const bool goal_fresh = goal_.valid && goal_rx_.fresh(now_us, config_.goal_timeout_us);
  std::array<hal::MuscleFeedback, topo::kMusclesPerStrut> feedback{};
  const bool feedback_ok = read_feedback(now_us, feedback);
  note_bus_counters();
  // Like the contact bits, every board judges the drives by what was published last cycle, so
  // the six see the same thing in the same cycle.
  const bool settled_everywhere = all_settled(now_us);
  settled_ = note_settled(feedback, feedback_ok);

  RecoveryInputs rin;
  rin.now_us = now_us;
  rin.face = face.face;
  rin.may_recover = std::popcount(static_cast<unsigned>(unknown)) <= 1 && sensors_ok &&
                    goal_fresh && feedback_ok && !estop_.holds();
  rin.drives_settled = settled_everywhere;
  rin.have_word = faces_.has_accepted();
  rin.contacts = faces_.accepted_contacts();
  rin.known = faces_.accepted_known();
  rin.goal_body = goal_.direction_body;
  rin.join_stall_rank = stall_rank_to_join(face.face, now_us);
  const RecoveryDecision decision = recovery_.update(rin);
  // A guess is taken the same way a leader's face is: only where the contacts support it.
  if (decision.adopt_face != kNoFace && faces_.follow(decision.adopt_face, now_us)) {
    face = faces_.estimate();
  }
  const bool rolling = decision.action == RecoveryAction::kRoll;
  const int state = (face.known() && goal_fresh && rolling)
                        ? choose_flop_state(face.face, goal_.direction_body, decision.edge_rank)
                        : kNoFlopState;
  StrutTargets policy = telemetry_.policy_targets_m;
  if (state != kNoFlopState) policy = strut_targets_m(pool_, state, strut_, config_.rest_length);
  if (decision.action == RecoveryAction::kNeutral)
    policy.fill(config_.recovery.neutral_rest_length_m);

  unsigned faults = 0;
  if (estop_.latched()) faults |= kFaultEstop;
  if (!sensors_ok) faults |= kFaultSensorInvalid;
  if ((unknown & ~(1u << strut_)) != 0) faults |= kFaultStaleContacts;
  if (!face.known()) faults |= kFaultUnknownState;
  if (!goal_fresh || (face.known() && rolling && state == kNoFlopState)) faults |= kFaultNoGoal;
  if (!feedback_ok || !guard_.commands_all(now_us, feedback)) faults |= kFaultDriveFeedback;
  if (pool_fault_) faults |= kFaultPoolInvalid;
  if (bus_error_) faults |= kFaultBusError;
  const auto fault_word = static_cast<std::uint8_t>(faults);
  // The fault word stays the truth (a faceless rest is an unknown state); moving toward the
  // neutral shape is the one motion allowed without a face, and only on fresh data.
  const unsigned excused =
      decision.action == RecoveryAction::kNeutral ? unsigned{kFaultUnknownState} : 0u;
  const bool may_move = decision.action != RecoveryAction::kHold && !estop_.holds() &&
                        may_roll(static_cast<std::uint8_t>(fault_word & ~excused));

  const MuscleCommands cmd = guard_.apply(now_us, may_move, policy, feedback);
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    if (cmd.send[k] && hw_.drives[k] != nullptr)
      hw_.drives[k]->command_rest_length(cmd.rest_length_m[k]);
  }

  telemetry_.contacts = snap;
  telemetry_.unknown_struts = unknown;
  telemetry_.face = face;
  telemetry_.goal_fresh = goal_fresh;
  telemetry_.goal_body = goal_.direction_body;
  telemetry_.flop_state = state;
  telemetry_.policy_targets_m = policy;
  telemetry_.commands = cmd;
  telemetry_.fault_word = fault_word;
  telemetry_.fault_history = static_cast<std::uint8_t>(telemetry_.fault_history | fault_word);
  telemetry_.estop_latched = estop_.latched();
  telemetry_.estop_boot_held = estop_.boot_held();
  telemetry_.estop_holds = estop_.holds();
  telemetry_.estop_source = estop_.source();
  telemetry_.safety_write_failed = estop_.write_failed();
  telemetry_.recovery = recovery_.kind();
  telemetry_.recovery_gave_up = recovery_.gave_up();
  telemetry_.recovery_attempt = recovery_.attempt();
  telemetry_.recoveries = recovery_.counters();
  telemetry_.drives_settled = settled_;
  telemetry_.duplicate_id = duplicate_rx_.fresh(now_us, kHeartbeatPeriod_us);

  send_status();
  if (announce_version_ && now_us >= next_heartbeat_us_) {
    send_heartbeat(now_us);
    // On a fixed 1 s grid; after a stall, the next one a period from now, never a burst.
    next_heartbeat_us_ += kHeartbeatPeriod_us;
    if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + kHeartbeatPeriod_us;
  }
  // After the status frame, so a pool write (storage, signature) never delays it; only while no
  // muscle is driven.
  upload_.step(now_us, !may_move);
  switch (command_.step(now_us, !may_move, estop_.asserted(now_us), estop_.events())) {
    case CommandEffect::kPoolChanged:
      apply_boot_pool(command_.boot_pool());  // what a reboot would run now
      upload_.store_changed();                // the slots' roles: pool_query answers them anew
      break;
    case CommandEffect::kClearFaults:
      clear_faults();
      break;
    case CommandEffect::kNone:
      break;
  }
  settled_published_ = settled_;
  ++telemetry_.cycle_count;
}

}  // namespace sb::fw
