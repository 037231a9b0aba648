// The meter behind both state_accuracy (lockstep) and state_agreement (HIL): what it counts, and
// what it leaves out.
#include <gtest/gtest.h>

#include "sim_hal/lockstep/agreement_meter.hpp"

#include "firmware/topology/faces.hpp"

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

TEST(AgreementMeter, AFacelessRestIsCountedAsUnknownNotLeftOut) {
  AgreementMeter m(1);
  constexpr int kFaceless = AgreementMeter::kFacelessRest;
  for (int k = 0; k < 4; ++k) m.update(kFaceless, all(kUnknown), kAllAlive);
  for (int k = 0; k < 2; ++k)
    m.update(kFaceless, all(6), kAllAlive);  // a board's guess is no truth
  const AgreementStats& s = m.stats();
  EXPECT_EQ(s.counted_cycles, 5u) << "after the one settle cycle";
  EXPECT_EQ(s.faceless_rest_cycles, 5u);
  EXPECT_EQ(s.unknown_cycles, 5u);
  EXPECT_EQ(s.agreed_cycles, 0u);
  EXPECT_EQ(s.wrong_cycles, 0u);
  EXPECT_DOUBLE_EQ(s.agreement(), 0.0);
}

TEST(AgreementMeter, ARestOnTwoFacesTakesEitherFaceAsRightAndNoOther) {
  const std::uint16_t two_faces = (1u << 3) | (1u << 5) | (1u << 8) | (1u << 10);  // 14 and 15
  ASSERT_EQ(topo::face_node_mask(14) | topo::face_node_mask(15), two_faces);
  AgreementMeter m(1);
  constexpr int kFaceless = AgreementMeter::kFacelessRest;
  m.update(kFaceless, all(14), kAllAlive, two_faces);  // settling
  m.update(kFaceless, all(14), kAllAlive, two_faces);
  m.update(kFaceless, all(15), kAllAlive, two_faces);
  m.update(kFaceless, all(3), kAllAlive, two_faces);
  m.update(kFaceless, all(kUnknown), kAllAlive, two_faces);
  const AgreementStats& s = m.stats();
  EXPECT_EQ(s.counted_cycles, 4u);
  EXPECT_EQ(s.agreed_cycles, 2u);
  EXPECT_EQ(s.wrong_cycles, 1u);
  EXPECT_EQ(s.unknown_cycles, 1u);
  EXPECT_EQ(s.faceless_rest_cycles, 0u) << "a face is down: not faceless";
}

TEST(AgreementMeter, RestTruthNamesAFaceOnlyForExactlyItsThreeEndcaps) {
  const int face = 14;
  const auto mask = static_cast<std::uint16_t>(topo::face_node_mask(face));
  EXPECT_EQ(AgreementMeter::rest_truth(face, mask, false), face);
  EXPECT_EQ(AgreementMeter::rest_truth(face, mask, true), face);
  // The seed-1 demo's {3, 4, 8} and the seed-2 demo's {3, 5, 8, 10} (faces 14 and 15 together).
  const std::uint16_t three = (1u << 3) | (1u << 4) | (1u << 8);
  const std::uint16_t two_faces = (1u << 3) | (1u << 5) | (1u << 8) | (1u << 10);
  EXPECT_EQ(AgreementMeter::rest_truth(face, three, true), AgreementMeter::kFacelessRest);
  EXPECT_EQ(AgreementMeter::rest_truth(face, two_faces, true), AgreementMeter::kFacelessRest);
  EXPECT_EQ(AgreementMeter::rest_truth(face, three, false), AgreementMeter::kUnknownFace)
      << "moving: not a rest";
  const std::uint16_t pivot = (1u << 3) | (1u << 8);
  EXPECT_EQ(AgreementMeter::rest_truth(face, pivot, true), AgreementMeter::kUnknownFace)
      << "two endcaps are a flop's pivot";
}

}  // namespace
}  // namespace sb::sim
