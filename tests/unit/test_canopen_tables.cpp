// The drive bus's shared numbers against the specifications' tables, written out here literally
// (CiA 301 v4.2: predefined connection set §7.3.5 table 74, NMT §7.2.8.3.1, heartbeat states
// table 69, SDO §7.2.4.3 and abort codes table 22; CiA 402-2 v4.1: statusword table 30 and
// controlword commands table 33), so that a typo in canopen.hpp or cia402_profile.hpp cannot
// pass just because the master and the virtual drive share it.
#include <gtest/gtest.h>

#include <cstdint>

#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"
#include "firmware/drives/cia402/drive_bus_map.hpp"

namespace co = sb::fw::canopen;
namespace ds = sb::fw::cia402;

TEST(CanopenTables, PredefinedConnectionSet) {
  // Function code (bits 10..7) << 7 | node id.
  EXPECT_EQ(co::kCobNmt, 0b0000u << 7);
  EXPECT_EQ(co::kCobSync, 0b0001u << 7);
  EXPECT_EQ(co::kCobEmcyBase, 0b0001u << 7);
  EXPECT_EQ(co::kCobTpdo1Base, 0b0011u << 7);
  EXPECT_EQ(co::kCobRpdo1Base, 0b0100u << 7);
  EXPECT_EQ(co::kCobTpdo2Base, 0b0101u << 7);
  EXPECT_EQ(co::kCobRpdo2Base, 0b0110u << 7);
  EXPECT_EQ(co::kCobSdoTxBase, 0b1011u << 7);
  EXPECT_EQ(co::kCobSdoRxBase, 0b1100u << 7);
  EXPECT_EQ(co::kCobHeartbeatBase, 0b1110u << 7);
  EXPECT_EQ(co::kNodeIdMask, 0x7Fu);
  EXPECT_EQ(co::kFunctionMask | co::kNodeIdMask, 0x7FFu);
  EXPECT_EQ(co::kMaxNodeId, 127);
}

TEST(CanopenTables, NmtAndHeartbeat) {
  EXPECT_EQ(static_cast<int>(co::NmtCommand::kStart), 1);
  EXPECT_EQ(static_cast<int>(co::NmtCommand::kStop), 2);
  EXPECT_EQ(static_cast<int>(co::NmtCommand::kEnterPreOperational), 128);
  EXPECT_EQ(static_cast<int>(co::NmtCommand::kResetNode), 129);
  EXPECT_EQ(static_cast<int>(co::NmtCommand::kResetCommunication), 130);
  EXPECT_EQ(static_cast<int>(co::NmtState::kBootUp), 0);
  EXPECT_EQ(static_cast<int>(co::NmtState::kStopped), 4);
  EXPECT_EQ(static_cast<int>(co::NmtState::kOperational), 5);
  EXPECT_EQ(static_cast<int>(co::NmtState::kPreOperational), 127);
}

TEST(CanopenTables, SdoCommandSpecifiers) {
  // Byte 0 of the spec's examples: expedited download of 4 bytes 0x23, its answer 0x60;
  // upload request 0x40, expedited answer of 2 bytes 0x4B; abort 0x80.
  const auto byte0 = [](auto cs) { return static_cast<int>(cs) << co::kSdoCsShift; };
  EXPECT_EQ(byte0(co::SdoClientCs::kInitiateDownload) | co::kSdoExpedited | co::kSdoSizeIndicated,
            0x23);
  EXPECT_EQ(byte0(co::SdoServerCs::kInitiateDownload), 0x60);
  EXPECT_EQ(byte0(co::SdoClientCs::kInitiateUpload), 0x40);
  EXPECT_EQ(byte0(co::SdoServerCs::kInitiateUpload) | (2 << 2) | co::kSdoExpedited |
                co::kSdoSizeIndicated,
            0x4B);
  EXPECT_EQ(byte0(co::SdoClientCs::kAbort), 0x80);
  EXPECT_EQ(byte0(co::SdoServerCs::kAbort), 0x80);
  EXPECT_EQ(byte0(co::SdoClientCs::kUploadSegment), 0x60);
  EXPECT_EQ(byte0(co::SdoServerCs::kDownloadSegment), 0x20);
  EXPECT_EQ(byte0(co::SdoClientCs::kDownloadSegment), 0x00);
  EXPECT_EQ(byte0(co::SdoServerCs::kUploadSegment), 0x00);
  EXPECT_EQ(co::kSdoToggle, 0x10);
}

TEST(CanopenTables, SdoAbortCodes) {
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kToggleNotAlternated), 0x05030000u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kTimeout), 0x05040000u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kCommandSpecifierInvalid), 0x05040001u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kUnsupportedAccess), 0x06010000u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kWriteOnly), 0x06010001u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kReadOnly), 0x06010002u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kObjectDoesNotExist), 0x06020000u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kCannotMapToPdo), 0x06040041u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kPdoLengthExceeded), 0x06040042u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kLengthMismatch), 0x06070010u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kLengthTooHigh), 0x06070012u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kLengthTooLow), 0x06070013u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kSubIndexDoesNotExist), 0x06090011u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kInvalidValue), 0x06090030u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kValueTooHigh), 0x06090031u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kValueTooLow), 0x06090032u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kGeneralError), 0x08000000u);
  EXPECT_EQ(static_cast<std::uint32_t>(co::SdoAbort::kCannotStoreDeviceState), 0x08000022u);
}

TEST(CanopenTables, PdoObjects) {
  EXPECT_EQ(co::kObjRpdoCommBase, 0x1400);
  EXPECT_EQ(co::kObjRpdoMappingBase, 0x1600);
  EXPECT_EQ(co::kObjTpdoCommBase, 0x1800);
  EXPECT_EQ(co::kObjTpdoMappingBase, 0x1A00);
  EXPECT_EQ(co::kPdoCobIdInvalid, 0x80000000u);
  // CiA 301's example: 0x6041 sub 0, 16 bits -> 0x60410010.
  EXPECT_EQ(co::pdo_map_entry(0x6041, 0, 16), 0x60410010u);
  EXPECT_EQ(co::pdo_map_entry(0x607A, 0, 32), 0x607A0020u);
  EXPECT_EQ(co::kDeviceTypeCia402Servo, 0x00020192u);
}

// Table 30, each row as the spec prints it: x = don't care, bit 15 first.
struct Row {
  ds::State state;
  const char* pattern;
};
constexpr Row kTable30[] = {
    {ds::State::kNotReadyToSwitchOn, "xxxxxxxxx0xx0000"},
    {ds::State::kSwitchOnDisabled, "xxxxxxxxx1xx0000"},
    {ds::State::kReadyToSwitchOn, "xxxxxxxxx01x0001"},
    {ds::State::kSwitchedOn, "xxxxxxxxx01x0011"},
    {ds::State::kOperationEnabled, "xxxxxxxxx01x0111"},
    {ds::State::kQuickStopActive, "xxxxxxxxx00x0111"},
    {ds::State::kFaultReactionActive, "xxxxxxxxx0xx1111"},
    {ds::State::kFault, "xxxxxxxxx0xx1000"},
};

bool matches(const char* pattern, std::uint16_t sw) {
  for (int i = 0; i < 16; ++i) {
    const char c = pattern[i];
    const bool bit = (sw >> (15 - i)) & 1u;
    if (c == '0' && bit) return false;
    if (c == '1' && !bit) return false;
  }
  return true;
}

TEST(Cia402Tables, StatuswordDecodingIsTable30ForEveryWord) {
  for (std::uint32_t sw = 0; sw <= 0xFFFF; ++sw) {
    ds::State expected = ds::State::kUnknown;
    for (const Row& r : kTable30) {
      if (matches(r.pattern, static_cast<std::uint16_t>(sw))) {
        ASSERT_EQ(expected, ds::State::kUnknown) << "two rows match " << sw;
        expected = r.state;
      }
    }
    ASSERT_EQ(ds::decode_statusword(static_cast<std::uint16_t>(sw)), expected) << sw;
  }
  for (const Row& r : kTable30) {
    EXPECT_EQ(ds::decode_statusword(ds::statusword_bits(r.state)), r.state);
  }
}

TEST(Cia402Tables, ControlwordCommandsAreTable33) {
  // Bits 7, 3, 2, 1, 0 (fault reset, enable operation, quick stop, enable voltage, switch on).
  EXPECT_EQ(ds::kCmdShutdown, 0b0'0110);
  EXPECT_EQ(ds::kCmdSwitchOn, 0b0'0111);
  EXPECT_EQ(ds::kCmdEnableOperation, 0b0'1111);
  EXPECT_EQ(ds::kCmdDisableVoltage, 0b0'0000);
  EXPECT_EQ(ds::kCmdQuickStop, 0b0'0010);
  EXPECT_EQ(ds::kCmdDisableOperation, 0b0'0111);
  EXPECT_EQ(ds::kCmdFaultReset, 0x80);
  EXPECT_EQ(ds::kCwSwitchOn | ds::kCwEnableVoltage | ds::kCwQuickStop | ds::kCwEnableOperation,
            ds::kCmdEnableOperation);
  EXPECT_EQ(ds::kCwFaultReset, 1u << 7);
  EXPECT_EQ(ds::kCwHalt, 1u << 8);
}

TEST(Cia402Tables, ObjectsAndModes) {
  EXPECT_EQ(ds::kObjErrorCode, 0x603F);
  EXPECT_EQ(ds::kObjControlword, 0x6040);
  EXPECT_EQ(ds::kObjStatusword, 0x6041);
  EXPECT_EQ(ds::kObjModesOfOperation, 0x6060);
  EXPECT_EQ(ds::kObjPositionActual, 0x6064);
  EXPECT_EQ(ds::kObjCurrentActual, 0x6078);
  EXPECT_EQ(ds::kObjTargetPosition, 0x607A);
  EXPECT_EQ(ds::kObjSoftwarePositionLimit, 0x607D);
  EXPECT_EQ(ds::kObjProfileVelocity, 0x6081);
  EXPECT_EQ(ds::kObjSupportedDriveModes, 0x6502);
  EXPECT_EQ(static_cast<int>(ds::Mode::kProfilePosition), 1);
  EXPECT_EQ(static_cast<int>(ds::Mode::kCyclicSyncPosition), 8);
  EXPECT_EQ(ds::kSupportsProfilePosition, 1u);
  EXPECT_EQ(ds::kSupportsCyclicSyncPosition, 0x80u);
  // Abort connection option code (CiA 402-2 0x6007): 0 no action, 1 fault signal, 2 disable
  // voltage, 3 quick stop.
  EXPECT_EQ(ds::kObjAbortConnectionOption, 0x6007);
  EXPECT_EQ(static_cast<int>(ds::AbortConnectionOption::kNoAction), 0);
  EXPECT_EQ(static_cast<int>(ds::AbortConnectionOption::kFaultSignal), 1);
  EXPECT_EQ(static_cast<int>(ds::AbortConnectionOption::kDisableVoltage), 2);
  EXPECT_EQ(static_cast<int>(ds::AbortConnectionOption::kQuickStop), 3);
  EXPECT_EQ(co::kObjConsumerHeartbeatTime, 0x1016);
}

TEST(DriveBusMap, PdosFitOneFrameAndNameMappableObjects) {
  EXPECT_EQ(ds::pdo_bits(ds::kRpdo1Map), 48);
  EXPECT_EQ(ds::pdo_bits(ds::kTpdo1Map), 64);
  EXPECT_EQ(ds::kRpdo1Map[0].index, ds::kObjControlword);
  EXPECT_EQ(ds::kTpdo1Map[0].index, ds::kObjStatusword);
  for (int k = 0; k < ds::kDrivesPerBus; ++k) EXPECT_EQ(ds::drive_node_id(k), k + 1);
}
