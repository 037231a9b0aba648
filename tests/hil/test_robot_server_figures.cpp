// The HIL server's stop and recovery figures without a CAN bus: a fake port plays six boards'
// status frames, and the summary must count what the lockstep runner's meter would.
#include <gtest/gtest.h>

#include "firmware/protocol/messages.hpp"
#include "sim_hal/hil/robot_server.hpp"
#include "sim_hal/virtual_robot.hpp"
#include "tests/hil/queue_port.hpp"

namespace sb::sim::hil {
namespace {

using test::QueuePort;

struct Boards {
  std::array<std::uint8_t, topo::kRods> sequence{};
  void report(QueuePort& port, int face, fw::RecoveryKind recovery, bool gave_up) {
    for (int s = 0; s < topo::kRods; ++s) {
      fw::proto::StrutStatusMsg m;
      m.strut = s;
      m.sequence = sequence[static_cast<std::size_t>(s)]++;
      m.face = face < 0 ? fw::proto::kUnknown8 : static_cast<std::uint8_t>(face);
      m.recovery = static_cast<std::uint8_t>(recovery);
      m.recovery_gave_up = gave_up;
      hal::CanFrame f;
      ASSERT_TRUE(fw::proto::encode(m, f));
      port.rx.push_back(f);
    }
  }
};

TEST(RobotServerFigures, CountsUnknownTimeAndRecoveriesFromTheStatusFrames) {
  QueuePort port;
  ServerOptions o;
  o.settle_s = 0.5;
  o.targets = {{50.0, 0.0}, {50.0, 50.0}};
  RobotServer server(port, o);
  ASSERT_TRUE(server.init());
  Boards boards;
  constexpr std::uint64_t kPeriod_us = 10'000;
  std::uint64_t now_us = 1'000'000;
  auto cycles = [&](int n, int face, fw::RecoveryKind k, bool gave_up) {
    for (int i = 0; i < n; ++i) {
      boards.report(port, face, k, gave_up);
      server.cycle(now_us);
      now_us += kPeriod_us;
    }
  };
  const int start_face = server.robot().face_down();
  cycles(100, start_face, fw::RecoveryKind::kNone, false);
  ASSERT_TRUE(server.armed());
  cycles(200, -1, fw::RecoveryKind::kFacelessRest, false);  // 2 s unknown, recovering
  cycles(100, start_face, fw::RecoveryKind::kNone, false);
  cycles(150, -1, fw::RecoveryKind::kStalledFlop, true);  // gave up, holds
  const RunFigures f = server.summary().figures;
  EXPECT_NEAR(f.stops.unknown_state_s, 3.5, 0.03);
  EXPECT_NEAR(f.stops.unknown_at_end_s, 1.5, 0.03);
  const RecoveryTally& faceless =
      f.recoveries[static_cast<std::size_t>(fw::RecoveryKind::kFacelessRest)];
  EXPECT_EQ(faceless.started, 1);
  EXPECT_EQ(faceless.succeeded, 1);
  const RecoveryTally& stalled =
      f.recoveries[static_cast<std::size_t>(fw::RecoveryKind::kStalledFlop)];
  EXPECT_EQ(stalled.started, 1);
  EXPECT_EQ(stalled.gave_up, 1);
  EXPECT_TRUE(f.gave_up_at_end);
  EXPECT_EQ(f.targets_total, 2);
  EXPECT_EQ(f.targets_reached, 0);
  // The robot was never driven: it stood on its start face the whole run.
  EXPECT_NEAR(f.stops.longest_still_s, 5.5, 0.03);
  EXPECT_NEAR(f.stops.longest_without_state_change_s, 5.5, 0.03);
  EXPECT_EQ(f.outcome, Outcome::kRecoveryGaveUp) << f.outcome_detail;
  EXPECT_EQ(f.outcome_detail,
            "reached 0 of 2 targets: stalled_flop recovery gave up and the robot held for the last "
            "5.5 s");
}

}  // namespace
}  // namespace sb::sim::hil
