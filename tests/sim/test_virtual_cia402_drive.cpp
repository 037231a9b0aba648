// The virtual drive as a CANopen node and a motor controller: boot-up and NMT (CiA 301 §7.2.8),
// PDO mapping rules and SYNC-driven PDOs (§7.2.2, §7.5.2.35..38), heartbeat and EMCY layouts
// (§7.2.7, §7.2.8.3), CSP and PP motion (CiA 402-2 §12, §14), the quick stop ramp, and each
// fault, scheduled or on command. Frames and numbers are the specs', written out literally.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_hal/canopen/virtual_drive_bus.hpp"
#include "tests/sim/test_virtual_cia402_harness.hpp"

namespace sb::sim {
namespace {

using fw::canopen::NmtState;
using fw::cia402::State;
using testing::bytes_of;
using testing::DriveBench;
using testing::frame;
using Bytes = std::vector<std::uint8_t>;

// The winch written out: 4096 counts per motor turn, 35:1, 1 cm spool.
constexpr double kCountsPerM = 4096.0 * 35.0 / (2.0 * 3.14159265358979323846 * 0.01);

std::int32_t counts(double m) {
  return static_cast<std::int32_t>(std::lround(m * kCountsPerM));
}

std::vector<hal::CanFrame> with_id(const std::vector<hal::CanFrame>& frames, std::uint16_t id) {
  std::vector<hal::CanFrame> out;
  for (const hal::CanFrame& f : frames) {
    if (f.id == id) out.push_back(f);
  }
  return out;
}

std::int32_t i32_at(const hal::CanFrame& f, int at) {
  return static_cast<std::int32_t>(f.data[at] | f.data[at + 1] << 8 | f.data[at + 2] << 16 |
                                   static_cast<std::uint32_t>(f.data[at + 3]) << 24);
}
std::uint16_t u16_at(const hal::CanFrame& f, int at) {
  return static_cast<std::uint16_t>(f.data[at] | f.data[at + 1] << 8);
}

// The board's mapping, by SDO as CiA 301 prescribes: PDO invalid, count 0, entries, count, valid.
void map_like_the_board(DriveBench& bench) {
  EXPECT_EQ(bench.write32(0x1400, 1, 0x8000'0201), DriveBench::ok(0x1400, 1));
  EXPECT_EQ(bench.write8(0x1600, 0, 0), DriveBench::ok(0x1600, 0));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x6040'0010), DriveBench::ok(0x1600, 1));
  EXPECT_EQ(bench.write32(0x1600, 2, 0x607A'0020), DriveBench::ok(0x1600, 2));
  EXPECT_EQ(bench.write8(0x1600, 0, 2), DriveBench::ok(0x1600, 0));
  EXPECT_EQ(bench.write32(0x1400, 1, 0x0000'0201), DriveBench::ok(0x1400, 1));
  EXPECT_EQ(bench.write32(0x1800, 1, 0x8000'0181), DriveBench::ok(0x1800, 1));
  EXPECT_EQ(bench.write8(0x1A00, 0, 0), DriveBench::ok(0x1A00, 0));
  EXPECT_EQ(bench.write32(0x1A00, 1, 0x6041'0010), DriveBench::ok(0x1A00, 1));
  EXPECT_EQ(bench.write32(0x1A00, 2, 0x6064'0020), DriveBench::ok(0x1A00, 2));
  EXPECT_EQ(bench.write32(0x1A00, 3, 0x6078'0010), DriveBench::ok(0x1A00, 3));
  EXPECT_EQ(bench.write8(0x1A00, 0, 3), DriveBench::ok(0x1A00, 0));
  EXPECT_EQ(bench.write32(0x1800, 1, 0x0000'0181), DriveBench::ok(0x1800, 1));
}

hal::CanFrame rpdo(std::uint16_t cw, std::int32_t target) {
  const auto t = static_cast<std::uint32_t>(target);
  return frame(0x201, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                       static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8),
                       static_cast<std::uint8_t>(t >> 16), static_cast<std::uint8_t>(t >> 24)});
}

// Mapped, operational, mode set, enabled through RPDO + SYNC at 10 ms cycles, from 0.85 m.
struct Enabled {
  explicit Enabled(std::int8_t mode, VirtualDriveConfig config = {}) : bench(config) {
    map_like_the_board(bench);
    EXPECT_EQ(bench.write8(0x6060, 0, static_cast<std::uint8_t>(mode)), DriveBench::ok(0x6060, 0));
    EXPECT_EQ(bench.write32(0x607D, 1, static_cast<std::uint32_t>(counts(0.6))),
              DriveBench::ok(0x607D, 1));
    EXPECT_EQ(bench.write32(0x607D, 2, static_cast<std::uint32_t>(counts(1.1))),
              DriveBench::ok(0x607D, 2));
    bench.drive.set_measured(0.85, 100.0, false);
    bench.nmt(0x01, 0);
    for (const std::uint16_t cw :
         {std::uint16_t{0x0006}, std::uint16_t{0x0007}, std::uint16_t{0x000F}})
      cycle(cw, counts(0.85));
    EXPECT_EQ(bench.drive.state(), State::kOperationEnabled);
  }
  // One control cycle: RPDO, 10 ms, SYNC; the TPDO it answers.
  hal::CanFrame cycle(std::uint16_t cw, std::int32_t target) {
    bench.send(rpdo(cw, target));
    bench.run_ms(10, 10);
    const std::vector<hal::CanFrame> tpdo = with_id(bench.sync(), 0x181);
    EXPECT_EQ(tpdo.size(), 1u);
    return tpdo.empty() ? hal::CanFrame{} : tpdo[0];
  }
  DriveBench bench;
};

TEST(VirtualCia402Drive, BootUpMessageThenPreOperational) {
  DriveBench bench;
  ASSERT_EQ(bench.boot.size(), 1u);
  EXPECT_EQ(bench.boot[0].id, 0x701);
  EXPECT_EQ(bytes_of(bench.boot[0]), (Bytes{0x00}));
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kPreOperational);
}

TEST(VirtualCia402Drive, NodeIdsOutsideTheSpecsRangeAreRefused) {
  for (const int id : {0, 128, 255}) {
    VirtualDriveConfig c;
    c.node_id = static_cast<std::uint8_t>(id);
    EXPECT_THROW(VirtualCia402Drive{c}, std::invalid_argument);
  }
  VirtualDriveConfig c;
  c.node_id = 127;
  DriveBench bench(c);
  EXPECT_EQ(bench.boot[0].id, 0x77F);
}

TEST(VirtualCia402Drive, NmtCommandsAddressedAndBroadcast) {
  VirtualDriveConfig c;
  c.node_id = 5;
  DriveBench bench(c);
  EXPECT_EQ(bench.boot[0].id, 0x705);
  bench.nmt(0x01, 4);  // another node
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kPreOperational);
  bench.nmt(0x01, 5);
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kOperational);
  bench.nmt(0x02, 0);  // all nodes
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kStopped);
  bench.nmt(0x01, 0);
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kOperational);
  bench.nmt(0x80, 5);
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kPreOperational);
  bench.nmt(0x33, 5);  // no such command
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kPreOperational);
}

TEST(VirtualCia402Drive, ResetCommunicationKeepsTheDriveStateResetNodeDoesNot) {
  DriveBench bench;
  bench.expect_write16(0x1017, 0, 100);
  bench.expect_write16(0x6040, 0, 0x0006);
  EXPECT_EQ(bench.write32(0x607A, 0, 777), DriveBench::ok(0x607A, 0));
  bench.nmt(0x01, 1);
  std::vector<hal::CanFrame> out = bench.nmt(0x82, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x701);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x00}));
  EXPECT_EQ(bench.drive.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(bench.read_u32(0x1017, 0), 0u);  // communication object: default again
  EXPECT_EQ(bench.read_u32(0x607A, 0), 777u);
  EXPECT_EQ(bench.drive.state(), State::kReadyToSwitchOn);

  out = bench.nmt(0x81, 0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x00}));
  EXPECT_EQ(bench.read_u32(0x607A, 0), 0u);
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
}

TEST(VirtualCia402Drive, PdosOnlyInOperational) {
  DriveBench bench;
  EXPECT_TRUE(bench.sync().empty());  // pre-operational
  bench.nmt(0x01, 1);
  // The default mapping (CiA 402's predefined TPDO1): the statusword alone.
  std::vector<hal::CanFrame> out = bench.sync();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x181);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x40, 0x02}));
  // The default RPDO1: the controlword alone, actuated at the SYNC.
  EXPECT_TRUE(bench.send(frame(0x201, {0x06, 0x00})).empty());
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  out = bench.sync();
  EXPECT_EQ(bench.drive.state(), State::kReadyToSwitchOn);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x31, 0x02}));
  bench.nmt(0x02, 1);
  EXPECT_TRUE(bench.send(frame(0x201, {0x07, 0x00})).empty());
  EXPECT_TRUE(bench.sync().empty());
  EXPECT_EQ(bench.drive.state(), State::kReadyToSwitchOn);
  EXPECT_EQ(bench.drive.stats().rpdos_received, 1u);
  EXPECT_EQ(bench.drive.stats().tpdos_sent, 2u);
}

TEST(VirtualCia402Drive, TpdoThroughTheConfiguredMapping) {
  DriveBench bench;
  map_like_the_board(bench);
  bench.drive.set_measured(0.85, 300.0, false);
  bench.nmt(0x01, 1);
  const std::vector<hal::CanFrame> out = bench.sync();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x181);
  ASSERT_EQ(out[0].dlc, 8);
  EXPECT_EQ(u16_at(out[0], 0), 0x0240);
  // Position: rest length in counts, absolute; current: 300 N * 1 cm / 35 / 0.0255 N·m/A = 3.36 A,
  // 840 per mille of 4 A.
  EXPECT_EQ(i32_at(out[0], 2), counts(0.85));
  EXPECT_EQ(u16_at(out[0], 6), 840);
  EXPECT_EQ(bench.read_u32(0x6077, 0), 840u);  // torque: per mille of kt * rated current
}

TEST(VirtualCia402Drive, RpdoThroughTheConfiguredMappingInAnyOrder) {
  DriveBench bench;
  EXPECT_EQ(bench.write32(0x1400, 1, 0x8000'0201), DriveBench::ok(0x1400, 1));
  EXPECT_EQ(bench.write8(0x1600, 0, 0), DriveBench::ok(0x1600, 0));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x607A'0020), DriveBench::ok(0x1600, 1));
  EXPECT_EQ(bench.write32(0x1600, 2, 0x6040'0010), DriveBench::ok(0x1600, 2));
  EXPECT_EQ(bench.write8(0x1600, 0, 2), DriveBench::ok(0x1600, 0));
  EXPECT_EQ(bench.write32(0x1400, 1, 0x0000'0201), DriveBench::ok(0x1400, 1));
  bench.nmt(0x01, 1);
  bench.send(frame(0x201, {0x39, 0x30, 0x00, 0x00, 0x06, 0x00}));  // target 12345, shutdown
  bench.sync();
  EXPECT_EQ(bench.read_u32(0x607A, 0), 12345u);
  EXPECT_EQ(bench.drive.state(), State::kReadyToSwitchOn);
  // A frame shorter than the mapping: not processed, EMCY 0x8210 (PDO length error).
  std::vector<hal::CanFrame> out;
  bench.send(frame(0x201, {0x00, 0x00, 0x00, 0x00, 0x07}));
  out = bench.sync();
  const std::vector<hal::CanFrame> emcy = with_id(out, 0x081);
  ASSERT_EQ(emcy.size(), 1u);
  // Register: generic | communication while present; cleared at the next tick.
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0x10, 0x82, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive.state(), State::kReadyToSwitchOn);
  const std::vector<hal::CanFrame> reset = with_id(bench.run_ms(1), 0x081);
  ASSERT_EQ(reset.size(), 1u);
  EXPECT_EQ(bytes_of(reset[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(VirtualCia402Drive, MappingRefusedWhileThePdoIsValid) {
  DriveBench bench;
  EXPECT_EQ(bench.write32(0x1600, 1, 0x607A'0020), DriveBench::abort(0x1600, 1, 0x06010000));
  EXPECT_EQ(bench.write8(0x1600, 0, 0), DriveBench::abort(0x1600, 0, 0x06010000));
  EXPECT_EQ(bench.write8(0x1A00, 0, 0), DriveBench::abort(0x1A00, 0, 0x06010000));
  // Invalid, but sub 0 still counts entries: an entry cannot change.
  EXPECT_EQ(bench.write32(0x1400, 1, 0x8000'0201), DriveBench::ok(0x1400, 1));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x607A'0020), DriveBench::abort(0x1600, 1, 0x06010000));
  // The COB-ID of a valid PDO cannot change; 29-bit ids are not offered.
  EXPECT_EQ(bench.write32(0x1800, 1, 0x0000'0190), DriveBench::abort(0x1800, 1, 0x06090030));
  EXPECT_EQ(bench.write32(0x1400, 1, 0x2000'0201), DriveBench::abort(0x1400, 1, 0x06090030));
  EXPECT_EQ(bench.write32(0x1400, 1, 0x8000'0222), DriveBench::ok(0x1400, 1));
}

TEST(VirtualCia402Drive, MappingRefusesUnmappableAndTooLong) {
  DriveBench bench;
  EXPECT_EQ(bench.write32(0x1400, 1, 0x8000'0201), DriveBench::ok(0x1400, 1));
  EXPECT_EQ(bench.write8(0x1600, 0, 0), DriveBench::ok(0x1600, 0));
  // Device type: not mappable; statusword: read-only, not in a receive PDO; a wrong length;
  // an object that does not exist.
  EXPECT_EQ(bench.write32(0x1600, 1, 0x1000'0020), DriveBench::abort(0x1600, 1, 0x06040041));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x6041'0010), DriveBench::abort(0x1600, 1, 0x06040041));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x607A'0010), DriveBench::abort(0x1600, 1, 0x06040041));
  EXPECT_EQ(bench.write32(0x1600, 1, 0x2000'0010), DriveBench::abort(0x1600, 1, 0x06040041));

  EXPECT_EQ(bench.write32(0x1800, 1, 0x8000'0181), DriveBench::ok(0x1800, 1));
  EXPECT_EQ(bench.write8(0x1A00, 0, 0), DriveBench::ok(0x1A00, 0));
  EXPECT_EQ(bench.write32(0x1A00, 1, 0x607A'0020), DriveBench::abort(0x1A00, 1, 0x06040041));
  // 16 + 32 + 16 + 16 = 80 bits: more than a frame.
  EXPECT_EQ(bench.write32(0x1A00, 1, 0x6041'0010), DriveBench::ok(0x1A00, 1));
  EXPECT_EQ(bench.write32(0x1A00, 2, 0x6064'0020), DriveBench::ok(0x1A00, 2));
  EXPECT_EQ(bench.write32(0x1A00, 3, 0x6078'0010), DriveBench::ok(0x1A00, 3));
  EXPECT_EQ(bench.write32(0x1A00, 4, 0x6077'0010), DriveBench::ok(0x1A00, 4));
  EXPECT_EQ(bench.write8(0x1A00, 0, 4), DriveBench::abort(0x1A00, 0, 0x06040042));
  EXPECT_EQ(bench.write8(0x1A00, 0, 3), DriveBench::ok(0x1A00, 0));
  EXPECT_EQ(bench.write8(0x1A00, 0, 9), DriveBench::abort(0x1A00, 0, 0x06090031));  // > 8
}

TEST(VirtualCia402Drive, OnlyTransmissionTypeOneIsOffered) {
  DriveBench bench;
  EXPECT_EQ(bench.read(0x1800, 2), (Bytes{0x4F, 0x00, 0x18, 0x02, 0x01, 0, 0, 0}));
  EXPECT_EQ(bench.write8(0x1800, 2, 0xFF), DriveBench::abort(0x1800, 2, 0x06090030));
  EXPECT_EQ(bench.write8(0x1400, 2, 0x00), DriveBench::abort(0x1400, 2, 0x06090030));
  EXPECT_EQ(bench.write8(0x1400, 2, 0x01), DriveBench::ok(0x1400, 2));
}

TEST(VirtualCia402Drive, CspFollowsTheTargetAtTheSpeedLimit) {
  Enabled e(8);
  // 0x6081 = 0.1 m/s in counts/s (below 0x6080's 10,000 rpm = 0.2993 m/s): 1 mm per 10 ms cycle.
  EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
            DriveBench::ok(0x6081, 0));
  for (int k = 1; k <= 5; ++k) {
    const hal::CanFrame tpdo = e.cycle(0x000F, counts(1.0));
    // The target taken at a SYNC is run toward over the period that follows it.
    EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.85 + 0.001 * (k - 1), 1e-6);
    EXPECT_EQ(u16_at(tpdo, 0) & 0x1400, 0x1000);  // following the target, not reached
  }
  // 0x6080 = 1,000 rpm, now the lower limit: 1000 / 60 * 4096 counts/s, 0.02993 m/s.
  EXPECT_EQ(e.bench.write32(0x6080, 0, 1000), DriveBench::ok(0x6080, 0));
  const double before = e.bench.drive.commanded_rest_length_m();
  e.cycle(0x000F, counts(1.0));
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m() - before,
              1000.0 / 60.0 * 4096.0 / kCountsPerM * 0.010, 1e-6);
}

TEST(VirtualCia402Drive, CspClampsToTheSoftwareLimitsAndSaysSo) {
  Enabled e(8);
  hal::CanFrame tpdo = e.cycle(0x000F, counts(0.86));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x0800, 0);
  for (int k = 0; k < 100; ++k) tpdo = e.cycle(0x000F, counts(0.3));  // below 0.6 m
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.6, 1e-6);
  EXPECT_EQ(u16_at(tpdo, 0) & 0x0800, 0x0800);  // internal limit active
  EXPECT_EQ(u16_at(tpdo, 0) & 0x0400, 0x0400);  // at the (clamped) target
  for (int k = 0; k < 200; ++k) tpdo = e.cycle(0x000F, counts(1.5));
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 1.1, 1e-6);
  EXPECT_EQ(u16_at(tpdo, 0) & 0x0800, 0x0800);
  tpdo = e.cycle(0x000F, counts(1.0));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x0800, 0);
}

TEST(VirtualCia402Drive, FollowingErrorBitOnLagOrStall) {
  Enabled e(8);
  hal::CanFrame tpdo = e.cycle(0x000F, counts(0.85));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x2000, 0);
  e.bench.drive.set_measured(0.85, 300.0, true);  // stalled
  tpdo = e.cycle(0x000F, counts(0.85));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x2000, 0x2000);
  e.bench.drive.set_measured(0.85, 100.0, false);
  // The command runs 3 mm per cycle ahead of a motor that does not move: past 2 cm, bit 13.
  for (int k = 0; k < 6; ++k) tpdo = e.cycle(0x000F, counts(1.0));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x2000, 0);
  for (int k = 0; k < 2; ++k) tpdo = e.cycle(0x000F, counts(1.0));
  EXPECT_EQ(u16_at(tpdo, 0) & 0x2000, 0x2000);
}

TEST(VirtualCia402Drive, NotEnabledHoldsTheMeasuredRestLength) {
  DriveBench bench;
  bench.drive.set_measured(0.91, 50.0, false);
  EXPECT_DOUBLE_EQ(bench.drive.commanded_rest_length_m(), 0.91);
  bench.drive.set_measured(0.93, 50.0, false);
  EXPECT_DOUBLE_EQ(bench.drive.commanded_rest_length_m(), 0.93);
}

TEST(VirtualCia402Drive, ProfilePositionSetPointHandshake) {
  Enabled e(1);
  EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
            DriveBench::ok(0x6081, 0));
  // Enabled with no set-point: at rest, target reached, no acknowledge.
  hal::CanFrame tpdo = e.cycle(0x000F, counts(0.95));
  EXPECT_EQ(u16_at(tpdo, 0), 0x0637);
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.85, 1e-9);
  // New set-point (bit 4): acknowledged (bit 12), moving (bit 10 clear).
  tpdo = e.cycle(0x001F, counts(0.95));
  EXPECT_EQ(u16_at(tpdo, 0), 0x1237);
  // Bit 4 back to 0: the acknowledge follows.
  tpdo = e.cycle(0x000F, counts(0.95));
  EXPECT_EQ(u16_at(tpdo, 0), 0x0237);
  // The profile runs at 0x6081 toward 0.95 m (the measured value follows the command here).
  for (int k = 0; k < 120; ++k) {
    e.bench.drive.set_measured(e.bench.drive.commanded_rest_length_m(), 100.0, false);
    tpdo = e.cycle(0x000F, counts(0.95));
  }
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.95, 1e-6);
  EXPECT_EQ(u16_at(tpdo, 0), 0x0637);
}

TEST(VirtualCia402Drive, ProfilePositionChangeImmediatelyAndBuffered) {
  Enabled e(1);
  EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
            DriveBench::ok(0x6081, 0));
  e.cycle(0x001F, counts(0.95));  // move to 0.95 (1 mm per cycle)
  e.cycle(0x000F, counts(0.95));
  // Bit 5 set: the new target replaces the running one at once.
  e.cycle(0x003F, counts(0.80));
  e.cycle(0x002F, counts(0.80));
  const double turned = e.bench.drive.commanded_rest_length_m();
  EXPECT_LT(turned, 0.853);
  for (int k = 0; k < 100; ++k) e.cycle(0x000F, counts(0.80));
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.80, 1e-6);
  // Bit 5 clear during a move: the new set-point waits for the running one to finish.
  e.cycle(0x001F, counts(0.82));
  e.cycle(0x000F, counts(0.82));
  const hal::CanFrame buffered = e.cycle(0x001F, counts(0.81));
  EXPECT_EQ(u16_at(buffered, 0) & 0x1000, 0x1000);
  e.cycle(0x000F, counts(0.81));
  double peak = 0.0;
  for (int k = 0; k < 100; ++k) {
    e.cycle(0x000F, counts(0.81));
    peak = std::max(peak, e.bench.drive.commanded_rest_length_m());
  }
  EXPECT_NEAR(peak, 0.82, 1e-6);
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.81, 1e-6);
}

TEST(VirtualCia402Drive, QuickStopRampsToStandstillThenSwitchOnDisabled) {
  Enabled e(8);
  EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
            DriveBench::ok(0x6081, 0));
  for (int k = 0; k < 5; ++k) e.cycle(0x000F, counts(1.0));  // running at 0.1 m/s
  const double at_stop = e.bench.drive.commanded_rest_length_m();
  e.bench.controlword(0x0002);
  EXPECT_EQ(e.bench.drive.state(), State::kQuickStopActive);
  // 3 m/s^2 from 0.1 m/s: 33 ms and 0.1^2 / 6 = 1.67 mm.
  e.bench.run_ms(30);
  EXPECT_EQ(e.bench.drive.state(), State::kQuickStopActive);
  EXPECT_GT(e.bench.drive.commanded_rest_length_m(), at_stop + 0.0015);
  EXPECT_TRUE(e.bench.drive.motor_powered()) << "the ramp is the motor's";
  e.bench.run_ms(5);
  EXPECT_EQ(e.bench.drive.state(), State::kSwitchOnDisabled);
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.85, 1e-9);  // hold = measured
  // Switch on disabled: the power stage is off, only the gear holds the cable.
  EXPECT_FALSE(e.bench.drive.motor_powered());
}

TEST(VirtualCia402Drive, ThePowerStageMakesTorqueOnlyWhileEnabledOrStopping) {
  DriveBench bench;
  map_like_the_board(bench);
  EXPECT_EQ(bench.write8(0x6060, 0, 8), DriveBench::ok(0x6060, 0));
  bench.nmt(0x01, 0);
  EXPECT_FALSE(bench.drive.motor_powered()) << "switch on disabled";
  bench.controlword(0x0006);
  EXPECT_FALSE(bench.drive.motor_powered()) << "ready to switch on";
  bench.controlword(0x0007);
  EXPECT_EQ(bench.drive.state(), State::kSwitchedOn);
  EXPECT_FALSE(bench.drive.motor_powered()) << "switched on: voltage, no torque";
  bench.controlword(0x000F);
  EXPECT_TRUE(bench.drive.motor_powered()) << "operation enabled";
  bench.drive.inject_fault(0x2310);
  bench.run_ms(100);
  EXPECT_EQ(bench.drive.state(), State::kFault);
  EXPECT_FALSE(bench.drive.motor_powered()) << "fault";
}

TEST(VirtualCia402Drive, QuickStopOption6StaysActiveAndHolds) {
  Enabled e(8);
  e.bench.expect_write16(0x605A, 0, 6);
  for (int k = 0; k < 5; ++k) e.cycle(0x000F, counts(1.0));
  e.cycle(0x000B, counts(1.0));  // quick stop with bits 3, 1, 0
  EXPECT_EQ(e.bench.drive.state(), State::kQuickStopActive);
  e.bench.run_ms(200);
  EXPECT_EQ(e.bench.drive.state(), State::kQuickStopActive);
  EXPECT_EQ(e.bench.statusword(), 0x0617);
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.85, 1e-9);
}

TEST(VirtualCia402Drive, ErrorRegisterIsTheUnionOfTheErrorsPresent) {
  VirtualDriveConfig c;
  c.emcy_duration_s = 1.0;
  DriveBench bench(c);
  std::vector<hal::CanFrame> out;
  bench.drive.send_emcy(0x4210, out);  // temperature: 0x09
  bench.drive.inject_fault(0x2310);    // current: 0x03
  out = with_id(bench.run_ms(1), 0x081);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x10, 0x23, 0x0B, 0, 0, 0, 0, 0}));
  bench.controlword(0x0080);  // the fault goes, the temperature error stays
  ASSERT_EQ(bench.others.size(), 1u);
  EXPECT_EQ(bytes_of(bench.others[0]), (Bytes{0, 0, 0x09, 0, 0, 0, 0, 0}));
  out = with_id(bench.run_ms(1000), 0x081);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(VirtualCia402Drive, FaultOnCommandEmcyThenFaultThenReset) {
  Enabled e(8);
  e.bench.drive.inject_fault(0x2310);
  EXPECT_EQ(e.bench.drive.state(), State::kFaultReactionActive);
  const std::vector<hal::CanFrame> out = e.bench.run_ms(1);
  const std::vector<hal::CanFrame> emcy = with_id(out, 0x081);
  ASSERT_EQ(emcy.size(), 1u);
  // EMCY: error code 0x2310 LE, error register 0x03 (generic | current), five zero bytes.
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0x10, 0x23, 0x03, 0, 0, 0, 0, 0}));
  EXPECT_EQ(e.bench.drive.state(), State::kFault);
  EXPECT_EQ(e.bench.read(0x603F, 0), (Bytes{0x4B, 0x3F, 0x60, 0x00, 0x10, 0x23, 0, 0}));
  EXPECT_EQ(e.bench.read(0x1001, 0), (Bytes{0x4F, 0x01, 0x10, 0x00, 0x03, 0, 0, 0}));
  EXPECT_NEAR(e.bench.drive.commanded_rest_length_m(), 0.85, 1e-9);
  // Fault reset: switch on disabled, code and register cleared, the error-reset EMCY.
  e.bench.send(rpdo(0x0080, counts(0.85)));
  const std::vector<hal::CanFrame> at_sync = e.bench.sync();
  EXPECT_EQ(e.bench.drive.state(), State::kSwitchOnDisabled);
  const std::vector<hal::CanFrame> reset = with_id(at_sync, 0x081);
  ASSERT_EQ(reset.size(), 1u);
  EXPECT_EQ(bytes_of(reset[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(e.bench.read_u32(0x603F, 0), 0u);
  EXPECT_EQ(e.bench.read_u32(0x1001, 0), 0u);
  EXPECT_EQ(e.bench.drive.stats().faults, 1u);
  EXPECT_EQ(e.bench.drive.stats().emcy_sent, 2u);
}

TEST(VirtualCia402Drive, FaultReactionRampsOrDisablesByOption) {
  for (const std::uint16_t option : {std::uint16_t{2}, std::uint16_t{0}}) {
    Enabled e(8);
    e.bench.expect_write16(0x605E, 0, option);
    EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
              DriveBench::ok(0x6081, 0));
    for (int k = 0; k < 5; ++k) e.cycle(0x000F, counts(1.0));
    e.bench.drive.inject_fault(0xFF01);
    e.bench.run_ms(10);
    EXPECT_EQ(e.bench.drive.state(), option == 2 ? State::kFaultReactionActive : State::kFault);
    e.bench.run_ms(30);
    EXPECT_EQ(e.bench.drive.state(), State::kFault);
  }
}

TEST(VirtualCia402Drive, ScheduledFaultFiresOnceAtItsTime) {
  VirtualDriveConfig c;
  c.fault_at_s = 0.5;
  c.fault_code = 0x3210;  // DC link over-voltage
  DriveBench bench(c);
  EXPECT_TRUE(with_id(bench.run_ms(499), 0x081).empty());
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  const std::vector<hal::CanFrame> emcy = with_id(bench.run_ms(2), 0x081);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0x10, 0x32, 0x05, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive.state(), State::kFault);
  bench.controlword(0x0080);
  EXPECT_TRUE(with_id(bench.run_ms(1000), 0x081).empty());
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(bench.drive.stats().faults, 1u);
}

TEST(VirtualCia402Drive, ScheduledEmcyIsAnErrorPresentForItsDurationNoStateChange) {
  VirtualDriveConfig c;
  c.emcy_at_s = 0.2;
  c.emcy_code = 0x4210;
  c.emcy_duration_s = 0.05;
  DriveBench bench(c);
  std::vector<hal::CanFrame> emcy = with_id(bench.run_ms(220), 0x081);
  ASSERT_EQ(emcy.size(), 1u);
  // Register: generic | temperature (0x09) while the error is present.
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0x10, 0x42, 0x09, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.read_u32(0x1001, 0) & 0xFFu, 0x09u);
  EXPECT_TRUE(with_id(bench.run_ms(29), 0x081).empty());
  emcy = with_id(bench.run_ms(2), 0x081);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.read_u32(0x1001, 0) & 0xFFu, 0u);
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  EXPECT_TRUE(with_id(bench.run_ms(1000), 0x081).empty());  // once
}

TEST(VirtualCia402Drive, EmcyLayoutOnCommandAndNoneWhileStopped) {
  DriveBench bench;
  std::vector<hal::CanFrame> out;
  bench.drive.send_emcy(0x8130, out);  // heartbeat / life guard error
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x081);
  // Code LE, error register (generic | communication), five bytes 0.
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  out = bench.run_ms(1);  // emcy_duration_s = 0: gone at the next tick
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
  bench.nmt(0x02, 1);
  out.clear();
  bench.drive.send_emcy(0x8130, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(bench.drive.stats().emcy_sent, 2u);
}

TEST(VirtualCia402Drive, PowerUpInFaultClearedByTheFirstReset) {
  VirtualDriveConfig c;
  c.power_up_in_fault = true;
  c.power_up_error_code = 0x5000;
  DriveBench bench(c);
  ASSERT_EQ(bench.boot.size(), 2u);
  EXPECT_EQ(bytes_of(bench.boot[0]), (Bytes{0x00}));
  EXPECT_EQ(bench.boot[1].id, 0x081);
  EXPECT_EQ(bytes_of(bench.boot[1]), (Bytes{0x00, 0x50, 0x01, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive.state(), State::kFault);
  EXPECT_EQ(bench.statusword(), 0x0208);
  bench.controlword(0x0080);
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
}

TEST(VirtualCia402Drive, PowerUpInPersistentFaultStaysThroughResets) {
  VirtualDriveConfig c;
  c.power_up_in_fault = true;
  c.power_up_fault_persistent = true;
  DriveBench bench(c);
  bench.controlword(0x0080);
  EXPECT_EQ(bench.drive.state(), State::kFault);
  bench.controlword(0x0000);
  bench.controlword(0x0080);
  EXPECT_EQ(bench.drive.state(), State::kFault);
  bench.nmt(0x81, 1);
  bench.run_ms(1);
  EXPECT_EQ(bench.drive.state(), State::kFault);
  EXPECT_EQ(bench.read_u32(0x603F, 0), 0x5000u);
}

TEST(VirtualCia402Drive, HeartbeatAtItsPeriodWithTheNmtState) {
  DriveBench bench;
  EXPECT_TRUE(bench.run_ms(1000).empty());  // 0x1017 = 0: no heartbeat
  bench.expect_write16(0x1017, 0, 100);
  std::vector<hal::CanFrame> hb = with_id(bench.run_ms(1000), 0x701);
  ASSERT_EQ(hb.size(), 10u);
  EXPECT_EQ(bytes_of(hb[0]), (Bytes{0x7F}));
  bench.nmt(0x01, 1);
  hb = with_id(bench.run_ms(100), 0x701);
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(bytes_of(hb[0]), (Bytes{0x05}));
  bench.nmt(0x02, 1);
  hb = with_id(bench.run_ms(100), 0x701);
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(bytes_of(hb[0]), (Bytes{0x04}));
}

TEST(VirtualCia402Drive, HeartbeatLostOnCommandAndBySchedule) {
  VirtualDriveConfig c;
  c.heartbeat_lost_at_s = 0.55;
  DriveBench bench(c);
  bench.expect_write16(0x1017, 0, 100);
  EXPECT_EQ(with_id(bench.run_ms(500), 0x701).size(), 5u);
  EXPECT_TRUE(with_id(bench.run_ms(1000), 0x701).empty());

  DriveBench commanded;
  commanded.expect_write16(0x1017, 0, 100);
  commanded.drive.set_heartbeat_lost(true);
  EXPECT_TRUE(with_id(commanded.run_ms(500), 0x701).empty());
  commanded.drive.set_heartbeat_lost(false);
  EXPECT_EQ(with_id(commanded.run_ms(500), 0x701).size(), 5u);
}

TEST(VirtualCia402Drive, HeartbeatConsumerReportsALostProducerOnce) {
  DriveBench bench;
  EXPECT_EQ(bench.write32(0x1016, 1, 0x0040'00C8), DriveBench::ok(0x1016, 1));  // node 64, 200 ms
  EXPECT_TRUE(bench.run_ms(1000, 10).empty());  // not monitored before its first heartbeat
  for (int k = 0; k < 10; ++k) {
    bench.send(frame(0x740, {0x05}));
    EXPECT_TRUE(bench.run_ms(150, 10).empty());
  }
  // Node 64 falls silent; node 65's heartbeats are not the ones consumed.
  std::vector<hal::CanFrame> out;
  for (int k = 0; k < 10; ++k) {
    bench.send(frame(0x741, {0x05}));
    for (const hal::CanFrame& f : bench.run_ms(100, 10)) out.push_back(f);
  }
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x081);
  EXPECT_EQ(bytes_of(out[0]), (Bytes{0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  // Back: the error is gone (EMCY 0x0000), and it is monitored again.
  const std::vector<hal::CanFrame> back = bench.send(frame(0x740, {0x05}));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(bytes_of(back[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(with_id(bench.run_ms(300, 10), 0x081).size(), 1u);
}

// CiA 402's abort connection option (0x6007) on a heartbeat event of the master's heartbeat
// (0x1016:1): the board (node 127) is watched for 300 ms, as its bring-up configures it.
struct WatchingTheMaster {
  explicit WatchingTheMaster(std::int16_t option) : e(8) {
    EXPECT_EQ(e.bench.write32(0x1016, 1, 0x007F'012C), DriveBench::ok(0x1016, 1));
    EXPECT_EQ(e.bench.write16(0x6007, 0, static_cast<std::uint16_t>(option)),
              DriveBench::ok(0x6007, 0));
    EXPECT_EQ(e.bench.write32(0x6081, 0, static_cast<std::uint32_t>(counts(0.1))),
              DriveBench::ok(0x6081, 0));
  }
  // One 10 ms cycle of a live master: RPDO (moving toward 1.0 m), SYNC, and every tenth cycle
  // its heartbeat first.
  void live_cycle(int i) {
    if (i % 10 == 0) e.bench.send(frame(0x77F, {0x05}));
    e.cycle(0x000F, counts(1.0));
  }
  // The master dead: no frame at all, the drive ticked every 10 ms for ms; returns its EMCYs.
  std::vector<hal::CanFrame> silent_ms(int ms) { return with_id(e.bench.run_ms(ms, 10), 0x081); }
  Enabled e;
};

TEST(VirtualCia402Drive, NotWatchedBeforeTheMastersFirstHeartbeat) {
  WatchingTheMaster w(3);
  EXPECT_TRUE(w.silent_ms(2000).empty());
  EXPECT_EQ(w.e.bench.drive.state(), State::kOperationEnabled);
}

TEST(VirtualCia402Drive, AMasterSilentPastTheConsumerTimeQuickStopsTheDrive) {
  WatchingTheMaster w(3);  // quick stop, then as 0x605A (2): switch on disabled
  for (int i = 0; i < 30; ++i) w.live_cycle(i);  // heartbeats at cycles 0, 10, 20; moving
  // The last heartbeat came at the start of cycle 20, 100 ms ago; then the master dies.
  const double moving_at = w.e.bench.drive.commanded_rest_length_m();
  EXPECT_GT(moving_at, 0.85 + 0.02) << "the drive was moving";
  // 300 ms after the last heartbeat: still enabled, no EMCY (the bound is "longer than").
  EXPECT_TRUE(w.silent_ms(300 - 100).empty());
  EXPECT_EQ(w.e.bench.drive.state(), State::kOperationEnabled);
  // 10 ms later: the heartbeat event, EMCY 0x8130 with the communication bit (4) and the generic
  // one (0) in the error register, and the quick stop ramp.
  const std::vector<hal::CanFrame> emcy = w.silent_ms(10);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(bytes_of(emcy[0]), (Bytes{0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(w.e.bench.drive.state(), State::kQuickStopActive);
  // 0.1 m/s at 3 m/s^2: standstill within 34 ms, then switch on disabled, holding nothing.
  w.silent_ms(40);
  EXPECT_EQ(w.e.bench.drive.state(), State::kSwitchOnDisabled);
  const std::uint16_t sw = w.e.bench.statusword();
  EXPECT_EQ(sw & 0x004F, 0x0040) << std::hex << sw;
  EXPECT_TRUE(w.silent_ms(1000).empty()) << "one EMCY per loss";
}

TEST(VirtualCia402Drive, TheAbortConnectionOptionSaysWhatTheDriveDoes) {
  struct Case {
    std::int16_t option;
    State after;
  };
  for (const Case c : {Case{0, State::kOperationEnabled}, Case{1, State::kFaultReactionActive},
                       Case{2, State::kSwitchOnDisabled}, Case{3, State::kQuickStopActive}}) {
    WatchingTheMaster w(c.option);
    for (int i = 0; i < 11; ++i) w.live_cycle(i);  // heartbeats at 0 and 10
    const std::vector<hal::CanFrame> emcy = w.silent_ms(300);
    ASSERT_EQ(emcy.size(), 1u) << c.option;
    EXPECT_EQ(u16_at(emcy[0], 0), 0x8130) << c.option;
    EXPECT_EQ(w.e.bench.drive.state(), c.after) << c.option;
  }
  // Only the profile's 0..3; its default is 1 (fault signal).
  DriveBench bench;
  EXPECT_EQ(bench.read(0x6007, 0), (Bytes{0x4B, 0x07, 0x60, 0x00, 0x01, 0x00, 0, 0}));
  EXPECT_EQ(bench.write16(0x6007, 0, 4), DriveBench::abort(0x6007, 0, 0x0609'0030));
  EXPECT_EQ(bench.write16(0x6007, 0, 0xFFFF), DriveBench::abort(0x6007, 0, 0x0609'0030));
}

TEST(VirtualDriveBus, FourNodesOnOneBus) {
  VirtualDriveBus bus;
  std::vector<hal::CanFrame> out;
  bus.tick(0, out);
  ASSERT_EQ(out.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(out[static_cast<std::size_t>(k)].id, 0x701 + k);
    EXPECT_EQ(bus.drive(k).node_id(), k + 1);
  }
  out.clear();
  bus.on_frame(frame(0x603, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}), 1000, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x583);
  out.clear();
  bus.on_frame(frame(0x000, {0x01, 0x00}), 2000, out);
  out.clear();
  bus.on_frame(frame(0x080, {}), 3000, out);
  ASSERT_EQ(out.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(out[static_cast<std::size_t>(k)].id, 0x181 + k);
  bus.set_measured(2, 0.97, 10.0, false);
  EXPECT_DOUBLE_EQ(bus.commanded_rest_length_m(2), 0.97);
  EXPECT_NE(bus.commanded_rest_length_m(1), 0.97);
}

TEST(VirtualDriveBus, PerDriveConfigurationAndNodeIdsByPosition) {
  VirtualDriveBusConfig config;
  config.drives[1].power_up_in_fault = true;
  config.drives[3].node_id = 99;  // the position decides: node 4
  VirtualDriveBus bus(config);
  std::vector<hal::CanFrame> out;
  bus.tick(0, out);
  EXPECT_EQ(bus.drive(3).node_id(), 4);
  EXPECT_EQ(bus.drive(1).state(), State::kFault);
  EXPECT_EQ(bus.drive(0).state(), State::kSwitchOnDisabled);
}

}  // namespace
}  // namespace sb::sim
