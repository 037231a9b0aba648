#pragma once
// Typed views of the frames in kMessages. encode/decode only map struct fields to signal names;
// the bits and scales come from the table through signal_codec.hpp.
#include <array>
#include <cstdint>

#include "firmware/common/vec3.hpp"
#include "firmware/protocol/message_table.hpp"
#include "hal/can_frame.hpp"

namespace sb::fw::proto {

struct EstopMsg {
  bool stop = false;
  std::uint8_t sequence = 0;
  std::uint8_t source_node = 0;
  constexpr bool operator==(const EstopMsg&) const = default;
};

struct StrutStatusMsg {
  int strut = 0;
  bool contact_lo = false;
  bool contact_hi = false;
  bool contact_valid = false;
  std::uint8_t recovery = 0;  // RecoveryKind
  bool recovery_gave_up = false;
  bool drives_settled = false;
  std::uint8_t sequence = 0;
  std::uint8_t face = kUnknown8;
  std::uint8_t flop_state = kUnknown8;
  std::uint16_t pool_version = 0;
  std::uint8_t pool_crc8 = 0;
  std::uint8_t fault_word = 0;
  constexpr bool operator==(const StrutStatusMsg&) const = default;
};

struct GoalMsg {
  Vec3f direction_body{};  // unit vector; quantised to 1/32767 per component
  std::uint8_t sequence = 0;
  bool valid = false;  // false: the navigator asks every board to stop and hold
};

struct EndcapContactsMsg {
  int strut = 0;
  bool contact_lo = false;
  bool contact_hi = false;
  bool valid_lo = false;
  bool valid_hi = false;
  std::uint8_t sequence = 0;
  constexpr bool operator==(const EndcapContactsMsg&) const = default;
};

inline constexpr int kMusclesPerFrame = 4;

struct MuscleSetpointMsg {
  int strut = 0;
  std::array<float, kMusclesPerFrame> rest_length_m{};
};

struct MuscleRestLengthMsg {
  int strut = 0;
  std::array<float, kMusclesPerFrame> rest_length_m{};
};

struct MuscleTensionMsg {
  int strut = 0;
  std::array<float, kMusclesPerFrame> tension_N{};
};

enum class NodeState : std::uint8_t {
  kBooting = 0,
  kRunning = 1,
  kHolding = 2,
  kEstopped = 3,
  kFault = 4,
  kDuplicateId = 5,  // a strut board: another node sends status frames with this board's id
};

struct HeartbeatMsg {
  int node = 0;
  NodeState state = NodeState::kBooting;
  std::uint8_t sequence = 0;
  std::uint32_t uptime_s = 0;          // 24 bits on the bus
  std::uint8_t estop_source = 0xFF;    // strut boards: EstopLatch::source()
  std::uint16_t firmware_version = 0;  // strut boards: app::kFirmwareVersionId
  constexpr bool operator==(const HeartbeatMsg&) const = default;
};

// The policy-pool upload (firmware/upload). `session` is the host's node id: the instance of the
// host's frames, a field of the boards' answers. Codes are upload::AckKind / AbortReason values.
struct UploadBeginMsg {
  int session = 0;
  std::uint8_t targets = 0;  // bit r: strut r
  std::uint16_t size = 0;    // record bytes
  std::uint16_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  constexpr bool operator==(const UploadBeginMsg&) const = default;
};

struct UploadDataMsg {
  int session = 0;
  std::uint8_t sequence = 0;  // 1..127
  bool ack_request = false;
  std::array<std::uint8_t, kUploadDataBytes> data{};
  constexpr bool operator==(const UploadDataMsg&) const = default;
};

struct UploadEndMsg {
  int session = 0;
  std::uint32_t transfer_crc32 = 0;
  std::uint8_t frames = 0;
  constexpr bool operator==(const UploadEndMsg&) const = default;
};

struct UploadCancelMsg {
  int session = 0;
  std::uint8_t targets = 0;
  std::uint8_t reason = 0;
  constexpr bool operator==(const UploadCancelMsg&) const = default;
};

struct UploadAckMsg {
  int strut = 0;
  std::uint8_t session = 0;
  std::uint8_t kind = 0;
  std::uint8_t last_good = 0;
  std::uint8_t block_frames = 0;
  constexpr bool operator==(const UploadAckMsg&) const = default;
};

struct UploadAbortMsg {
  int strut = 0;
  std::uint8_t session = 0;
  std::uint8_t reason = 0;
  std::uint8_t detail = 0;
  std::uint8_t last_good = 0;
  constexpr bool operator==(const UploadAbortMsg&) const = default;
};

struct PoolQueryMsg {
  int session = 0;
  std::uint8_t targets = 0;
  constexpr bool operator==(const PoolQueryMsg&) const = default;
};

enum class SlotRole : std::uint8_t { kInactive = 0, kActive = 1, kPrevious = 2 };

struct PoolSlotMsg {
  int strut = 0;
  std::uint8_t slot = 0;
  SlotRole role = SlotRole::kInactive;
  std::uint8_t state = 0;          // fw::PoolError
  std::uint32_t pool_version = 0;  // low 24 bits
  std::uint32_t pool_crc32 = 0;
  constexpr bool operator==(const PoolSlotMsg&) const = default;
};

enum class SlotSigner : std::uint8_t { kNone = 0, kRobotKey = 1, kRotatedKey = 2, kOther = 3 };
inline constexpr int kOriginChars = 4;  // of the origin kind, in pool_slot_origin

struct PoolSlotOriginMsg {
  int strut = 0;
  std::uint8_t slot = 0;
  SlotSigner signer = SlotSigner::kNone;
  std::array<std::uint8_t, 3> signer_id{};
  std::array<char, kOriginChars> origin{};  // NUL-padded
  constexpr bool operator==(const PoolSlotOriginMsg&) const = default;
};

// The signed commands (firmware/command). `session` as for the upload; codes are
// command::Command / Result values.
struct CommandBeginMsg {
  int session = 0;
  std::uint8_t command = 0;
  std::uint8_t targets = 0;  // bit r: strut r
  std::uint16_t robot_id = 0;
  constexpr bool operator==(const CommandBeginMsg&) const = default;
};

struct CommandArgsMsg {
  int session = 0;
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  constexpr bool operator==(const CommandArgsMsg&) const = default;
};

struct CommandSignatureMsg {
  int session = 0;
  std::uint8_t part = 0;
  std::array<std::uint8_t, kSignaturePartBytes> data{};
  constexpr bool operator==(const CommandSignatureMsg&) const = default;
};

struct CommandReplyMsg {
  int strut = 0;
  std::uint8_t session = 0;
  std::uint8_t command = 0;
  std::uint8_t result = 0;
  std::uint8_t detail = 0;
  std::uint32_t challenge_tag = 0;
  constexpr bool operator==(const CommandReplyMsg&) const = default;
};

struct CommandNonceMsg {
  int session = 0;
  std::uint8_t strut = 0;
  std::uint64_t challenge = 0;  // 48 bits
  constexpr bool operator==(const CommandNonceMsg&) const = default;
};

struct CommandChallengeMsg {
  int strut = 0;
  std::uint64_t challenge = 0;  // 48 bits
  std::uint16_t robot_id = 0;
  constexpr bool operator==(const CommandChallengeMsg&) const = default;
};

// encode: false when the instance (strut / node) is out of the message's range.
// decode: false when the frame is not that message or is too short.
bool encode(const EstopMsg& m, hal::CanFrame& out);
bool encode(const StrutStatusMsg& m, hal::CanFrame& out);
bool encode(const GoalMsg& m, hal::CanFrame& out);
bool encode(const EndcapContactsMsg& m, hal::CanFrame& out);
bool encode(const MuscleSetpointMsg& m, hal::CanFrame& out);
bool encode(const MuscleRestLengthMsg& m, hal::CanFrame& out);
bool encode(const MuscleTensionMsg& m, hal::CanFrame& out);
bool encode(const HeartbeatMsg& m, hal::CanFrame& out);
bool encode(const UploadBeginMsg& m, hal::CanFrame& out);
bool encode(const UploadDataMsg& m, hal::CanFrame& out);
bool encode(const UploadEndMsg& m, hal::CanFrame& out);
bool encode(const UploadCancelMsg& m, hal::CanFrame& out);
bool encode(const UploadAckMsg& m, hal::CanFrame& out);
bool encode(const UploadAbortMsg& m, hal::CanFrame& out);
bool encode(const PoolQueryMsg& m, hal::CanFrame& out);
bool encode(const PoolSlotMsg& m, hal::CanFrame& out);
bool encode(const PoolSlotOriginMsg& m, hal::CanFrame& out);
bool encode(const CommandBeginMsg& m, hal::CanFrame& out);
bool encode(const CommandArgsMsg& m, hal::CanFrame& out);
bool encode(const CommandSignatureMsg& m, hal::CanFrame& out);
bool encode(const CommandReplyMsg& m, hal::CanFrame& out);
bool encode(const CommandNonceMsg& m, hal::CanFrame& out);
bool encode(const CommandChallengeMsg& m, hal::CanFrame& out);

bool decode(const hal::CanFrame& f, EstopMsg& out);
bool decode(const hal::CanFrame& f, StrutStatusMsg& out);
bool decode(const hal::CanFrame& f, GoalMsg& out);
bool decode(const hal::CanFrame& f, EndcapContactsMsg& out);
bool decode(const hal::CanFrame& f, MuscleSetpointMsg& out);
bool decode(const hal::CanFrame& f, MuscleRestLengthMsg& out);
bool decode(const hal::CanFrame& f, MuscleTensionMsg& out);
bool decode(const hal::CanFrame& f, HeartbeatMsg& out);
bool decode(const hal::CanFrame& f, UploadBeginMsg& out);
bool decode(const hal::CanFrame& f, UploadDataMsg& out);
bool decode(const hal::CanFrame& f, UploadEndMsg& out);
bool decode(const hal::CanFrame& f, UploadCancelMsg& out);
bool decode(const hal::CanFrame& f, UploadAckMsg& out);
bool decode(const hal::CanFrame& f, UploadAbortMsg& out);
bool decode(const hal::CanFrame& f, PoolQueryMsg& out);
bool decode(const hal::CanFrame& f, PoolSlotMsg& out);
bool decode(const hal::CanFrame& f, PoolSlotOriginMsg& out);
bool decode(const hal::CanFrame& f, CommandBeginMsg& out);
bool decode(const hal::CanFrame& f, CommandArgsMsg& out);
bool decode(const hal::CanFrame& f, CommandSignatureMsg& out);
bool decode(const hal::CanFrame& f, CommandReplyMsg& out);
bool decode(const hal::CanFrame& f, CommandNonceMsg& out);
bool decode(const hal::CanFrame& f, CommandChallengeMsg& out);

}  // namespace sb::fw::proto
