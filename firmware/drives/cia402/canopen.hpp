#pragma once
// CANopen (CiA 301) as the drive bus uses it: the predefined connection set's COB-IDs, NMT, the
// heartbeat states, the SDO command specifiers and abort codes. Values are the spec's; the tests
// check them against the spec's tables written out literally (tests/unit/test_canopen_tables.cpp).
// Shared by the board's master (firmware/drives/cia402) and the virtual drive (sim_hal/canopen),
// so that the two sides cannot disagree on a number, only on behaviour.
#include <cstdint>

namespace sb::fw::canopen {

// Node ids 1..127; a strut's four drives are 1..4 (drive k of the strut = node k + 1).
inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;

// Predefined connection set (CiA 301 §7.3.5): COB-ID = function code base + node id.
inline constexpr std::uint16_t kCobNmt = 0x000;
inline constexpr std::uint16_t kCobSync = 0x080;
inline constexpr std::uint16_t kCobEmcyBase = 0x080;
inline constexpr std::uint16_t kCobTpdo1Base = 0x180;
inline constexpr std::uint16_t kCobRpdo1Base = 0x200;
inline constexpr std::uint16_t kCobTpdo2Base = 0x280;
inline constexpr std::uint16_t kCobRpdo2Base = 0x300;
inline constexpr std::uint16_t kCobSdoTxBase = 0x580;  // server -> client (the drive answers)
inline constexpr std::uint16_t kCobSdoRxBase = 0x600;  // client -> server (the master asks)
inline constexpr std::uint16_t kCobHeartbeatBase = 0x700;
inline constexpr std::uint16_t kNodeIdMask = 0x07F;
inline constexpr std::uint16_t kFunctionMask = 0x780;

// NMT module control: byte 0 = command specifier, byte 1 = node id (0 = all nodes).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// The one byte of a heartbeat (and of the boot-up message, 0x00).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// SDO byte 0, bits 7..5: the command specifier.
inline constexpr std::uint8_t kSdoCsShift = 5;
enum class SdoClientCs : std::uint8_t {  // ccs, master -> drive
  kDownloadSegment = 0,
  kInitiateDownload = 1,
  kInitiateUpload = 2,
  kUploadSegment = 3,
  kAbort = 4,
};
enum class SdoServerCs : std::uint8_t {  // scs, drive -> master
  kUploadSegment = 0,
  kDownloadSegment = 1,
  kInitiateUpload = 2,
  kInitiateDownload = 3,
  kAbort = 4,
};
// Initiate download / upload response bits: n (bytes not holding data, bits 3..2), e (expedited,
// bit 1), s (size indicated, bit 0). Segments: t (toggle, bit 4), n (bits 3..1), c (last, bit 0).
inline constexpr std::uint8_t kSdoExpedited = 0x02;
inline constexpr std::uint8_t kSdoSizeIndicated = 0x01;
inline constexpr std::uint8_t kSdoToggle = 0x10;
inline constexpr std::uint8_t kSdoLastSegment = 0x01;

// SDO abort codes (CiA 301 §7.2.4.3.17, table 22): the ones either side uses.
enum class SdoAbort : std::uint32_t {
  kToggleNotAlternated = 0x0503'0000,
  kTimeout = 0x0504'0000,
  kCommandSpecifierInvalid = 0x0504'0001,
  kUnsupportedAccess = 0x0601'0000,
  kWriteOnly = 0x0601'0001,
  kReadOnly = 0x0601'0002,
  kObjectDoesNotExist = 0x0602'0000,
  kCannotMapToPdo = 0x0604'0041,
  kPdoLengthExceeded = 0x0604'0042,
  kGeneralIncompatibility = 0x0604'0043,
  kLengthMismatch = 0x0607'0010,
  kLengthTooHigh = 0x0607'0012,
  kLengthTooLow = 0x0607'0013,
  kSubIndexDoesNotExist = 0x0609'0011,
  kInvalidValue = 0x0609'0030,
  kValueTooHigh = 0x0609'0031,
  kValueTooLow = 0x0609'0032,
  kMaxLessThanMin = 0x0609'0036,
  kGeneralError = 0x0800'0000,
  kCannotStore = 0x0800'0020,
  kCannotStoreLocalControl = 0x0800'0021,
  kCannotStoreDeviceState = 0x0800'0022,
};

// Communication objects (CiA 301 §7.5).
inline constexpr std::uint16_t kObjDeviceType = 0x1000;
inline constexpr std::uint16_t kObjErrorRegister = 0x1001;
inline constexpr std::uint16_t kObjConsumerHeartbeatTime = 0x1016;  // sub n: node << 16 | ms
inline constexpr std::uint16_t kObjProducerHeartbeatTime = 0x1017;  // u16 ms
inline constexpr std::uint16_t kObjRpdoCommBase = 0x1400;
inline constexpr std::uint16_t kObjRpdoMappingBase = 0x1600;
inline constexpr std::uint16_t kObjTpdoCommBase = 0x1800;
inline constexpr std::uint16_t kObjTpdoMappingBase = 0x1A00;
// PDO communication parameter: sub 1 COB-ID (bit 31 set = PDO not valid), sub 2 transmission type.
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x8000'0000u;
inline constexpr std::uint8_t kPdoTransmissionSyncEvery = 0x01;  // on every SYNC
// A mapping entry: index << 16 | sub-index << 8 | length in bits.
constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 | bits;
}

// Device type of a CiA 402 servo drive: profile 402 (0x0192), additional information 0x0002.
inline constexpr std::uint32_t kDeviceTypeCia402Servo = 0x0002'0192;

}  // namespace sb::fw::canopen
