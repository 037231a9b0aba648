// The safety record's format (firmware/safety/safety_record.hpp): a round trip for every value it
// holds, every byte of a good record damaged in turn, and what a board finds in its store at boot.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/safety_record.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::test {
namespace {

TEST(SafetyRecord, RoundTripsEveryLatchAndSource) {
  for (const bool latched : {false, true}) {
    for (int source = 0; source <= 0xFF; ++source) {
      const EstopRecord r{.latched = latched, .source = static_cast<std::uint8_t>(source)};
      const SafetyRecordBytes bytes = serialize_safety_record(r);
      EstopRecord back{};
      ASSERT_EQ(parse_safety_record(bytes, back), SafetyState::kOk);
      EXPECT_EQ(back, r);
    }
  }
}

TEST(SafetyRecord, LayoutIsTheDocumentedOne) {
  const SafetyRecordBytes b = serialize_safety_record({.latched = true, .source = 42});
  EXPECT_EQ(b[0], 'S');
  EXPECT_EQ(b[1], 'B');
  EXPECT_EQ(b[2], 'E');
  EXPECT_EQ(b[3], 'S');
  EXPECT_EQ(b[4], 1) << "format";
  EXPECT_EQ(b[5], 1) << "latched";
  EXPECT_EQ(b[6], 42) << "source";
  EXPECT_EQ(b[7], 0) << "reserved";
}

TEST(SafetyRecord, AnyChangedBitIsDamage) {
  const SafetyRecordBytes good = serialize_safety_record({.latched = false, .source = 0xFF});
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      SafetyRecordBytes b = good;
      b[i] = static_cast<std::uint8_t>(b[i] ^ (1u << bit));
      EstopRecord out{};
      EXPECT_EQ(parse_safety_record(b, out), SafetyState::kRecordDamaged)
          << "byte " << i << " bit " << bit;
    }
  }
}

TEST(SafetyRecord, WrongSizesAreDamageAndNoBytesIsMissing) {
  const SafetyRecordBytes good = serialize_safety_record({});
  EstopRecord out{};
  EXPECT_EQ(parse_safety_record({}, out), SafetyState::kRecordMissing);
  for (std::size_t n = 1; n < good.size(); ++n) {
    EXPECT_EQ(parse_safety_record(std::span(good.data(), n), out), SafetyState::kRecordDamaged);
  }
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_EQ(parse_safety_record(longer, out), SafetyState::kRecordDamaged);
}

TEST(SafetyRecord, WhatABoardFindsInItsStore) {
  {
    FakeStore s;
    EXPECT_EQ(read_persisted_estop(s).state, SafetyState::kBlank) << "a new board";
    s.blank_store = false;
    EXPECT_EQ(read_persisted_estop(s).state, SafetyState::kRecordMissing) << "a store with history";
    ASSERT_TRUE(write_persisted_estop(s, {.latched = true, .source = 9}));
    const PersistedEstop p = read_persisted_estop(s);
    EXPECT_EQ(p.state, SafetyState::kOk);
    EXPECT_EQ(p.record, (EstopRecord{.latched = true, .source = 9}));
    s.fail_safety = true;
    EXPECT_FALSE(write_persisted_estop(s, {}));
    EXPECT_EQ(read_persisted_estop(s).record.latched, true) << "a failed write keeps the old";
  }
  {
    FakeStore s;
    const std::vector<std::uint8_t> oversize(hal::kSafetyRecordMaxBytes + 1, 0);
    ASSERT_FALSE(s.safety.write(oversize)) << "the store refuses it";
    ASSERT_TRUE(s.safety.write(std::vector<std::uint8_t>(hal::kSafetyRecordMaxBytes, 0)));
    EXPECT_EQ(read_persisted_estop(s).state, SafetyState::kRecordDamaged);
  }
}

// The reserved estop_source values are distinct, above every node id a frame may name.
TEST(SafetyRecord, ReservedSourcesAreAboveEveryNodeId) {
  const std::uint8_t reserved[] = {kEstopSourcePeer, kEstopSourceSafetyLost, kEstopSourceUnreadable,
                                   kEstopSourceBootHold, kEstopSourceNone};
  for (std::size_t i = 0; i < std::size(reserved); ++i) {
    EXPECT_GE(reserved[i], kEstopSourceFirstReserved);
    for (std::size_t j = i + 1; j < std::size(reserved); ++j) EXPECT_NE(reserved[i], reserved[j]);
  }
}

}  // namespace
}  // namespace sb::fw::test
