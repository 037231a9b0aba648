#include "firmware/protocol/messages.hpp"

#include "firmware/protocol/signal_codec.hpp"

namespace sb::fw::proto {
namespace {

// The raw values of one frame of message M, addressed by the table's signal indices.
template <MsgId M>
struct Fields {
  static constexpr const MessageDesc& kDesc = message(M);
  RawSignals raw{};
  int instance = 0;

  void set(int i, std::int64_t v) { raw[i] = v; }
  void set_physical(int i, double v) { raw[i] = physical_to_raw(kDesc.signals[i], v); }
  std::int64_t get(int i) const { return raw[i]; }
  bool flag(int i) const { return raw[i] != 0; }
  std::uint8_t u8(int i) const { return static_cast<std::uint8_t>(raw[i]); }
  std::uint16_t u16(int i) const { return static_cast<std::uint16_t>(raw[i]); }
  float physical(int i) const {
    return static_cast<float>(raw_to_physical(kDesc.signals[i], raw[i]));
  }

  bool pack(hal::CanFrame& out) const { return pack_message<M>(instance, raw, out); }
  bool unpack(const hal::CanFrame& f) { return unpack_message<M>(f, raw, instance); }
};

namespace estop {
constexpr MsgId kId = MsgId::kEstop;
constexpr int kStop = signal_index(kId, "stop");
constexpr int kSequence = signal_index(kId, "sequence");
constexpr int kSource = signal_index(kId, "source_node");
}  // namespace estop

namespace status {
constexpr MsgId kId = MsgId::kStrutStatus;
constexpr int kContactLo = signal_index(kId, "contact_lo");
constexpr int kContactHi = signal_index(kId, "contact_hi");
constexpr int kContactValid = signal_index(kId, "contact_valid");
constexpr int kRecovery = signal_index(kId, "recovery");
constexpr int kRecoveryGaveUp = signal_index(kId, "recovery_gave_up");
constexpr int kDrivesSettled = signal_index(kId, "drives_settled");
constexpr int kSequence = signal_index(kId, "sequence");
constexpr int kFace = signal_index(kId, "face");
constexpr int kFlopState = signal_index(kId, "flop_state");
constexpr int kPoolVersion = signal_index(kId, "pool_version");
constexpr int kPoolCrc8 = signal_index(kId, "pool_crc8");
constexpr int kFaultWord = signal_index(kId, "fault_word");
}  // namespace status

namespace goal {
constexpr MsgId kId = MsgId::kGoal;
constexpr int kX = signal_index(kId, "dir_x");
constexpr int kY = signal_index(kId, "dir_y");
constexpr int kZ = signal_index(kId, "dir_z");
constexpr int kSequence = signal_index(kId, "sequence");
constexpr int kValid = signal_index(kId, "valid");
}  // namespace goal

namespace endcap {
constexpr MsgId kId = MsgId::kEndcapContacts;
constexpr int kContactLo = signal_index(kId, "contact_lo");
constexpr int kContactHi = signal_index(kId, "contact_hi");
constexpr int kValidLo = signal_index(kId, "valid_lo");
constexpr int kValidHi = signal_index(kId, "valid_hi");
constexpr int kSequence = signal_index(kId, "sequence");
}  // namespace endcap

namespace heartbeat {
constexpr MsgId kId = MsgId::kHeartbeat;
constexpr int kState = signal_index(kId, "state");
constexpr int kSequence = signal_index(kId, "sequence");
constexpr int kUptime = signal_index(kId, "uptime");
constexpr int kEstopSource = signal_index(kId, "estop_source");
constexpr int kFirmwareVersion = signal_index(kId, "firmware_version");
}  // namespace heartbeat

namespace origin {
constexpr MsgId kId = MsgId::kPoolSlotOrigin;
constexpr int kSlot = signal_index(kId, "slot");
constexpr int kSigner = signal_index(kId, "signer");
constexpr int kSignerId = signal_index(kId, "signer_id");
constexpr int kOrigin = signal_index(kId, "origin");
static_assert(message(kId).signals[kOrigin].bit_length == 8 * kOriginChars);
}  // namespace origin

namespace cmd_begin {
constexpr MsgId kId = MsgId::kCommandBegin;
constexpr int kCommand = signal_index(kId, "command");
constexpr int kTargets = signal_index(kId, "targets");
constexpr int kRobot = signal_index(kId, "robot_id");
}  // namespace cmd_begin

namespace cmd_args {
constexpr MsgId kId = MsgId::kCommandArgs;
constexpr int kVersion = signal_index(kId, "pool_version");
constexpr int kCrc = signal_index(kId, "pool_crc32");
}  // namespace cmd_args

namespace cmd_sig {
constexpr MsgId kId = MsgId::kCommandSignature;
constexpr int kPart = signal_index(kId, "part");
constexpr int kData = signal_index(kId, "data");
static_assert(message(kId).signals[kData].bit_length == 8 * kSignaturePartBytes);
}  // namespace cmd_sig

namespace cmd_reply {
constexpr MsgId kId = MsgId::kCommandReply;
constexpr int kSession = signal_index(kId, "session");
constexpr int kCommand = signal_index(kId, "command");
constexpr int kResult = signal_index(kId, "result");
constexpr int kDetail = signal_index(kId, "detail");
constexpr int kTag = signal_index(kId, "challenge_tag");
}  // namespace cmd_reply

namespace cmd_nonce {
constexpr MsgId kId = MsgId::kCommandNonce;
constexpr int kStrut = signal_index(kId, "strut");
constexpr int kChallenge = signal_index(kId, "challenge");
}  // namespace cmd_nonce

namespace cmd_challenge {
constexpr MsgId kId = MsgId::kCommandChallenge;
constexpr int kChallenge = signal_index(kId, "challenge");
constexpr int kRobot = signal_index(kId, "robot_id");
}  // namespace cmd_challenge

namespace begin {
constexpr MsgId kId = MsgId::kUploadBegin;
constexpr int kTargets = signal_index(kId, "targets");
constexpr int kSize = signal_index(kId, "size");
constexpr int kVersion = signal_index(kId, "pool_version");
constexpr int kCrc = signal_index(kId, "pool_crc32");
}  // namespace begin

namespace data {
constexpr MsgId kId = MsgId::kUploadData;
constexpr int kSequence = signal_index(kId, "sequence");
constexpr int kAckRequest = signal_index(kId, "ack_request");
constexpr int kData = signal_index(kId, "data");
static_assert(message(kId).signals[kData].bit_length == 8 * kUploadDataBytes);
}  // namespace data

namespace end {
constexpr MsgId kId = MsgId::kUploadEnd;
constexpr int kCrc = signal_index(kId, "transfer_crc32");
constexpr int kFrames = signal_index(kId, "frames");
}  // namespace end

namespace cancel {
constexpr MsgId kId = MsgId::kUploadCancel;
constexpr int kTargets = signal_index(kId, "targets");
constexpr int kReason = signal_index(kId, "reason");
}  // namespace cancel

namespace ack {
constexpr MsgId kId = MsgId::kUploadAck;
constexpr int kSession = signal_index(kId, "session");
constexpr int kKind = signal_index(kId, "kind");
constexpr int kLastGood = signal_index(kId, "last_good");
constexpr int kBlock = signal_index(kId, "block_frames");
}  // namespace ack

namespace abort_msg {
constexpr MsgId kId = MsgId::kUploadAbort;
constexpr int kSession = signal_index(kId, "session");
constexpr int kReason = signal_index(kId, "reason");
constexpr int kDetail = signal_index(kId, "detail");
constexpr int kLastGood = signal_index(kId, "last_good");
}  // namespace abort_msg

namespace query {
constexpr MsgId kId = MsgId::kPoolQuery;
constexpr int kTargets = signal_index(kId, "targets");
}  // namespace query

namespace slot {
constexpr MsgId kId = MsgId::kPoolSlot;
constexpr int kSlot = signal_index(kId, "slot");
constexpr int kRole = signal_index(kId, "role");
constexpr int kState = signal_index(kId, "state");
constexpr int kVersion = signal_index(kId, "pool_version");
constexpr int kCrc = signal_index(kId, "pool_crc32");
}  // namespace slot

// The three four-muscle frames list their muscles as signals 0..3 in order.
template <MsgId M>
constexpr bool muscles_are_signals_0_to_3() {
  const MessageDesc& m = message(M);
  if (m.signal_count() != kMusclesPerFrame) return false;
  for (int i = 0; i < kMusclesPerFrame; ++i) {
    if (m.signals[i].start_bit != 16 * i || m.signals[i].bit_length != 16) return false;
  }
  return true;
}
static_assert(muscles_are_signals_0_to_3<MsgId::kMuscleSetpoint>());
static_assert(muscles_are_signals_0_to_3<MsgId::kMuscleRestLength>());
static_assert(muscles_are_signals_0_to_3<MsgId::kMuscleTension>());

template <MsgId M>
bool encode_four(int strut, const std::array<float, kMusclesPerFrame>& values, hal::CanFrame& out) {
  Fields<M> f;
  f.instance = strut;
  for (int i = 0; i < kMusclesPerFrame; ++i) f.set_physical(i, values[i]);
  return f.pack(out);
}

template <MsgId M>
bool decode_four(const hal::CanFrame& frame, int& strut,
                 std::array<float, kMusclesPerFrame>& values) {
  Fields<M> f;
  if (!f.unpack(frame)) return false;
  strut = f.instance;
  for (int i = 0; i < kMusclesPerFrame; ++i) values[i] = f.physical(i);
  return true;
}

}  // namespace

bool encode(const EstopMsg& m, hal::CanFrame& out) {
  Fields<estop::kId> f;
  f.set(estop::kStop, m.stop);
  f.set(estop::kSequence, m.sequence);
  f.set(estop::kSource, m.source_node);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, EstopMsg& out) {
  Fields<estop::kId> f;
  if (!f.unpack(frame)) return false;
  out.stop = f.flag(estop::kStop);
  out.sequence = f.u8(estop::kSequence);
  out.source_node = f.u8(estop::kSource);
  return true;
}

bool encode(const StrutStatusMsg& m, hal::CanFrame& out) {
  Fields<status::kId> f;
  f.instance = m.strut;
  f.set(status::kContactLo, m.contact_lo);
  f.set(status::kContactHi, m.contact_hi);
  f.set(status::kContactValid, m.contact_valid);
  f.set(status::kRecovery, m.recovery);
  f.set(status::kRecoveryGaveUp, m.recovery_gave_up);
  f.set(status::kDrivesSettled, m.drives_settled);
  f.set(status::kSequence, m.sequence);
  f.set(status::kFace, m.face);
  f.set(status::kFlopState, m.flop_state);
  f.set(status::kPoolVersion, m.pool_version);
  f.set(status::kPoolCrc8, m.pool_crc8);
  f.set(status::kFaultWord, m.fault_word);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, StrutStatusMsg& out) {
  Fields<status::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.contact_lo = f.flag(status::kContactLo);
  out.contact_hi = f.flag(status::kContactHi);
  out.contact_valid = f.flag(status::kContactValid);
  out.recovery = f.u8(status::kRecovery);
  out.recovery_gave_up = f.flag(status::kRecoveryGaveUp);
  out.drives_settled = f.flag(status::kDrivesSettled);
  out.sequence = f.u8(status::kSequence);
  out.face = f.u8(status::kFace);
  out.flop_state = f.u8(status::kFlopState);
  out.pool_version = f.u16(status::kPoolVersion);
  out.pool_crc8 = f.u8(status::kPoolCrc8);
  out.fault_word = f.u8(status::kFaultWord);
  return true;
}

bool encode(const GoalMsg& m, hal::CanFrame& out) {
  Fields<goal::kId> f;
  f.set_physical(goal::kX, m.direction_body.x);
  f.set_physical(goal::kY, m.direction_body.y);
  f.set_physical(goal::kZ, m.direction_body.z);
  f.set(goal::kSequence, m.sequence);
  f.set(goal::kValid, m.valid);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, GoalMsg& out) {
  Fields<goal::kId> f;
  if (!f.unpack(frame)) return false;
  out.direction_body = {f.physical(goal::kX), f.physical(goal::kY), f.physical(goal::kZ)};
  out.sequence = f.u8(goal::kSequence);
  out.valid = f.flag(goal::kValid);
  return true;
}

bool encode(const EndcapContactsMsg& m, hal::CanFrame& out) {
  Fields<endcap::kId> f;
  f.instance = m.strut;
  f.set(endcap::kContactLo, m.contact_lo);
  f.set(endcap::kContactHi, m.contact_hi);
  f.set(endcap::kValidLo, m.valid_lo);
  f.set(endcap::kValidHi, m.valid_hi);
  f.set(endcap::kSequence, m.sequence);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, EndcapContactsMsg& out) {
  Fields<endcap::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.contact_lo = f.flag(endcap::kContactLo);
  out.contact_hi = f.flag(endcap::kContactHi);
  out.valid_lo = f.flag(endcap::kValidLo);
  out.valid_hi = f.flag(endcap::kValidHi);
  out.sequence = f.u8(endcap::kSequence);
  return true;
}

bool encode(const MuscleSetpointMsg& m, hal::CanFrame& out) {
  return encode_four<MsgId::kMuscleSetpoint>(m.strut, m.rest_length_m, out);
}
bool decode(const hal::CanFrame& f, MuscleSetpointMsg& out) {
  return decode_four<MsgId::kMuscleSetpoint>(f, out.strut, out.rest_length_m);
}
bool encode(const MuscleRestLengthMsg& m, hal::CanFrame& out) {
  return encode_four<MsgId::kMuscleRestLength>(m.strut, m.rest_length_m, out);
}
bool decode(const hal::CanFrame& f, MuscleRestLengthMsg& out) {
  return decode_four<MsgId::kMuscleRestLength>(f, out.strut, out.rest_length_m);
}
bool encode(const MuscleTensionMsg& m, hal::CanFrame& out) {
  return encode_four<MsgId::kMuscleTension>(m.strut, m.tension_N, out);
}
bool decode(const hal::CanFrame& f, MuscleTensionMsg& out) {
  return decode_four<MsgId::kMuscleTension>(f, out.strut, out.tension_N);
}

bool encode(const HeartbeatMsg& m, hal::CanFrame& out) {
  Fields<heartbeat::kId> f;
  f.instance = m.node;
  f.set(heartbeat::kState, static_cast<std::int64_t>(m.state));
  f.set(heartbeat::kSequence, m.sequence);
  f.set(heartbeat::kUptime, m.uptime_s);
  f.set(heartbeat::kEstopSource, m.estop_source);
  f.set(heartbeat::kFirmwareVersion, m.firmware_version);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, HeartbeatMsg& out) {
  Fields<heartbeat::kId> f;
  if (!f.unpack(frame)) return false;
  out.node = f.instance;
  out.state = static_cast<NodeState>(f.u8(heartbeat::kState));
  out.sequence = f.u8(heartbeat::kSequence);
  out.uptime_s = static_cast<std::uint32_t>(f.get(heartbeat::kUptime));
  out.estop_source = f.u8(heartbeat::kEstopSource);
  out.firmware_version = f.u16(heartbeat::kFirmwareVersion);
  return true;
}

bool encode(const UploadBeginMsg& m, hal::CanFrame& out) {
  Fields<begin::kId> f;
  f.instance = m.session;
  f.set(begin::kTargets, m.targets);
  f.set(begin::kSize, m.size);
  f.set(begin::kVersion, m.pool_version);
  f.set(begin::kCrc, m.pool_crc32);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadBeginMsg& out) {
  Fields<begin::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.targets = f.u8(begin::kTargets);
  out.size = f.u16(begin::kSize);
  out.pool_version = f.u16(begin::kVersion);
  out.pool_crc32 = static_cast<std::uint32_t>(f.get(begin::kCrc));
  return true;
}

bool encode(const UploadDataMsg& m, hal::CanFrame& out) {
  Fields<data::kId> f;
  f.instance = m.session;
  f.set(data::kSequence, m.sequence);
  f.set(data::kAckRequest, m.ack_request);
  std::uint64_t bytes = 0;
  for (int i = kUploadDataBytes - 1; i >= 0; --i) bytes = (bytes << 8) | m.data[i];
  f.set(data::kData, static_cast<std::int64_t>(bytes));
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadDataMsg& out) {
  Fields<data::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.sequence = f.u8(data::kSequence);
  out.ack_request = f.flag(data::kAckRequest);
  auto bytes = static_cast<std::uint64_t>(f.get(data::kData));
  for (int i = 0; i < kUploadDataBytes; ++i) {
    out.data[i] = static_cast<std::uint8_t>(bytes & 0xFFu);
    bytes >>= 8;
  }
  return true;
}

bool encode(const UploadEndMsg& m, hal::CanFrame& out) {
  Fields<end::kId> f;
  f.instance = m.session;
  f.set(end::kCrc, m.transfer_crc32);
  f.set(end::kFrames, m.frames);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadEndMsg& out) {
  Fields<end::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.transfer_crc32 = static_cast<std::uint32_t>(f.get(end::kCrc));
  out.frames = f.u8(end::kFrames);
  return true;
}

bool encode(const UploadCancelMsg& m, hal::CanFrame& out) {
  Fields<cancel::kId> f;
  f.instance = m.session;
  f.set(cancel::kTargets, m.targets);
  f.set(cancel::kReason, m.reason);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadCancelMsg& out) {
  Fields<cancel::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.targets = f.u8(cancel::kTargets);
  out.reason = f.u8(cancel::kReason);
  return true;
}

bool encode(const UploadAckMsg& m, hal::CanFrame& out) {
  Fields<ack::kId> f;
  f.instance = m.strut;
  f.set(ack::kSession, m.session);
  f.set(ack::kKind, m.kind);
  f.set(ack::kLastGood, m.last_good);
  f.set(ack::kBlock, m.block_frames);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadAckMsg& out) {
  Fields<ack::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.session = f.u8(ack::kSession);
  out.kind = f.u8(ack::kKind);
  out.last_good = f.u8(ack::kLastGood);
  out.block_frames = f.u8(ack::kBlock);
  return true;
}

bool encode(const UploadAbortMsg& m, hal::CanFrame& out) {
  Fields<abort_msg::kId> f;
  f.instance = m.strut;
  f.set(abort_msg::kSession, m.session);
  f.set(abort_msg::kReason, m.reason);
  f.set(abort_msg::kDetail, m.detail);
  f.set(abort_msg::kLastGood, m.last_good);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, UploadAbortMsg& out) {
  Fields<abort_msg::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.session = f.u8(abort_msg::kSession);
  out.reason = f.u8(abort_msg::kReason);
  out.detail = f.u8(abort_msg::kDetail);
  out.last_good = f.u8(abort_msg::kLastGood);
  return true;
}

bool encode(const PoolQueryMsg& m, hal::CanFrame& out) {
  Fields<query::kId> f;
  f.instance = m.session;
  f.set(query::kTargets, m.targets);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, PoolQueryMsg& out) {
  Fields<query::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.targets = f.u8(query::kTargets);
  return true;
}

bool encode(const PoolSlotMsg& m, hal::CanFrame& out) {
  Fields<slot::kId> f;
  f.instance = m.strut;
  f.set(slot::kSlot, m.slot);
  f.set(slot::kRole, static_cast<std::int64_t>(m.role));
  f.set(slot::kState, m.state);
  f.set(slot::kVersion, m.pool_version);
  f.set(slot::kCrc, m.pool_crc32);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, PoolSlotMsg& out) {
  Fields<slot::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.slot = f.u8(slot::kSlot);
  out.role = static_cast<SlotRole>(f.u8(slot::kRole));
  out.state = f.u8(slot::kState);
  out.pool_version = static_cast<std::uint32_t>(f.get(slot::kVersion));
  out.pool_crc32 = static_cast<std::uint32_t>(f.get(slot::kCrc));
  return true;
}

bool encode(const PoolSlotOriginMsg& m, hal::CanFrame& out) {
  Fields<origin::kId> f;
  f.instance = m.strut;
  f.set(origin::kSlot, m.slot);
  f.set(origin::kSigner, static_cast<std::int64_t>(m.signer));
  std::int64_t id = 0;
  for (int i = 2; i >= 0; --i) id = (id << 8) | m.signer_id[i];
  f.set(origin::kSignerId, id);
  std::int64_t text = 0;
  for (int i = kOriginChars - 1; i >= 0; --i)
    text = (text << 8) | static_cast<std::uint8_t>(m.origin[i]);
  f.set(origin::kOrigin, text);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, PoolSlotOriginMsg& out) {
  Fields<origin::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.slot = f.u8(origin::kSlot);
  out.signer = static_cast<SlotSigner>(f.u8(origin::kSigner));
  auto id = static_cast<std::uint64_t>(f.get(origin::kSignerId));
  for (auto& b : out.signer_id) {
    b = static_cast<std::uint8_t>(id & 0xFFu);
    id >>= 8;
  }
  auto text = static_cast<std::uint64_t>(f.get(origin::kOrigin));
  for (auto& c : out.origin) {
    c = static_cast<char>(text & 0xFFu);
    text >>= 8;
  }
  return true;
}

bool encode(const CommandBeginMsg& m, hal::CanFrame& out) {
  Fields<cmd_begin::kId> f;
  f.instance = m.session;
  f.set(cmd_begin::kCommand, m.command);
  f.set(cmd_begin::kTargets, m.targets);
  f.set(cmd_begin::kRobot, m.robot_id);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandBeginMsg& out) {
  Fields<cmd_begin::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.command = f.u8(cmd_begin::kCommand);
  out.targets = f.u8(cmd_begin::kTargets);
  out.robot_id = static_cast<std::uint16_t>(f.get(cmd_begin::kRobot));
  return true;
}

bool encode(const CommandArgsMsg& m, hal::CanFrame& out) {
  Fields<cmd_args::kId> f;
  f.instance = m.session;
  f.set(cmd_args::kVersion, m.pool_version);
  f.set(cmd_args::kCrc, m.pool_crc32);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandArgsMsg& out) {
  Fields<cmd_args::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.pool_version = static_cast<std::uint32_t>(f.get(cmd_args::kVersion));
  out.pool_crc32 = static_cast<std::uint32_t>(f.get(cmd_args::kCrc));
  return true;
}

bool encode(const CommandSignatureMsg& m, hal::CanFrame& out) {
  Fields<cmd_sig::kId> f;
  f.instance = m.session;
  f.set(cmd_sig::kPart, m.part);
  std::uint64_t bytes = 0;
  for (int i = kSignaturePartBytes - 1; i >= 0; --i) bytes = (bytes << 8) | m.data[i];
  f.set(cmd_sig::kData, static_cast<std::int64_t>(bytes));
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandSignatureMsg& out) {
  Fields<cmd_sig::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.part = f.u8(cmd_sig::kPart);
  auto bytes = static_cast<std::uint64_t>(f.get(cmd_sig::kData));
  for (int i = 0; i < kSignaturePartBytes; ++i) {
    out.data[i] = static_cast<std::uint8_t>(bytes & 0xFFu);
    bytes >>= 8;
  }
  return true;
}

bool encode(const CommandReplyMsg& m, hal::CanFrame& out) {
  Fields<cmd_reply::kId> f;
  f.instance = m.strut;
  f.set(cmd_reply::kSession, m.session);
  f.set(cmd_reply::kCommand, m.command);
  f.set(cmd_reply::kResult, m.result);
  f.set(cmd_reply::kDetail, m.detail);
  f.set(cmd_reply::kTag, m.challenge_tag);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandReplyMsg& out) {
  Fields<cmd_reply::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.session = f.u8(cmd_reply::kSession);
  out.command = f.u8(cmd_reply::kCommand);
  out.result = f.u8(cmd_reply::kResult);
  out.detail = f.u8(cmd_reply::kDetail);
  out.challenge_tag = static_cast<std::uint32_t>(f.get(cmd_reply::kTag));
  return true;
}

bool encode(const CommandNonceMsg& m, hal::CanFrame& out) {
  Fields<cmd_nonce::kId> f;
  f.instance = m.session;
  f.set(cmd_nonce::kStrut, m.strut);
  f.set(cmd_nonce::kChallenge, static_cast<std::int64_t>(m.challenge));
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandNonceMsg& out) {
  Fields<cmd_nonce::kId> f;
  if (!f.unpack(frame)) return false;
  out.session = f.instance;
  out.strut = f.u8(cmd_nonce::kStrut);
  out.challenge = static_cast<std::uint64_t>(f.get(cmd_nonce::kChallenge));
  return true;
}

bool encode(const CommandChallengeMsg& m, hal::CanFrame& out) {
  Fields<cmd_challenge::kId> f;
  f.instance = m.strut;
  f.set(cmd_challenge::kChallenge, static_cast<std::int64_t>(m.challenge));
  f.set(cmd_challenge::kRobot, m.robot_id);
  return f.pack(out);
}

bool decode(const hal::CanFrame& frame, CommandChallengeMsg& out) {
  Fields<cmd_challenge::kId> f;
  if (!f.unpack(frame)) return false;
  out.strut = f.instance;
  out.challenge = static_cast<std::uint64_t>(f.get(cmd_challenge::kChallenge));
  out.robot_id = static_cast<std::uint16_t>(f.get(cmd_challenge::kRobot));
  return true;
}

}  // namespace sb::fw::proto
