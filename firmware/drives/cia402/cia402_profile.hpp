#pragma once
// The CiA 402 drive profile as the drive bus uses it: the objects, the power state machine's
// statusword decoding (CiA 402-2 table 30) and its controlword commands (table 33). Shared by
// the board's master and the virtual drive; the tests check both tables literally.
#include <array>
#include <cstdint>

namespace sb::fw::cia402 {

inline constexpr std::uint16_t kObjAbortConnectionOption = 0x6007;  // i16
inline constexpr std::uint16_t kObjErrorCode = 0x603F;              // u16
inline constexpr std::uint16_t kObjControlword = 0x6040;            // u16
inline constexpr std::uint16_t kObjStatusword = 0x6041;             // u16
inline constexpr std::uint16_t kObjQuickStopOption = 0x605A;        // i16
inline constexpr std::uint16_t kObjFaultReactionOption = 0x605E;    // i16
inline constexpr std::uint16_t kObjModesOfOperation = 0x6060;       // i8
inline constexpr std::uint16_t kObjModesDisplay = 0x6061;           // i8
inline constexpr std::uint16_t kObjPositionActual = 0x6064;         // i32, position units
inline constexpr std::uint16_t kObjMaxCurrent = 0x6073;         // u16, per mille of rated current
inline constexpr std::uint16_t kObjMotorRatedCurrent = 0x6075;  // u32, mA
inline constexpr std::uint16_t kObjTorqueActual = 0x6077;       // i16, per mille of rated torque
inline constexpr std::uint16_t kObjCurrentActual = 0x6078;      // i16, per mille of rated current
inline constexpr std::uint16_t kObjTargetPosition = 0x607A;     // i32
inline constexpr std::uint16_t kObjSoftwarePositionLimit = 0x607D;  // sub 1 min, sub 2 max, i32
inline constexpr std::uint16_t kObjMaxMotorSpeed = 0x6080;          // u32
inline constexpr std::uint16_t kObjProfileVelocity = 0x6081;        // u32, position units per s
inline constexpr std::uint16_t kObjSupportedDriveModes = 0x6502;    // u32

// Modes of operation (0x6060) and their bits in 0x6502.
enum class Mode : std::int8_t {
  kProfilePosition = 1,
  kCyclicSyncPosition = 8,
};
inline constexpr std::uint32_t kSupportsProfilePosition = 1u << 0;
inline constexpr std::uint32_t kSupportsCyclicSyncPosition = 1u << 7;

// Quick stop option code (0x605A) 2: slow down on the quick stop ramp, then switch on disabled.
// Fault reaction option code (0x605E) 2: slow down on the quick stop ramp.
inline constexpr std::int16_t kQuickStopRampThenDisable = 2;
inline constexpr std::int16_t kFaultReactionQuickStopRamp = 2;
// Abort connection option code (0x6007): what the drive does on a connection loss (a heartbeat
// or life guard event, NMT leaving operational) while its power stage is on.
enum class AbortConnectionOption : std::int16_t {
  kNoAction = 0,
  kFaultSignal = 1,     // fault reaction (0x605E), then fault
  kDisableVoltage = 2,  // power stage off at once: switch on disabled
  kQuickStop = 3,       // quick stop command, then as 0x605A says
};

// Statusword bits.
inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kSwOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kSwFault = 1u << 3;
inline constexpr std::uint16_t kSwVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kSwQuickStop = 1u << 5;  // 0 = a quick stop is active
inline constexpr std::uint16_t kSwSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kSwWarning = 1u << 7;
inline constexpr std::uint16_t kSwRemote = 1u << 9;
inline constexpr std::uint16_t kSwTargetReached = 1u << 10;
inline constexpr std::uint16_t kSwInternalLimit = 1u << 11;
inline constexpr std::uint16_t kSwSetPointAcknowledge = 1u << 12;  // PP; CSP: follows command
inline constexpr std::uint16_t kSwFollowingError = 1u << 13;

// Controlword bits.
inline constexpr std::uint16_t kCwSwitchOn = 1u << 0;
inline constexpr std::uint16_t kCwEnableVoltage = 1u << 1;
inline constexpr std::uint16_t kCwQuickStop = 1u << 2;  // 0 = quick stop
inline constexpr std::uint16_t kCwEnableOperation = 1u << 3;
inline constexpr std::uint16_t kCwNewSetPoint = 1u << 4;           // PP
inline constexpr std::uint16_t kCwChangeSetImmediately = 1u << 5;  // PP
inline constexpr std::uint16_t kCwFaultReset = 1u << 7;            // rising edge
inline constexpr std::uint16_t kCwHalt = 1u << 8;

// Controlword commands (table 33): the value of bits 7, 3, 2, 1, 0.
inline constexpr std::uint16_t kCmdShutdown = 0x0006;
inline constexpr std::uint16_t kCmdSwitchOn = 0x0007;
inline constexpr std::uint16_t kCmdDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCmdQuickStop = 0x0002;
inline constexpr std::uint16_t kCmdDisableOperation = 0x0007;
inline constexpr std::uint16_t kCmdEnableOperation = 0x000F;
inline constexpr std::uint16_t kCmdFaultReset = 0x0080;

enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  // a statusword no row of the table matches
};

// Table 30: a state is statusword & mask == value.
struct StatuswordPattern {
  State state;
  std::uint16_t mask;
  std::uint16_t value;
};
inline constexpr std::array<StatuswordPattern, 8> kStatuswordTable{{
    {State::kNotReadyToSwitchOn, 0x004F, 0x0000},
    {State::kSwitchOnDisabled, 0x004F, 0x0040},
    {State::kReadyToSwitchOn, 0x006F, 0x0021},
    {State::kSwitchedOn, 0x006F, 0x0023},
    {State::kOperationEnabled, 0x006F, 0x0027},
    {State::kQuickStopActive, 0x006F, 0x0007},
    {State::kFaultReactionActive, 0x004F, 0x000F},
    {State::kFault, 0x004F, 0x0008},
}};

constexpr State decode_statusword(std::uint16_t statusword) {
  for (const StatuswordPattern& p : kStatuswordTable) {
    if ((statusword & p.mask) == p.value) return p.state;
  }
  return State::kUnknown;
}

// The statusword's state bits for a state (the table's value); the drive adds the other bits.
constexpr std::uint16_t statusword_bits(State s) {
  for (const StatuswordPattern& p : kStatuswordTable) {
    if (p.state == s) return p.value;
  }
  return 0;
}

const char* to_string(State s);

}  // namespace sb::fw::cia402
