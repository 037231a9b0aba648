// The board's CiA 402 master (Cia402DriveBank) on four scripted drives (cia402_bench.hpp): the
// whole bring-up frame by frame in both modes, an SDO abort and an SDO timeout at bring-up, the
// 402 walk against the statusword table (CiA 402-2 table 30) and the controlword commands
// (table 33) written out literally, the profile-position set-point handshake, each fault
// reaction, quick stop within the step, and a StrutNode holding on a drive fault.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "firmware/drives/cia402/cia402_drive_bank.hpp"
#include "firmware/safety/fault_word.hpp"
#include "tests/unit/cia402_bench.hpp"

namespace sb::fw::cia402::test {
namespace {

// Table 33's commands (bits 7, 3, 2, 1, 0 of the controlword), as the spec writes them.
constexpr int kShutdown = 0x0006;         // 0 x 1 1 0
constexpr int kSwitchOn = 0x0007;         // 0 0 1 1 1
constexpr int kEnableOperation = 0x000F;  // 0 1 1 1 1
constexpr int kDisableVoltage = 0x0000;   // 0 x x 0 x
constexpr int kQuickStop = 0x0002;        // 0 x 0 1 x
constexpr int kFaultReset = 0x0080;       // rising edge of bit 7
// Table 30's states, a statusword each (with voltage enabled and remote, bits 4 and 9, set where
// the spec leaves them free, to show the master masks them).
constexpr std::uint16_t kSwNotReady = 0x0200;
constexpr std::uint16_t kSwSwitchOnDisabled = 0x0250;
constexpr std::uint16_t kSwReady = 0x0231;
constexpr std::uint16_t kSwSwitchedOn = 0x0233;
constexpr std::uint16_t kSwEnabled = 0x0237;
constexpr std::uint16_t kSwQuickStopActive = 0x0217;
constexpr std::uint16_t kSwFaultReaction = 0x021F;
constexpr std::uint16_t kSwFault = 0x0218;

constexpr std::int32_t kPos = 1'939'399;  // 0.85 m

std::string describe(const Cia402DriveBank& bank) {
  char buf[200];
  bank.describe(buf, sizeof buf);
  return buf;
}

void expect_no_surprises(const DriveBus& bus) {
  for (const std::string& u : bus.unexpected) ADD_FAILURE() << u;
}

TEST(Cia402Bringup, CyclicSyncPositionFrameByFrameThenTheWalk) {
  DriveBus bus;
  bus.script_bringup(true);
  int cycles = 0;
  while (!bus.scripts_done() && cycles < 200) {
    bus.cycle();
    ++cycles;
    // Never more than one SDO request outstanding per drive, and no PDO before NMT start.
    for (int k = 0; k < 4; ++k) EXPECT_LE(bus.count(static_cast<std::uint16_t>(0x601 + k)), 1);
    if (!bus.scripts_done()) {
      for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.rpdo(k), nullptr);
    }
  }
  expect_no_surprises(bus);
  ASSERT_TRUE(bus.scripts_done()) << "the bring-up stopped at " << bus.matched[0];
  // 27 SDO transfers, each answered in the next cycle; the NMT commands ride along.
  EXPECT_EQ(cycles, 28);
  EXPECT_EQ(bus.count(0x080), 1) << "SYNC from the cycle of NMT start on";
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(bus.bank.status().drives[k].phase, BringupPhase::kRunning);
    EXPECT_EQ(bus.bank.status().drives[k].mode, Mode::kCyclicSyncPosition);
    EXPECT_FALSE(bus.bank.drive(k).feedback().valid) << "not enabled yet";
  }

  for (int k = 0; k < 4; ++k) {
    bus.tpdo[k].on = true;
    bus.tpdo[k].position = kPos + k;
  }
  bus.cycle();
  EXPECT_EQ(bus.rpdo(0), nullptr) << "nothing to a drive before its statusword is known";
  // switch on disabled -> shutdown -> ready to switch on -> switch on -> switched on -> enable
  // operation -> operation enabled; each command answers the TPDO of the cycle before.
  const std::uint16_t states[] = {kSwSwitchOnDisabled, kSwReady, kSwSwitchedOn, kSwEnabled};
  const int commands[] = {kShutdown, kSwitchOn, kEnableOperation, kEnableOperation};
  for (int i = 0; i < 4; ++i) {
    for (auto& t : bus.tpdo) t.statusword = states[i];
    bus.cycle();
    // (the TPDO of this statusword is read next cycle)
    bus.cycle();
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(bus.controlword(k), commands[i]) << "state " << i << " drive " << k;
      // Before and at enabling, the target is the measured position: the muscle does not jump.
      EXPECT_EQ(bus.target(k), kPos + k) << i;
      ASSERT_NE(bus.rpdo(k), nullptr);
      EXPECT_EQ(bus.rpdo(k)->dlc, 6);
    }
    EXPECT_EQ(bus.count(0x080), 1);
    EXPECT_EQ(bus.last_id(), 0x080) << "SYNC after the RPDOs";
  }
  for (int k = 0; k < 4; ++k) {
    const hal::MuscleFeedback fb = bus.bank.drive(k).feedback();
    EXPECT_TRUE(fb.valid) << k;
    EXPECT_NEAR(fb.rest_length_m, 0.85f, 1e-5f);
  }
  EXPECT_TRUE(bus.bank.status().operational);
  // Running: the commanded rest length goes out as counts, every cycle, moving at the speed
  // limit (CSP has no profile of its own): 0.2 m/s * 10 ms = 2 mm = 4,563 counts per cycle.
  const std::int32_t c09 = rest_length_to_counts(0.9f, drive_units(bus.config));
  const std::int32_t per_cycle =
      static_cast<std::int32_t>(expected(bus.config, bus.limits).profile_velocity / 100);
  EXPECT_EQ(per_cycle, 4563);
  bus.bank.drive(2).command_rest_length(0.9f);
  bus.cycle();
  EXPECT_EQ(bus.controlword(2), kEnableOperation);
  EXPECT_EQ(bus.target(2), kPos + 2 + per_cycle);
  EXPECT_EQ(bus.target(1), kPos + 1) << "an uncommanded drive holds";
  int cycles_to_target = 1;
  while (bus.target(2) != c09 && cycles_to_target < 100) {
    bus.bank.drive(2).command_rest_length(0.9f);
    bus.cycle();
    ++cycles_to_target;
    EXPECT_LE(bus.target(2), c09);
  }
  // 0.05 m at 2 mm per cycle: 114,080 counts in 26 cycles.
  EXPECT_EQ(c09 - (kPos + 2), 114'080);
  EXPECT_EQ(cycles_to_target, 26);
  bus.tpdo[2].current_permille = 140;  // 50 N
  bus.cycles_n(2);
  EXPECT_NEAR(bus.bank.drive(2).feedback().tension_N, 49.98f, 0.01f);
  EXPECT_EQ(bus.bank.status().sdo_aborts, 0u);
  EXPECT_FALSE(bus.bank.describe(nullptr, 0));
  char buf[8];
  EXPECT_FALSE(bus.bank.describe(buf, sizeof buf));
  expect_no_surprises(bus);
}

TEST(Cia402Bringup, ProfilePositionWhereNoCspAndTheSetPointHandshake) {
  DriveBus bus;
  bus.bring_up(false, kPos);
  bus.enable_all();
  expect_no_surprises(bus);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.bank.status().drives[k].mode, Mode::kProfilePosition);
  // Enabled, nothing new: enable operation with change set immediately (bit 5), no new set-point.
  EXPECT_EQ(bus.controlword(0), 0x002F);
  bus.bank.drive(0).command_rest_length(0.7f);
  bus.cycle();
  const std::int32_t c07 = rest_length_to_counts(0.7f, drive_units(bus.config));
  EXPECT_EQ(bus.controlword(0), 0x003F) << "new set-point (bit 4) raised with the target";
  EXPECT_EQ(bus.target(0), c07);
  // No acknowledge yet: bit 4 stays up, whatever the node commands meanwhile.
  bus.bank.drive(0).command_rest_length(0.71f);
  bus.cycle();
  EXPECT_EQ(bus.controlword(0), 0x003F);
  EXPECT_EQ(bus.target(0), c07);
  // The drive acknowledges (statusword bit 12): bit 4 goes down.
  bus.tpdo[0].statusword = kSwEnabled | 0x1000;
  bus.cycles_n(2);
  EXPECT_EQ(bus.controlword(0), 0x002F);
  // While the acknowledge is up no new set-point; once it falls, the newer target goes out.
  bus.tpdo[0].statusword = kSwEnabled;
  bus.cycles_n(2);
  EXPECT_EQ(bus.controlword(0), 0x003F);
  EXPECT_EQ(bus.target(0), rest_length_to_counts(0.71f, drive_units(bus.config)));
  expect_no_surprises(bus);
}

TEST(Cia402Bringup, TheBoardsHeartbeatEveryPeriodFromTheFirstStepInEveryPhase) {
  DriveConfig c;
  c.master_heartbeat_ms = 50;  // every 5 cycles of 10 ms
  DriveBus bus(c);
  bus.script_bringup(true);
  bus.cycles_n(100);  // bring-up, then running
  expect_no_surprises(bus);
  ASSERT_TRUE(bus.scripts_done());
  ASSERT_EQ(bus.master_heartbeat_cycles.size(), 20u);
  for (std::size_t i = 0; i < bus.master_heartbeat_cycles.size(); ++i) {
    EXPECT_EQ(bus.master_heartbeat_cycles[i], static_cast<int>(5 * i)) << i;
  }
  EXPECT_EQ(bus.bank.status().heartbeats_sent, 20u);
}

TEST(Cia402Bringup, ARefusedHeartbeatIsSentInTheNextCycleAndTheRhythmKept) {
  DriveBus bus;  // 100 ms: cycles 0, 10, 20, ...
  bus.script_bringup(true);
  bus.cycles_n(10);
  bus.port.fail_sends = true;  // cycle 10's batch is refused
  bus.cycle();
  bus.port.fail_sends = false;
  bus.cycles_n(20);
  EXPECT_EQ(bus.master_heartbeat_cycles, (std::vector<int>{0, 11, 20, 30}));
}

// The cycles in which the board sent NMT enter pre-operational to node n: each a bring-up's start.
struct BringupStarts {
  std::vector<int> cycles;
  void after_cycle(const DriveBus& bus, int node) {
    for (const hal::CanFrame& f : bus.sent) {
      if (f.id == 0x000 && f.dlc == 2 && f.data[0] == 0x80 && f.data[1] == node) {
        cycles.push_back(bus.cycles - 1);
      }
    }
  }
};

// Node 3 refuses the upper position limit (0x06090031, value too high) at every bring-up: the
// first 8 steps of its script, the last one answered by the abort.
std::deque<Exchange> refusing_attempt(const DriveBus& bus) {
  std::deque<Exchange> a(bus.script[2].begin(), bus.script[2].begin() + 8);
  a[7].replies = {sdo_abort(0x580, 3, 0x607D, 2, 0x0609'0031)};
  return a;
}

TEST(Cia402Bringup, AnSdoAbortIsRetriedWithABackOffDoublingFrom100msTo5sForever) {
  DriveBus bus;
  bus.script_bringup(true);
  const std::deque<Exchange> attempt = refusing_attempt(bus);
  bus.script[2].clear();
  for (int i = 0; i < 10; ++i)
    bus.script[2].insert(bus.script[2].end(), attempt.begin(), attempt.end());
  BringupStarts starts;
  for (int i = 0; i < 2200; ++i) {
    bus.cycle();
    starts.after_cycle(bus, 3);
  }
  expect_no_surprises(bus);
  const Cia402BankStatus& st = bus.bank.status();
  ASSERT_TRUE(st.failed);
  EXPECT_EQ(st.failure, BankFailure::kSdoAbort);
  EXPECT_EQ(st.failed_node, 3);
  EXPECT_EQ(st.failed_index, 0x607D);
  EXPECT_EQ(st.failed_sub, 2);
  EXPECT_EQ(st.failed_abort_code, 0x0609'0031u);
  EXPECT_NE(st.drives[2].phase, BringupPhase::kRunning);
  EXPECT_TRUE(st.drives[2].bringup_failed) << "also while its next attempt runs";
  EXPECT_EQ(describe(bus.bank),
            "drive bus: bring-up failed: node 3 object 0x607D:2: SDO abort 0x06090031 (value of "
            "parameter written too high)");
  // Each attempt: NMT and the first upload in its cycle, the abort of the 7th SDO read 7 cycles
  // later, then the wait: 100, 200, 400, ... ms, never above 5 s. Exactly so: not one cycle
  // earlier (the bound is a wait) nor later.
  const std::vector<int> waits_ms = {100, 200, 400, 800, 1600, 3200, 5000, 5000};
  ASSERT_GE(starts.cycles.size(), waits_ms.size() + 1);
  for (std::size_t i = 0; i < waits_ms.size(); ++i) {
    EXPECT_EQ(starts.cycles[i + 1] - starts.cycles[i], 7 + waits_ms[i] / 10) << "attempt " << i;
  }
  // The other drives came up and run: RPDOs and SYNC go out, but the board does not roll on
  // three drives.
  for (int k : {0, 1, 3}) EXPECT_EQ(st.drives[k].phase, BringupPhase::kRunning) << k;
  EXPECT_GT(st.sync_sent, 0u);
  EXPECT_FALSE(st.operational);
  EXPECT_FALSE(bus.bank.drive(2).feedback().valid);
}

TEST(Cia402Bringup, ADriveThatStopsRefusingComesUpAndItsBackOffStartsAgain) {
  DriveBus bus;
  bus.script_bringup(true);
  const std::deque<Exchange> good(bus.script[2].begin(), bus.script[2].end());
  const std::deque<Exchange> attempt = refusing_attempt(bus);
  bus.script[2] = attempt;
  bus.script[2].insert(bus.script[2].end(), attempt.begin(), attempt.end());
  bus.script[2].insert(bus.script[2].end(), good.begin(), good.end());
  BringupStarts starts;
  for (int i = 0; i < 200 && !bus.scripts_done(); ++i) {
    bus.cycle();
    starts.after_cycle(bus, 3);
  }
  ASSERT_TRUE(bus.scripts_done());
  bus.cycle();
  expect_no_surprises(bus);
  EXPECT_EQ(starts.cycles, (std::vector<int>{0, 17, 44}));  // waits of 100 and 200 ms
  const Cia402BankStatus& st = bus.bank.status();
  EXPECT_FALSE(st.failed);
  EXPECT_EQ(st.failure, BankFailure::kNone);
  EXPECT_EQ(st.drives[2].phase, BringupPhase::kRunning);
  EXPECT_FALSE(describe(bus.bank).find("bring-up failed") != std::string::npos);

  // The drive reboots (its boot-up message) and refuses again: the first wait is 100 ms again.
  bus.script[2] = attempt;
  bus.script[2].insert(bus.script[2].end(), attempt.begin(), attempt.end());
  bus.pending.push_back(frame(0x703, {0x00}));
  starts.cycles.clear();
  for (int i = 0; i < 40; ++i) {  // (the third attempt would start 44 cycles on)
    bus.cycle();
    starts.after_cycle(bus, 3);
  }
  expect_no_surprises(bus);
  ASSERT_EQ(starts.cycles.size(), 2u);
  EXPECT_EQ(starts.cycles[1] - starts.cycles[0], 17);
  EXPECT_TRUE(bus.bank.status().failed);
}

TEST(Cia402Bringup, AnSdoTimeoutIsRetriedThenTheBringupAfterTheBackOff) {
  DriveConfig c;
  c.bringup_retry_us = 200'000;
  DriveBus bus(c);
  bus.script_bringup(true);
  // Node 2 never answers the profile velocity: three tries (one and two retries), each followed
  // by an abort 0x05040000 from the board; then, 200 ms on, the whole bring-up once more.
  auto& s = bus.script[1];
  const Exchange silent{s[5].request, {}};
  const Exchange abort{sdo_abort(0x600, 2, 0x6081, 0, 0x0504'0000), {}};
  std::deque<Exchange> attempt(s.begin(), s.begin() + 5);
  for (int i = 0; i < 3; ++i) {
    attempt.push_back(silent);
    attempt.push_back(abort);
  }
  s = attempt;
  s.insert(s.end(), attempt.begin(), attempt.end());
  BringupStarts starts;
  for (int i = 0; i < 150 && !bus.script[1].empty(); ++i) {
    bus.cycle();
    starts.after_cycle(bus, 2);
  }
  expect_no_surprises(bus);
  EXPECT_TRUE(bus.script[1].empty()) << bus.script[1].size() << " left";
  ASSERT_EQ(starts.cycles.size(), 2u);
  // 20 cycles to the velocity download and through its three 50 ms timeouts, then the 200 ms
  // wait (20 cycles).
  EXPECT_EQ(starts.cycles[1] - starts.cycles[0], 20 + 20);
  const Cia402BankStatus& st = bus.bank.status();
  ASSERT_TRUE(st.failed);
  EXPECT_EQ(st.failure, BankFailure::kSdoTimeout);
  EXPECT_EQ(st.failed_node, 2);
  EXPECT_EQ(st.failed_index, 0x6081);
  EXPECT_EQ(st.sdo_timeouts, 6u);
  EXPECT_EQ(st.drives[1].bringup_attempts, 2);
  EXPECT_EQ(describe(bus.bank),
            "drive bus: bring-up failed: node 2 object 0x6081:0: SDO timeout 0x05040000 (SDO "
            "protocol timed out)");
}

TEST(Cia402Board, StrutNodeHoldsWithTheDriveFeedbackFaultWhileABringupKeepsFailing) {
  BoardOnBus board;
  ASSERT_TRUE(board.init());
  DriveBus& bus = board.bus;
  StrutNode& node = board.node;
  bus.script_bringup(true);
  const std::deque<Exchange> attempt = refusing_attempt(bus);
  bus.script[2] = attempt;
  bus.script[2].insert(bus.script[2].end(), attempt.begin(), attempt.end());
  bus.cycles_n(28);
  for (int k : {0, 1, 3}) {
    bus.tpdo[k].on = true;
    bus.tpdo[k].position = kPos;
    bus.tpdo[k].statusword = kSwEnabled;
  }
  for (int i = 0; i < 10; ++i) {
    bus.cycle();
    EXPECT_TRUE(node.telemetry().fault_word & kFaultDriveFeedback) << i;
  }
  for (int k : {0, 1, 3}) EXPECT_TRUE(bus.bank.drive(k).feedback().valid) << k;
  EXPECT_FALSE(bus.bank.drive(2).feedback().valid);
  expect_no_surprises(bus);
}

TEST(Cia402Bringup, QuickStopReachesTheRunningDrivesByRpdoAndAFailedOneBySdo) {
  DriveBus bus;
  bus.script_bringup(true);
  const std::deque<Exchange> attempt = refusing_attempt(bus);
  // Node 3 refuses at cycle 7, tries again at 17, refuses at 24, and waits 200 ms (to 44).
  bus.script[2] = attempt;
  bus.script[2].insert(bus.script[2].end(), attempt.begin(), attempt.end());
  bus.cycles_n(26);
  for (int k : {0, 1, 3}) {
    bus.tpdo[k].on = true;
    bus.tpdo[k].position = kPos;
    bus.tpdo[k].statusword = kSwEnabled;
  }
  bus.cycles_n(2);
  expect_no_surprises(bus);
  ASSERT_EQ(bus.bank.status().drives[2].phase, BringupPhase::kRetryWait);
  EXPECT_TRUE(bus.bank.status().failed);
  EXPECT_EQ(bus.bank.status().quick_stops_by_sdo, 0u) << "none without a quick stop";

  // The e-stop: in this very step quick stop (0x0002) by RPDO to nodes 1, 2, 4 and by an SDO
  // download of the controlword to node 3 (2B 40 60 00 02 00: two bytes, 0x6040:0 = 0x0002).
  bus.script[2].push_back(download(3, 0x6040, 0, 2, 0x0002));
  bus.quick_stop = true;
  bus.cycle();
  for (int k : {0, 1, 3}) EXPECT_EQ(bus.controlword(k), kQuickStop) << k;
  EXPECT_EQ(bus.count(0x603), 1);
  EXPECT_TRUE(bus.script[2].empty()) << "node 3 got its quick stop";
  bus.cycle();  // its answer read
  EXPECT_EQ(bus.bank.status().quick_stops_by_sdo, 1u);
  // Once per wait: nothing more to node 3 until its next bring-up (the script would say so).
  bus.cycles_n(5);
  expect_no_surprises(bus);
  EXPECT_EQ(bus.bank.status().quick_stops_by_sdo, 1u);
}

TEST(Cia402Bringup, ADriveThatIsNot402OrLacksPositionModesOrHasAnotherMotorFails) {
  struct Case {
    int exchange;
    std::uint32_t answer;
    BankFailure why;
    const char* text;
  };
  const Case cases[] = {
      {1, 0x0000'0191, BankFailure::kNotCia402,
       "drive bus: bring-up failed: node 1 object 0x1000:0 = 0x00000191: not a CiA 402 drive"},
      {2, 0x0000'0004, BankFailure::kNoPositionMode,
       "drive bus: bring-up failed: node 1 object 0x6502:0 = 0x00000004: offers neither cyclic "
       "synchronous nor profile position mode"},
      {3, 3000, BankFailure::kRatedCurrentMismatch,
       "drive bus: bring-up failed: node 1 object 0x6075:0 = 0x00000BB8: motor rated current "
       "differs from the config's"},
  };
  for (const Case& c : cases) {
    DriveBus bus;
    bus.script_bringup(true);
    bus.script[0][static_cast<std::size_t>(c.exchange)] =
        upload(1,
               bus.script[0][static_cast<std::size_t>(c.exchange)].request.data[1] |
                   bus.script[0][static_cast<std::size_t>(c.exchange)].request.data[2] << 8,
               0, c.answer);
    bus.cycles_n(10);
    ASSERT_TRUE(bus.bank.status().failed) << c.text;
    EXPECT_EQ(bus.bank.status().failure, c.why);
    EXPECT_EQ(describe(bus.bank), c.text);
  }
}

// ---- the walk against the tables ------------------------------------------------------------

TEST(Cia402Walk, EveryStateOfTable30GetsItsCommandOfTable33) {
  DriveBus bus;
  bus.bring_up(true, kPos);
  struct Row {
    std::uint16_t statusword;
    int command;
  };
  const Row rows[] = {
      {kSwNotReady, kDisableVoltage},         // automatic transition 1: nothing to command
      {kSwSwitchOnDisabled, kShutdown},       // transition 2
      {kSwReady, kSwitchOn},                  // 3
      {kSwSwitchedOn, kEnableOperation},      // 4
      {kSwEnabled, kEnableOperation},         // stay
      {kSwQuickStopActive, kDisableVoltage},  // released: 12, then the walk again
      {kSwFaultReaction, kDisableVoltage},    // automatic 14
      {0x0040, kShutdown},                    // switch on disabled with nothing else set
      {0xFFF0, kShutdown},                    // ... and with every free bit set
  };
  for (const Row& r : rows) {
    bus.tpdo[0].statusword = r.statusword;
    bus.cycles_n(2);
    EXPECT_EQ(bus.controlword(0), r.command) << std::hex << r.statusword;
  }
  // Quick stop (the e-stop latch): 0x0002 in every state.
  bus.quick_stop = true;
  for (const Row& r : rows) {
    bus.tpdo[0].statusword = r.statusword;
    bus.cycles_n(2);
    EXPECT_EQ(bus.controlword(0), kQuickStop) << std::hex << r.statusword;
  }
  expect_no_surprises(bus);
}

// ---- faults -----------------------------------------------------------------------------------

struct Cia402Running : ::testing::Test {
  explicit Cia402Running(DriveConfig c = {}) : bus(c) {}
  void SetUp() override {
    bus.bring_up(true, kPos);
    bus.enable_all();
    ASSERT_TRUE(bus.bank.status().operational);
    expect_no_surprises(bus);
  }
  DriveBus bus;
};

TEST_F(Cia402Running, FaultReadsTheErrorCodeResetsAndComesBack) {
  // 0x603F is u16: the drive answers with n = 2 (0x4B). 0x2310: continuous over-current.
  bus.script[1].push_back(
      {sdo_frame(0x600, 2, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 2, 0x4B, 0x603F, 0, 0x2310)}});
  bus.tpdo[1].statusword = kSwFault;
  bus.cycle();
  bus.cycle();  // the fault statusword read: invalid, and the error code asked for
  EXPECT_FALSE(bus.bank.drive(1).feedback().valid);
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid) << "only that drive";
  EXPECT_EQ(bus.count(0x602), 1);
  EXPECT_EQ(bus.controlword(1), kDisableVoltage) << "no reset before the code is read";
  EXPECT_EQ(bus.bank.status().drives[1].state, State::kFault);
  bus.cycle();
  EXPECT_EQ(bus.bank.status().drives[1].error_code, 0x2310);
  EXPECT_EQ(bus.controlword(1), kFaultReset);
  EXPECT_EQ(bus.bank.status().drives[1].fault_resets, 1);
  EXPECT_EQ(describe(bus.bank), "drive bus: node 2: fault, error code 0x2310, 1 of 3 resets tried");
  // The reset clears it: switch on disabled, and the walk to enabled.
  bus.tpdo[1].statusword = kSwSwitchOnDisabled;
  bus.cycles_n(2);
  EXPECT_EQ(bus.controlword(1), kShutdown);
  bus.tpdo[1].statusword = kSwReady;
  bus.cycles_n(2);
  bus.tpdo[1].statusword = kSwSwitchedOn;
  bus.cycles_n(2);
  EXPECT_EQ(bus.controlword(1), kEnableOperation);
  bus.tpdo[1].statusword = kSwEnabled;
  bus.cycles_n(2);
  EXPECT_TRUE(bus.bank.drive(1).feedback().valid);
  EXPECT_EQ(bus.bank.status().drives[1].faults, 1u);
  EXPECT_TRUE(bus.bank.status().operational);
  expect_no_surprises(bus);
}

struct Cia402RunningTwoResets : Cia402Running {
  static DriveConfig config() {
    DriveConfig c;
    c.fault_reset_attempts = 2;
    return c;
  }
  Cia402RunningTwoResets() : Cia402Running(config()) {}
};

TEST_F(Cia402RunningTwoResets, ResetsAreBoundedAndTheDriveStaysInvalid) {
  bus.script[3].push_back(
      {sdo_frame(0x600, 4, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 4, 0x4B, 0x603F, 0, 0x7500)}});
  bus.tpdo[3].statusword = kSwFault;  // and it stays in fault
  std::vector<int> reset_cycles;
  int last = -2;
  for (int i = 0; i < 300; ++i) {
    bus.cycle();
    const int cw = bus.controlword(3);
    if (cw == kFaultReset) {
      EXPECT_NE(last, kFaultReset) << "an edge needs bit 7 low first";
      reset_cycles.push_back(i);
    }
    last = cw;
    if (i > 0) {  // cycle 0 read the TPDO from before the fault
      EXPECT_FALSE(bus.bank.drive(3).feedback().valid) << i;
    }
  }
  ASSERT_EQ(reset_cycles.size(), 2u);
  EXPECT_GE(reset_cycles[1] - reset_cycles[0], 10) << "fault_reset_wait_us apart";
  EXPECT_TRUE(bus.bank.status().drives[3].fault_resets_exhausted);
  EXPECT_EQ(bus.bank.status().drives[3].error_code, 0x7500);
  EXPECT_EQ(describe(bus.bank),
            "drive bus: node 4: fault, error code 0x7500, 2 of 2 resets tried, giving up");
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid);
  expect_no_surprises(bus);
}

TEST_F(Cia402Running, EmcyIsCountedAndHoldsTheDriveWhileItsErrorRegisterSaysAnError) {
  // 0x4210 excess temperature, error register 0x09 (generic + temperature): an error present.
  bus.pending.push_back(frame(0x083, {0x10, 0x42, 0x09, 0, 0, 0, 0, 0}));
  bus.cycle();
  const Cia402DriveStatus& d = bus.bank.status().drives[2];
  EXPECT_EQ(d.emcy_count, 1u);
  EXPECT_EQ(d.last_emcy_code, 0x4210);
  EXPECT_EQ(d.last_emcy_error_register, 0x09);
  EXPECT_TRUE(d.emcy_active);
  EXPECT_FALSE(bus.bank.drive(2).feedback().valid);
  EXPECT_EQ(describe(bus.bank), "drive bus: node 3: EMCY 0x4210 active (1 EMCY frames)");
  bus.pending.push_back(frame(0x083, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));  // error reset
  bus.cycle();
  EXPECT_EQ(d.emcy_count, 2u);
  EXPECT_FALSE(d.emcy_active);
  EXPECT_TRUE(bus.bank.drive(2).feedback().valid);
  // A warning: a code, but the register says no error is present. Counted, kept, no hold.
  bus.pending.push_back(frame(0x083, {0x10, 0x42, 0x00, 0, 0, 0, 0, 0}));
  bus.cycle();
  EXPECT_EQ(d.emcy_count, 3u);
  EXPECT_EQ(d.last_emcy_code, 0x4210);
  EXPECT_FALSE(d.emcy_active);
  EXPECT_TRUE(bus.bank.drive(2).feedback().valid);
  EXPECT_EQ(bus.bank.status().emcy_frames, 3u);
  // A SYNC (0x080) is no EMCY of a node 0.
  bus.pending.push_back(frame(0x080, {}));
  bus.cycle();
  EXPECT_EQ(bus.bank.status().emcy_frames, 3u);
}

TEST_F(Cia402Running, ALostHeartbeatInvalidatesThatDriveUntilItIsBack) {
  bus.heartbeat_on[3] = false;
  bus.cycles_n(25);
  EXPECT_TRUE(bus.bank.drive(3).feedback().valid) << "within 300 ms";
  bus.cycles_n(15);
  EXPECT_TRUE(bus.bank.status().drives[3].heartbeat_lost);
  EXPECT_FALSE(bus.bank.drive(3).feedback().valid);
  EXPECT_TRUE(bus.bank.drive(2).feedback().valid);
  EXPECT_EQ(describe(bus.bank), "drive bus: node 4: heartbeat lost (none for 300 ms)");
  bus.heartbeat_on[3] = true;
  bus.cycles_n(11);
  EXPECT_FALSE(bus.bank.status().drives[3].heartbeat_lost);
  EXPECT_TRUE(bus.bank.drive(3).feedback().valid);
}

TEST_F(Cia402Running, AMissingTpdoInvalidatesThatDriveAfterTheFeedbackTimeout) {
  bus.tpdo[0].on = false;
  bus.cycles_n(10);
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid) << "100 ms is not yet longer than 100 ms";
  bus.cycles_n(2);
  EXPECT_FALSE(bus.bank.drive(0).feedback().valid);
  EXPECT_TRUE(bus.bank.status().drives[0].pdo_missing);
  EXPECT_EQ(describe(bus.bank), "drive bus: node 1: TPDO1 missing (none for 100000 us)");
  bus.tpdo[0].on = true;
  bus.cycles_n(2);
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid);
  EXPECT_FALSE(bus.bank.status().drives[0].pdo_missing);
}

TEST_F(Cia402Running, QuickStopReachesAllFourDrivesInTheSameStepAndNothingReenables) {
  bus.quick_stop = true;
  bus.cycle();
  for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.controlword(k), kQuickStop) << k;
  ASSERT_EQ(bus.count(0x080), 1);
  EXPECT_EQ(bus.last_id(), 0x080) << "and the SYNC they act on, after them";
  // The drives ramp down (quick stop active), then disable (option 2): still quick stop.
  for (auto& t : bus.tpdo) t.statusword = kSwQuickStopActive;
  bus.cycles_n(2);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.controlword(k), kQuickStop);
  for (auto& t : bus.tpdo) t.statusword = kSwSwitchOnDisabled;
  for (int i = 0; i < 50; ++i) {
    bus.cycle();
    for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.controlword(k), kQuickStop);
  }
  EXPECT_FALSE(bus.bank.status().operational);
  // Cleared: the walk from switch on disabled.
  bus.quick_stop = false;
  bus.cycle();
  for (int k = 0; k < 4; ++k) EXPECT_EQ(bus.controlword(k), kShutdown);
  bus.enable_all();
  EXPECT_TRUE(bus.bank.status().operational);
}

TEST_F(Cia402Running, ABootUpMessageBringsThatDriveUpAgain) {
  bus.pending.push_back(frame(0x701, {0x00}));
  const auto s = bringup_script(1, true, bus.config, bus.limits);
  bus.script[0].assign(s.begin(), s.end());
  bus.nmt_state[0] = 0x7F;
  bus.tpdo[0].on = false;
  bus.cycle();
  EXPECT_EQ(bus.bank.status().drives[0].phase, BringupPhase::kConfiguring);
  EXPECT_FALSE(bus.bank.drive(0).feedback().valid);
  EXPECT_FALSE(bus.bank.status().drives[0].pdo_missing) << "judged again once running";
  for (int i = 0; i < 40 && !bus.script[0].empty(); ++i) bus.cycle();
  EXPECT_TRUE(bus.script[0].empty());
  EXPECT_EQ(bus.bank.status().drives[0].phase, BringupPhase::kRunning);
  bus.tpdo[0].on = true;
  bus.tpdo[0].statusword = kSwSwitchOnDisabled;
  bus.cycles_n(2);
  EXPECT_EQ(bus.controlword(0), kShutdown);
  EXPECT_TRUE(bus.bank.drive(1).feedback().valid) << "the others ran on";
  expect_no_surprises(bus);
}

TEST_F(Cia402Running, NoFaultResetWhileQuickStopHoldsOneAfterTheClear) {
  bus.script[0].push_back(
      {sdo_frame(0x600, 1, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 1, 0x4B, 0x603F, 0, 0x5000)}});
  bus.quick_stop = true;
  bus.tpdo[0].statusword = kSwFault;
  for (int i = 0; i < 50; ++i) {
    bus.cycle();
    EXPECT_EQ(bus.controlword(0), kQuickStop) << i;
  }
  EXPECT_EQ(bus.bank.status().drives[0].error_code, 0x5000) << "the code is read meanwhile";
  EXPECT_EQ(bus.bank.status().drives[0].fault_resets, 0);
  bus.quick_stop = false;
  bus.cycle();
  EXPECT_EQ(bus.controlword(0), kFaultReset);
  expect_no_surprises(bus);
}

struct Cia402RunningQuickCountReset : Cia402Running {
  static DriveConfig config() {
    DriveConfig c;
    c.fault_reset_attempts = 1;
    c.fault_count_reset_us = 500'000;
    return c;
  }
  Cia402RunningQuickCountReset() : Cia402Running(config()) {}
  // One fault of drive 1, its reset, and the walk back to enabled.
  void fault_and_recover(std::uint16_t code) {
    bus.script[0].push_back(
        {sdo_frame(0x600, 1, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 1, 0x4B, 0x603F, 0, code)}});
    bus.tpdo[0].statusword = kSwFault;
    int resets = 0;
    for (int i = 0; i < 6; ++i) {
      bus.cycle();
      resets += bus.controlword(0) == kFaultReset ? 1 : 0;
    }
    EXPECT_EQ(resets, 1);
    for (const std::uint16_t sw : {kSwSwitchOnDisabled, kSwReady, kSwSwitchedOn, kSwEnabled}) {
      bus.tpdo[0].statusword = sw;
      bus.cycles_n(2);
    }
  }
};

TEST_F(Cia402RunningQuickCountReset, TheResetCountStartsAgainAfterAWhileEnabled) {
  fault_and_recover(0x2310);
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid);
  EXPECT_EQ(bus.bank.status().drives[0].fault_resets, 1);
  bus.cycles_n(51);  // enabled for more than 500 ms
  EXPECT_EQ(bus.bank.status().drives[0].fault_resets, 0);
  fault_and_recover(0x2311);
  EXPECT_TRUE(bus.bank.drive(0).feedback().valid) << "a second fault is reset too";
  EXPECT_EQ(bus.bank.status().drives[0].faults, 2u);
  // A third fault right away: the one reset is spent.
  bus.script[0].push_back(
      {sdo_frame(0x600, 1, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 1, 0x4B, 0x603F, 0, 0x2312)}});
  bus.tpdo[0].statusword = kSwFault;
  for (int i = 0; i < 30; ++i) {
    bus.cycle();
    EXPECT_NE(bus.controlword(0), kFaultReset) << i;
  }
  EXPECT_TRUE(bus.bank.status().drives[0].fault_resets_exhausted);
  expect_no_surprises(bus);
}

TEST(Cia402Bringup, FramesThePortRefusesAreCountedAndSentInALaterCycle) {
  DriveBus bus;
  bus.script_bringup(true);
  bus.cycles_n(3);
  bus.port.fail_sends = true;
  bus.cycles_n(5);
  EXPECT_GT(bus.bank.status().send_failures, 0u);
  EXPECT_FALSE(bus.bank.status().failed) << "a full queue is no SDO timeout";
  bus.port.fail_sends = false;
  for (int i = 0; i < 100 && !bus.scripts_done(); ++i) bus.cycle();
  EXPECT_TRUE(bus.scripts_done());
  expect_no_surprises(bus);
}

// ---- under a StrutNode ----------------------------------------------------------------------

TEST(Cia402Board, StrutNodeHoldsWithTheDriveFeedbackFaultOnADriveFaultAndRollsAfterTheReset) {
  BoardOnBus board;
  ASSERT_TRUE(board.init());
  DriveBus& bus = board.bus;
  StrutNode& node = board.node;
  bus.bring_up(true, kPos);
  EXPECT_TRUE(node.telemetry().fault_word & kFaultDriveFeedback) << "not enabled yet";
  bus.enable_all();
  bus.cycle();
  EXPECT_FALSE(node.telemetry().fault_word & kFaultDriveFeedback);
  // The node commands its hold: the measured rest length, as counts.
  EXPECT_NEAR(bus.target(0), kPos, 1);

  bus.script[2].push_back(
      {sdo_frame(0x600, 3, 0x40, 0x603F, 0, 0), {sdo_frame(0x580, 3, 0x4B, 0x603F, 0, 0x3210)}});
  bus.tpdo[2].statusword = kSwFault;
  bus.cycles_n(2);
  EXPECT_TRUE(node.telemetry().fault_word & kFaultDriveFeedback);
  bus.cycles_n(2);
  EXPECT_EQ(bus.bank.status().drives[2].error_code, 0x3210);
  bus.tpdo[2].statusword = kSwSwitchOnDisabled;
  bus.cycles_n(2);
  bus.tpdo[2].statusword = kSwReady;
  bus.cycles_n(2);
  bus.tpdo[2].statusword = kSwSwitchedOn;
  bus.cycles_n(2);
  bus.tpdo[2].statusword = kSwEnabled;
  bus.cycles_n(3);
  EXPECT_FALSE(node.telemetry().fault_word & kFaultDriveFeedback);
  expect_no_surprises(bus);
}

}  // namespace
}  // namespace sb::fw::cia402::test
