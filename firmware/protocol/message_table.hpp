#pragma once
// The CAN message table: the single source of truth for every frame on the SUPERball bus.
//
// The codecs (signal_codec.hpp, messages.hpp), the strut firmware's filters, and the generated DBC
// and docs/protocol.md all read kMessages; no other code knows a bit position.
//
// Identifier plan: id = (class << 7) | node, 11 bits. A lower id wins arbitration, so the class
// number is the priority: e-stop outranks everything, then the strut status frames that carry the
// contact bits. Signals are little-endian (Intel, DBC "@1"); start_bit is the position of the
// signal's least significant bit in the payload read as one little-endian 64-bit word.
#include <array>
#include <cstdint>
#include <string_view>

namespace sb::fw::proto {

inline constexpr int kIdBits = 11;
inline constexpr int kNodeBits = 7;
inline constexpr std::uint16_t kNodeMask = (1u << kNodeBits) - 1u;
inline constexpr std::uint16_t kClassMask = static_cast<std::uint16_t>(0x7FFu & ~kNodeMask);
inline constexpr int kMaxClasses = 1 << (kIdBits - kNodeBits);

enum class MsgClass : std::uint8_t {
  kEstop = 0,
  kStrutStatus = 1,
  kGoal = 2,
  kEndcapSensors = 3,
  kMuscleSetpoint = 4,
  kMuscleFeedback = 5,
  kHeartbeat = 6,
  kUploadRequest = 7,  // policy-pool upload, host to boards (upload/upload_server.hpp)
  kUploadReply = 8,    // policy-pool upload, boards to host
  kSignedCommand = 9,  // activate / roll back / built-in / clear faults, signed (firmware/command)
  kHostControl = 10,   // reserved: its unsigned clear_faults moved to class 9
};

inline constexpr std::array<MsgClass, 1> kReservedClasses{MsgClass::kHostControl};

constexpr std::uint16_t make_can_id(MsgClass c, int node) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(c) << kNodeBits) |
                                    (static_cast<unsigned>(node) & kNodeMask));
}
constexpr MsgClass class_of(std::uint16_t can_id) {
  return static_cast<MsgClass>((can_id & 0x7FFu) >> kNodeBits);
}
constexpr int node_of(std::uint16_t can_id) {
  return can_id & kNodeMask;
}

enum class Sender : std::uint8_t {
  kAnyNode,        // e.g. e-stop buttons: whoever sees the danger
  kStrutBoard,     // one of the six strut boards
  kNavigator,      // the host or the virtual robot, whoever knows where to go
  kEndcapSensors,  // real sensor boards or the virtual robot
  kMuscleDrives,   // real motor drives or the virtual robot
  kHost,           // operator tools
};

constexpr std::string_view to_string(Sender s) {
  switch (s) {
    case Sender::kAnyNode:
      return "any";
    case Sender::kStrutBoard:
      return "strut board";
    case Sender::kNavigator:
      return "navigator";
    case Sender::kEndcapSensors:
      return "endcap sensors";
    case Sender::kMuscleDrives:
      return "muscle drives";
    case Sender::kHost:
      return "host";
  }
  return "?";
}

// Heartbeat nodes other than the strut boards (which use their strut id 0..5).
inline constexpr int kNavigatorNode = 8;
inline constexpr int kVirtualRobotNode = 9;
inline constexpr int kHostNode = 10;
// Upload sessions: the sending host's node id, 0..kUploadSessions-1, is the instance of its
// upload frames, so two hosts never send the same identifier.
inline constexpr int kUploadSessions = 16;
inline constexpr int kUploadDataBytes = 7;       // pool bytes per upload_data frame
inline constexpr int kSignaturePartBytes = 7;    // signature bytes per command_signature frame
inline constexpr std::uint8_t kUnknown8 = 0xFF;  // face / flop state not known

struct SignalDesc {
  const char* name = nullptr;
  std::uint8_t start_bit = 0;
  std::uint8_t bit_length = 0;
  double scale = 1.0;  // physical = raw * scale + offset
  double offset = 0.0;
  const char* unit = "";
  bool is_signed = false;
  const char* comment = "";
};

inline constexpr int kMaxSignals = 12;

// Table order; kMessages[int(id)].key == id.
enum class MsgId : std::uint8_t {
  kEstop,
  kStrutStatus,
  kGoal,
  kEndcapContacts,
  kMuscleSetpoint,
  kMuscleRestLength,
  kMuscleTension,
  kHeartbeat,
  kUploadBegin,
  kUploadData,
  kUploadEnd,
  kUploadCancel,
  kUploadAck,
  kUploadAbort,
  kPoolQuery,
  kPoolSlot,
  kPoolSlotOrigin,
  kCommandBegin,
  kCommandArgs,
  kCommandSignature,
  kCommandReply,
  kCommandNonce,
  kCommandChallenge,
};
inline constexpr int kMessageCount = 23;

struct MessageDesc {
  MsgId key{};
  const char* name = nullptr;
  MsgClass msg_class{};
  std::uint8_t node_base = 0;   // node of instance 0
  std::uint8_t node_count = 1;  // instances at consecutive nodes (e.g. one per strut)
  Sender sender{};
  std::uint16_t period_ms = 0;  // 0: sent on events only
  std::uint8_t dlc = 0;
  std::array<SignalDesc, kMaxSignals> signals{};
  const char* comment = "";

  constexpr std::uint16_t id_base() const { return make_can_id(msg_class, node_base); }
  constexpr std::uint16_t can_id(int instance) const {
    return make_can_id(msg_class, node_base + instance);
  }
  constexpr int signal_count() const {
    int n = 0;
    while (n < kMaxSignals && signals[n].name != nullptr) ++n;
    return n;
  }
  // Instance carried by can_id, or -1 when the id is not this message's.
  constexpr int instance_of(std::uint16_t id) const {
    if (class_of(id) != msg_class) return -1;
    const int k = node_of(id) - node_base;
    return (k >= 0 && k < node_count) ? k : -1;
  }
};

// Signal builders keep the table one line per signal.
constexpr SignalDesc flag(const char* name, int start, const char* comment) {
  return {.name = name,
          .start_bit = static_cast<std::uint8_t>(start),
          .bit_length = 1,
          .comment = comment};
}
constexpr SignalDesc uint_sig(const char* name, int start, int length, const char* comment) {
  return {.name = name,
          .start_bit = static_cast<std::uint8_t>(start),
          .bit_length = static_cast<std::uint8_t>(length),
          .comment = comment};
}
constexpr SignalDesc scaled(const char* name, int start, int length, bool is_signed, double scale,
                            const char* unit, const char* comment) {
  return {.name = name,
          .start_bit = static_cast<std::uint8_t>(start),
          .bit_length = static_cast<std::uint8_t>(length),
          .scale = scale,
          .unit = unit,
          .is_signed = is_signed,
          .comment = comment};
}

inline constexpr double kRestLengthScale_m = 0.0001;  // 0.1 mm
inline constexpr double kTensionScale_N = 0.1;
inline constexpr double kUnitVectorScale = 1.0 / 32767.0;

// clang-format off
inline constexpr std::array<MessageDesc, kMessageCount> kMessages{{
    {.key = MsgId::kEstop, .name = "estop", .msg_class = MsgClass::kEstop,
     .sender = Sender::kAnyNode, .period_ms = 100, .dlc = 3,
     .signals = {{
         flag("stop", 0, "1: stop now; every board holds its lengths until cleared"),
         uint_sig("sequence", 8, 8, "incremented by the sender per frame"),
         uint_sig("source_node", 16, 8, "node id of the sender, 0..250; the boards latch and "
                                        "report it (251..255: unreadable, and latches)"),
     }},
     .comment = "Emergency stop, repeated while the source asserts; latched by every board, in "
                "its store, until a signed clear_faults command, which is refused while a repeat "
                "is heard. Any other frame of class 0 latches too"},

    {.key = MsgId::kStrutStatus, .name = "strut_status", .msg_class = MsgClass::kStrutStatus,
     .node_count = 6, .sender = Sender::kStrutBoard, .period_ms = 10, .dlc = 8,
     .signals = {{
         flag("contact_lo", 0, "endcap 2r touches the ground"),
         flag("contact_hi", 1, "endcap 2r+1 touches the ground"),
         flag("contact_valid", 2, "1: both endcap sensors answered this cycle"),
         uint_sig("recovery", 3, 3, "0 rolling, 1 faceless rest, 2 two-face rest, "
                                    "3 ambiguous face, 4 stalled flop; control/recovery_kind.hpp"),
         flag("recovery_gave_up", 6, "1: a recovery reached its bound; the board holds"),
         flag("drives_settled", 7, "1: none of the board's muscles moved over the last 100 ms"),
         uint_sig("sequence", 8, 8, "incremented every cycle"),
         uint_sig("face", 16, 8, "base-face estimate 0..19, 255 unknown"),
         uint_sig("flop_state", 24, 8, "flop state 0..47, 255 none"),
         uint_sig("pool_version", 32, 16, "low 16 bits of the active pool version"),
         uint_sig("pool_crc8", 48, 8, "low 8 bits of the active pool's CRC-32"),
         uint_sig("fault_word", 56, 8, "why the board is not rolling; see safety/fault_word.hpp"),
     }},
     .comment = "Per strut, every cycle: its two contact bits, its state and its health"},

    {.key = MsgId::kGoal, .name = "goal", .msg_class = MsgClass::kGoal,
     .sender = Sender::kNavigator, .period_ms = 100, .dlc = 8,
     .signals = {{
         scaled("dir_x", 0, 16, true, kUnitVectorScale, "", "goal direction, body frame"),
         scaled("dir_y", 16, 16, true, kUnitVectorScale, "", "goal direction, body frame"),
         scaled("dir_z", 32, 16, true, kUnitVectorScale, "", "goal direction, body frame"),
         uint_sig("sequence", 48, 8, "incremented by the navigator per frame"),
         flag("valid", 56, "1: roll toward dir; 0: stop and hold"),
     }},
     .comment = "Unit goal direction in the robot's body frame"},

    {.key = MsgId::kEndcapContacts, .name = "endcap_contacts",
     .msg_class = MsgClass::kEndcapSensors, .node_count = 6, .sender = Sender::kEndcapSensors,
     .period_ms = 10, .dlc = 2,
     .signals = {{
         flag("contact_lo", 0, "endcap 2r touches the ground"),
         flag("contact_hi", 1, "endcap 2r+1 touches the ground"),
         flag("valid_lo", 2, "endcap 2r sensor reading is valid"),
         flag("valid_hi", 3, "endcap 2r+1 sensor reading is valid"),
         uint_sig("sequence", 8, 8, "incremented per sample"),
     }},
     .comment = "Endcap sensor readings of strut r, sensors to its board"},

    {.key = MsgId::kMuscleSetpoint, .name = "muscle_setpoint",
     .msg_class = MsgClass::kMuscleSetpoint, .node_count = 6, .sender = Sender::kStrutBoard,
     .period_ms = 10, .dlc = 8,
     .signals = {{
         scaled("rest_length_0", 0, 16, false, kRestLengthScale_m, "m", "muscle 0 target"),
         scaled("rest_length_1", 16, 16, false, kRestLengthScale_m, "m", "muscle 1 target"),
         scaled("rest_length_2", 32, 16, false, kRestLengthScale_m, "m", "muscle 2 target"),
         scaled("rest_length_3", 48, 16, false, kRestLengthScale_m, "m", "muscle 3 target"),
     }},
     .comment = "Target rest lengths of strut r's four muscles, board to its drives"},

    {.key = MsgId::kMuscleRestLength, .name = "muscle_rest_length",
     .msg_class = MsgClass::kMuscleFeedback, .node_count = 6, .sender = Sender::kMuscleDrives,
     .period_ms = 10, .dlc = 8,
     .signals = {{
         scaled("rest_length_0", 0, 16, false, kRestLengthScale_m, "m", "muscle 0 rest length"),
         scaled("rest_length_1", 16, 16, false, kRestLengthScale_m, "m", "muscle 1 rest length"),
         scaled("rest_length_2", 32, 16, false, kRestLengthScale_m, "m", "muscle 2 rest length"),
         scaled("rest_length_3", 48, 16, false, kRestLengthScale_m, "m", "muscle 3 rest length"),
     }},
     .comment = "Measured rest lengths of strut r's four muscles, drives to the board"},

    {.key = MsgId::kMuscleTension, .name = "muscle_tension",
     .msg_class = MsgClass::kMuscleFeedback, .node_base = 8, .node_count = 6,
     .sender = Sender::kMuscleDrives, .period_ms = 50, .dlc = 8,
     .signals = {{
         scaled("tension_0", 0, 16, false, kTensionScale_N, "N", "muscle 0 tension"),
         scaled("tension_1", 16, 16, false, kTensionScale_N, "N", "muscle 1 tension"),
         scaled("tension_2", 32, 16, false, kTensionScale_N, "N", "muscle 2 tension"),
         scaled("tension_3", 48, 16, false, kTensionScale_N, "N", "muscle 3 tension"),
     }},
     .comment = "Cable tensions of strut r's four muscles (lower rate), drives to the board"},

    {.key = MsgId::kHeartbeat, .name = "heartbeat", .msg_class = MsgClass::kHeartbeat,
     .node_count = 16, .sender = Sender::kAnyNode, .period_ms = 1000, .dlc = 8,
     .signals = {{
         uint_sig("state", 0, 8, "0 booting, 1 running, 2 holding, 3 e-stopped, 4 fault, 5 duplicate id"),
         uint_sig("sequence", 8, 8, "incremented per frame"),
         scaled("uptime", 16, 24, false, 1.0, "s", "time since the node started"),
         uint_sig("estop_source", 40, 8, "strut boards: source_node of the e-stop that latched "
                                         "it; 251 a peer's e-stop bit at boot, 252 safety record "
                                         "lost, 253 an unreadable e-stop frame, 254 held at "
                                         "boot, 255 not held"),
         uint_sig("firmware_version", 48, 16, "strut boards: the first 4 hex digits of the "
                                              "image's git commit (strut-fw --version); else 0"),
     }},
     .comment = "Liveness of every node (navigator 8, virtual robot 9, host 10); a strut board "
                "sends it with its firmware version and who stopped it (its status frame says "
                "the rest)"},

    {.key = MsgId::kUploadBegin, .name = "upload_begin", .msg_class = MsgClass::kUploadRequest,
     .node_count = kUploadSessions, .sender = Sender::kHost, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("targets", 0, 6, "bit r: strut r takes part in this transfer"),
         uint_sig("size", 6, 10, "bytes of the pool record that follow"),
         uint_sig("pool_version", 16, 16, "low 16 bits of the record's pool version"),
         uint_sig("pool_crc32", 32, 32, "the record's pool CRC-32 (of its 96 target bytes)"),
     }},
     .comment = "Opens an upload of one pool record into the boards' inactive store slot; "
                "the instance is the host's session (node id)"},

    {.key = MsgId::kUploadData, .name = "upload_data", .msg_class = MsgClass::kUploadRequest,
     .node_base = kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("sequence", 0, 7, "frame number 1..127: bytes 7(n-1) .. 7n-1 of the record"),
         flag("ack_request", 7, "1: last frame of a block; every target answers upload_ack"),
         uint_sig("data", 8, 56, "7 record bytes, the first in the lowest byte"),
     }},
     .comment = "One segment of the record, to every target of the session at once"},

    {.key = MsgId::kUploadEnd, .name = "upload_end", .msg_class = MsgClass::kUploadRequest,
     .node_base = 2 * kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 5,
     .signals = {{
         uint_sig("transfer_crc32", 0, 32, "CRC-32 of all size bytes sent"),
         uint_sig("frames", 32, 7, "number of upload_data frames the record took"),
     }},
     .comment = "Closes the transfer: each target checks and stores the record, then answers"},

    {.key = MsgId::kUploadCancel, .name = "upload_cancel", .msg_class = MsgClass::kUploadRequest,
     .node_base = 3 * kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 2,
     .signals = {{
         uint_sig("targets", 0, 6, "bit r: strut r drops the session's transfer"),
         uint_sig("reason", 8, 8, "upload abort reason (upload/upload_codes.hpp)"),
     }},
     .comment = "The host gives up a transfer; the boards drop it and write nothing"},

    {.key = MsgId::kUploadAck, .name = "upload_ack", .msg_class = MsgClass::kUploadReply,
     .node_count = 6, .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 4,
     .signals = {{
         uint_sig("session", 0, 8, "the session (host node id) answered"),
         uint_sig("kind", 8, 8, "what is answered (upload/upload_codes.hpp)"),
         uint_sig("last_good", 16, 8, "every frame up to this one arrived; the host resends "
                                      "from the next"),
         uint_sig("block_frames", 24, 8, "most frames the host may send before an ack_request"),
     }},
     .comment = "A board's answer to upload_begin, to an ack_request and to upload_end"},

    {.key = MsgId::kUploadAbort, .name = "upload_abort", .msg_class = MsgClass::kUploadReply,
     .node_base = 8, .node_count = 6, .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 4,
     .signals = {{
         uint_sig("session", 0, 8, "the session refused or dropped"),
         uint_sig("reason", 8, 8, "upload abort reason (upload/upload_codes.hpp)"),
         uint_sig("detail", 16, 8, "busy: the holder's session; refused: the PoolError; "
                                   "bad sequence: the frame number"),
         uint_sig("last_good", 24, 8, "frames received in order when it stopped"),
     }},
     .comment = "A board refuses or ends a transfer; nothing was written"},

    {.key = MsgId::kPoolQuery, .name = "pool_query", .msg_class = MsgClass::kUploadRequest,
     .node_base = 4 * kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 1,
     .signals = {{
         uint_sig("targets", 0, 6, "bit r: strut r answers with one pool_slot per store slot"),
     }},
     .comment = "Asks the boards what their store slots hold (superball pools)"},

    {.key = MsgId::kPoolSlot, .name = "pool_slot", .msg_class = MsgClass::kUploadReply,
     .node_base = 16, .node_count = 6, .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("slot", 0, 1, "store slot 0 or 1"),
         uint_sig("role", 1, 2, "0 inactive, 1 active, 2 previous (activated before the active one)"),
         uint_sig("state", 3, 5, "the PoolError of the slot's record; 0: a pool the board accepts"),
         uint_sig("pool_version", 8, 24, "low 24 bits of the record's pool version"),
         uint_sig("pool_crc32", 32, 32, "the record's pool CRC-32"),
     }},
     .comment = "A board's answer to pool_query, one per slot"},

    {.key = MsgId::kPoolSlotOrigin, .name = "pool_slot_origin",
     .msg_class = MsgClass::kUploadReply, .node_base = 24, .node_count = 6,
     .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("slot", 0, 1, "store slot 0 or 1"),
         uint_sig("signer", 1, 2, "0 unsigned or empty, 1 the robot key, 2 the store's rotated "
                                  "key, 3 another key"),
         uint_sig("signer_id", 8, 24, "first 3 bytes of the signer's key id"),
         uint_sig("origin", 32, 32, "first 4 characters of the record's origin kind, the first "
                                    "in the lowest byte"),
     }},
     .comment = "Who signed a slot's record and where it came from; follows its pool_slot"},

    {.key = MsgId::kCommandBegin, .name = "command_begin", .msg_class = MsgClass::kSignedCommand,
     .node_count = kUploadSessions, .sender = Sender::kHost, .period_ms = 0, .dlc = 4,
     .signals = {{
         uint_sig("command", 0, 8, "command/command_codes.hpp: 1 query challenge (unsigned, "
                                   "answered at once), 2 activate, 3 roll back, 4 built-in pool, "
                                   "5 clear faults"),
         uint_sig("targets", 8, 6, "bit r: strut r is addressed (and named in the signature)"),
         uint_sig("robot_id", 16, 16, "the robot the command is for (its boards' robot_id); "
                                      "signed"),
     }},
     .comment = "Opens a signed command; command_args, one command_nonce per target and the "
                "command_signature parts follow; the instance is the host's session (node id)"},

    {.key = MsgId::kCommandArgs, .name = "command_args", .msg_class = MsgClass::kSignedCommand,
     .node_base = kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("pool_version", 0, 32, "activate: the pool version the board must hold"),
         uint_sig("pool_crc32", 32, 32, "activate: that pool's CRC-32; 0 for other commands"),
     }},
     .comment = "The signed command's arguments"},

    {.key = MsgId::kCommandSignature, .name = "command_signature",
     .msg_class = MsgClass::kSignedCommand, .node_base = 2 * kUploadSessions,
     .node_count = kUploadSessions, .sender = Sender::kHost, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("part", 0, 8, "0..9: bytes 7*part .. of the 64-byte Ed25519 signature"),
         uint_sig("data", 8, 56, "7 signature bytes, the first in the lowest byte"),
     }},
     .comment = "One part of the Ed25519 signature (robot key) over the command record"},

    {.key = MsgId::kCommandReply, .name = "command_reply", .msg_class = MsgClass::kSignedCommand,
     .node_base = 64, .node_count = 6, .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("session", 0, 8, "the session answered"),
         uint_sig("command", 8, 8, "the command answered"),
         uint_sig("result", 16, 8, "command/command_codes.hpp: 1 done, 3 busy, 4 stale "
                                   "challenge, ..."),
         uint_sig("detail", 24, 8, "done: 1 if what the board runs changed; busy: the holder"),
         uint_sig("challenge_tag", 32, 32, "low 32 bits of this board's challenge in the "
                                           "command answered (0: none)"),
     }},
     .comment = "A board's answer to a signed command, one per addressed board"},

    {.key = MsgId::kCommandNonce, .name = "command_nonce", .msg_class = MsgClass::kSignedCommand,
     .node_base = 3 * kUploadSessions, .node_count = kUploadSessions, .sender = Sender::kHost,
     .period_ms = 0, .dlc = 7,
     .signals = {{
         uint_sig("strut", 0, 8, "the target whose challenge this is, 0..5"),
         uint_sig("challenge", 8, 48, "that board's challenge, as its command_challenge said"),
     }},
     .comment = "One target's challenge in the signed command record; one per target"},

    {.key = MsgId::kCommandChallenge, .name = "command_challenge",
     .msg_class = MsgClass::kSignedCommand, .node_base = 72, .node_count = 6,
     .sender = Sender::kStrutBoard, .period_ms = 0, .dlc = 8,
     .signals = {{
         uint_sig("challenge", 0, 48, "random, never 0; good for one verified command within its "
                                      "lifetime (command.challenge_lifetime_us)"),
         uint_sig("robot_id", 48, 16, "the robot this board belongs to (command.robot_id)"),
     }},
     .comment = "A board's answer to query challenge: what the next signed command must name"},
}};
// clang-format on

constexpr const MessageDesc& message(MsgId id) {
  return kMessages[static_cast<int>(id)];
}

constexpr bool table_is_in_key_order() {
  for (int i = 0; i < kMessageCount; ++i) {
    if (static_cast<int>(kMessages[i].key) != i) return false;
  }
  return true;
}
static_assert(table_is_in_key_order(), "kMessages must be listed in MsgId order");

// The message carrying can_id (and its instance), or nullptr.
constexpr const MessageDesc* find_message(std::uint16_t can_id, int* instance = nullptr) {
  for (const MessageDesc& m : kMessages) {
    const int k = m.instance_of(can_id);
    if (k >= 0) {
      if (instance != nullptr) *instance = k;
      return &m;
    }
  }
  return nullptr;
}

// Deliberately not constexpr: naming a signal that is not in the table fails to compile here.
inline void no_such_signal(const char* /*name*/) {}

consteval int signal_index(MsgId id, std::string_view name) {
  const MessageDesc& m = message(id);
  for (int i = 0; i < m.signal_count(); ++i) {
    if (std::string_view(m.signals[i].name) == name) return i;
  }
  no_such_signal("signal not in the message table");
  return -1;
}

}  // namespace sb::fw::proto
