// The virtual drive's CiA 402 power state machine against CiA 402-2: every transition 0..16 of
// figure 23 from the controlword values of table 33, and the statusword each state reads back
// (table 30's bits plus voltage enabled, bit 4, and remote, bit 9), written out literally.
#include <gtest/gtest.h>

#include "tests/sim/test_virtual_cia402_harness.hpp"

namespace sb::sim {
namespace {

using fw::cia402::State;
using testing::DriveBench;

// Statuswords of this drive in each state, with no mode of operation selected (0x6060 = 0), so
// no mode bits: table 30's pattern | 0x0200 remote | 0x0010 voltage enabled where the power stage
// is on.
constexpr std::uint16_t kSwSwitchOnDisabled = 0x0240;
constexpr std::uint16_t kSwReadyToSwitchOn = 0x0231;
constexpr std::uint16_t kSwSwitchedOn = 0x0233;
constexpr std::uint16_t kSwOperationEnabled = 0x0237;
constexpr std::uint16_t kSwQuickStopActive = 0x0217;  // + 0x0400 once the ramp has finished
constexpr std::uint16_t kSwFaultReactionActive = 0x020F;
constexpr std::uint16_t kSwFault = 0x0208;

// Table 33.
constexpr std::uint16_t kShutdown = 0x0006;
constexpr std::uint16_t kSwitchOn = 0x0007;
constexpr std::uint16_t kEnableOperation = 0x000F;
constexpr std::uint16_t kDisableVoltage = 0x0000;
constexpr std::uint16_t kQuickStop = 0x0002;
constexpr std::uint16_t kDisableOperation = 0x0007;
constexpr std::uint16_t kFaultReset = 0x0080;

struct Step {
  std::uint16_t controlword;
  State state;
  int transition;
  std::uint16_t statusword;
};

void walk(DriveBench& bench, std::initializer_list<Step> steps) {
  for (const Step& s : steps) {
    SCOPED_TRACE(::testing::Message() << "controlword 0x" << std::hex << s.controlword
                                      << " transition " << std::dec << s.transition);
    bench.controlword(s.controlword);
    EXPECT_EQ(bench.drive.state(), s.state);
    EXPECT_EQ(bench.statusword(), s.statusword);
  }
}

TEST(VirtualCia402StateMachine, PowerUpTakesTransitions0And1ToSwitchOnDisabled) {
  DriveBench bench;
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(bench.statusword(), kSwSwitchOnDisabled);
}

TEST(VirtualCia402StateMachine, Transitions2345AndBack) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kSwitchOn, State::kSwitchedOn, 3, kSwSwitchedOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kDisableOperation, State::kSwitchedOn, 5, kSwSwitchedOn},
               {kShutdown, State::kReadyToSwitchOn, 6, kSwReadyToSwitchOn},
               {kDisableVoltage, State::kSwitchOnDisabled, 7, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, Transition7ByQuickStop) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kQuickStop, State::kSwitchOnDisabled, 7, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, Transition8ShutdownFromOperationEnabled) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kSwitchOn, State::kSwitchedOn, 3, kSwSwitchedOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kShutdown, State::kReadyToSwitchOn, 8, kSwReadyToSwitchOn}});
}

TEST(VirtualCia402StateMachine, Transition9DisableVoltageFromOperationEnabled) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kSwitchOn, State::kSwitchedOn, 3, kSwSwitchedOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kDisableVoltage, State::kSwitchOnDisabled, 9, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, Transition10ByDisableVoltageAndByQuickStop) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kSwitchOn, State::kSwitchedOn, 3, kSwSwitchedOn},
               {kDisableVoltage, State::kSwitchOnDisabled, 10, kSwSwitchOnDisabled},
               {kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kSwitchOn, State::kSwitchedOn, 3, kSwSwitchedOn},
               {kQuickStop, State::kSwitchOnDisabled, 10, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, SwitchOnAndEnableFromReadyTakes3Then4) {
  DriveBench bench;
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled}});
}

TEST(VirtualCia402StateMachine, Transitions11And12QuickStopCompletesToSwitchOnDisabled) {
  DriveBench bench;  // 0x605A default 2: quick stop ramp, then switch on disabled
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kQuickStop, State::kQuickStopActive, 11, kSwQuickStopActive}});
  bench.run_ms(1);  // standing still: the ramp is over at once
  EXPECT_EQ(bench.drive.state(), State::kSwitchOnDisabled);
  EXPECT_EQ(bench.statusword(), kSwSwitchOnDisabled);
}

TEST(VirtualCia402StateMachine, Transition12ByDisableVoltage) {
  DriveBench bench;
  bench.expect_write16(0x605A, 0, 6);  // stay in quick stop active
  walk(bench, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kQuickStop, State::kQuickStopActive, 11, kSwQuickStopActive}});
  bench.run_ms(5);
  EXPECT_EQ(bench.drive.state(), State::kQuickStopActive);
  EXPECT_EQ(bench.statusword(), kSwQuickStopActive | 0x0400);  // target reached: standstill
  walk(bench, {{kDisableVoltage, State::kSwitchOnDisabled, 12, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, Transition16OnlyWithOptionCodes5To8) {
  DriveBench stays;
  stays.expect_write16(0x605A, 0, 6);
  walk(stays, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
               {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
               {kQuickStop, State::kQuickStopActive, 11, kSwQuickStopActive},
               {kEnableOperation, State::kOperationEnabled, 16, kSwOperationEnabled}});

  DriveBench disables;  // option 2: enable operation in quick stop active is no command
  walk(disables, {{kShutdown, State::kReadyToSwitchOn, 2, kSwReadyToSwitchOn},
                  {kEnableOperation, State::kOperationEnabled, 4, kSwOperationEnabled},
                  {kQuickStop, State::kQuickStopActive, 11, kSwQuickStopActive},
                  {kEnableOperation, State::kQuickStopActive, -1, kSwQuickStopActive}});
}

TEST(VirtualCia402StateMachine, Transitions13And14FromEveryState) {
  const std::initializer_list<std::uint16_t> paths[] = {
      {}, {kShutdown}, {kShutdown, kSwitchOn}, {kShutdown, kSwitchOn, kEnableOperation}};
  for (const auto& path : paths) {
    DriveBench bench;
    for (const std::uint16_t cw : path) bench.controlword(cw);
    bench.drive.inject_fault(0x2310);
    EXPECT_EQ(bench.drive.state(), State::kFaultReactionActive);
    EXPECT_EQ(bench.statusword(), kSwFaultReactionActive);
    bench.run_ms(1);
    EXPECT_EQ(bench.drive.state(), State::kFault);
    EXPECT_EQ(bench.statusword(), kSwFault);
  }
  DriveBench quick_stop;
  quick_stop.expect_write16(0x605A, 0, 6);
  for (const std::uint16_t cw : {kShutdown, kEnableOperation, kQuickStop}) {
    quick_stop.controlword(cw);
  }
  quick_stop.drive.inject_fault(0x2310);
  EXPECT_EQ(quick_stop.drive.state(), State::kFaultReactionActive);
}

TEST(VirtualCia402StateMachine, Transition15OnTheRisingEdgeOfBit7Only) {
  DriveBench bench;
  bench.drive.inject_fault(0x2310);
  bench.run_ms(1);
  ASSERT_EQ(bench.drive.state(), State::kFault);
  // Commands other than fault reset do nothing in fault.
  walk(bench,
       {{kShutdown, State::kFault, -1, kSwFault}, {kEnableOperation, State::kFault, -1, kSwFault}});
  walk(bench, {{kFaultReset, State::kSwitchOnDisabled, 15, kSwSwitchOnDisabled}});
  // Bit 7 held high: a new fault is not reset by it, only by the next rising edge.
  bench.drive.inject_fault(0x2310);
  bench.run_ms(1);
  walk(bench, {{kFaultReset, State::kFault, -1, kSwFault},
               {0x0000, State::kFault, -1, kSwFault},
               {kFaultReset, State::kSwitchOnDisabled, 15, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, NoTransitionsFromSwitchOnDisabledButShutdown) {
  DriveBench bench;
  walk(bench, {{kSwitchOn, State::kSwitchOnDisabled, -1, kSwSwitchOnDisabled},
               {kEnableOperation, State::kSwitchOnDisabled, -1, kSwSwitchOnDisabled},
               {kQuickStop, State::kSwitchOnDisabled, -1, kSwSwitchOnDisabled},
               // bit 7 set: no command of table 33 but fault reset
               {0x0086, State::kSwitchOnDisabled, -1, kSwSwitchOnDisabled}});
}

TEST(VirtualCia402StateMachine, TableRowsDecodeToTheirStates) {
  // The statuswords above decode through table 30 (the shared decoder) to the state they name.
  EXPECT_EQ(fw::cia402::decode_statusword(kSwSwitchOnDisabled), State::kSwitchOnDisabled);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwReadyToSwitchOn), State::kReadyToSwitchOn);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwSwitchedOn), State::kSwitchedOn);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwOperationEnabled), State::kOperationEnabled);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwQuickStopActive), State::kQuickStopActive);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwFaultReactionActive), State::kFaultReactionActive);
  EXPECT_EQ(fw::cia402::decode_statusword(kSwFault), State::kFault);
}

}  // namespace
}  // namespace sb::sim
