// The meter behind both state_accuracy (lockstep) and state_agreement (HIL): what it counts, and
// what it leaves out.
#include <gtest/gtest.h>

#include "sim_hal/lockstep/agreement_meter.hpp"

namespace sb::sim {
namespace {

constexpr int kUnknown = AgreementMeter::kUnknownFace;
constexpr std::array<bool, topo::kRods> kAllAlive{true, true, true, true, true, true};

std::array<int, topo::kRods> all(int face) {
  std::array<int, topo::kRods> f{};
  f.fill(face);
  return f;
}

TEST(AgreementMeter, CountsOnlyAfterTheSettleCyclesOnOneFace) {
  AgreementMeter m(3);
  for (int k = 0; k < 3; ++k) m.update(5, all(1), kAllAlive);  // boards still on the old face
  EXPECT_EQ(m.stats().counted_cycles, 0u);
  for (int k = 0; k < 4; ++k) m.update(5, all(5), kAllAlive);
  EXPECT_EQ(m.stats().counted_cycles, 4u);
  EXPECT_EQ(m.stats().agreed_cycles, 4u);
  EXPECT_DOUBLE_EQ(m.stats().agreement(), 1.0);
}

TEST(AgreementMeter, LeavingTheFaceOrLandingOnAnotherRestartsTheSettleTime) {
  AgreementMeter m(2);
  for (int k = 0; k < 5; ++k) m.update(5, all(5), kAllAlive);
  EXPECT_EQ(m.stats().counted_cycles, 3u);
  m.update(kUnknown, all(5), kAllAlive);  // in the air, mid-flop
  m.update(7, all(5), kAllAlive);
  m.update(7, all(5), kAllAlive);
  EXPECT_EQ(m.stats().counted_cycles, 3u) << "settling again on face 7";
  m.update(7, all(5), kAllAlive);
  EXPECT_EQ(m.stats().counted_cycles, 4u);
  EXPECT_EQ(m.stats().wrong_cycles, 1u);
}

TEST(AgreementMeter, OneWrongBoardMakesTheCycleWrongAndUnknownIsNotAgreement) {
  AgreementMeter m(0);
  auto faces = all(4);
  faces[2] = 9;
  m.update(4, faces, kAllAlive);
  m.update(4, faces, kAllAlive);
  faces[2] = kUnknown;
  m.update(4, faces, kAllAlive);
  m.update(4, all(4), kAllAlive);
  const AgreementStats& s = m.stats();
  EXPECT_EQ(s.counted_cycles, 4u);
  EXPECT_EQ(s.wrong_cycles, 2u);
  EXPECT_EQ(s.longest_wrong_run, 2);
  EXPECT_EQ(s.unknown_cycles, 1u);
  EXPECT_EQ(s.agreed_cycles, 1u);
  EXPECT_DOUBLE_EQ(s.agreement(), 0.25);
}

TEST(AgreementMeter, DeadBoardsAreLeftOutAndNoBoardMeansNothingCounted) {
  AgreementMeter m(0);
  auto faces = all(4);
  faces[3] = kUnknown;  // a dead board says nothing
  auto alive = kAllAlive;
  alive[3] = false;
  m.update(4, faces, alive);
  EXPECT_EQ(m.stats().agreed_cycles, 1u);
  m.update(4, faces, std::array<bool, topo::kRods>{});
  EXPECT_EQ(m.stats().counted_cycles, 1u);
}

}  // namespace
}  // namespace sb::sim
