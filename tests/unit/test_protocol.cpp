// Proves the CAN message table is a consistent bus plan (unique ids, priority order, signals that
// fit and do not overlap) and that the table-driven codec round-trips every message.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "firmware/protocol/bus_load.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/signal_codec.hpp"

namespace sb::fw::proto {
namespace {

std::vector<std::uint16_t> ids_of(const MessageDesc& m) {
  std::vector<std::uint16_t> ids;
  ids.reserve(static_cast<std::size_t>(m.node_count));
  for (int k = 0; k < m.node_count; ++k) ids.push_back(m.can_id(k));
  return ids;
}

TEST(MessageTable, IdsAreUniqueElevenBitAndFollowTheClassNodePlan) {
  std::set<std::uint16_t> seen;
  for (const MessageDesc& m : kMessages) {
    EXPECT_LT(static_cast<int>(m.msg_class), kMaxClasses) << m.name;
    EXPECT_GE(m.node_count, 1) << m.name;
    EXPECT_LE(m.node_base + m.node_count, 1 << kNodeBits) << m.name;
    EXPECT_EQ(m.id_base(), (static_cast<unsigned>(m.msg_class) << 7) | m.node_base) << m.name;
    for (std::uint16_t id : ids_of(m)) {
      EXPECT_LE(id, hal::kMaxStandardId) << m.name;
      EXPECT_TRUE(seen.insert(id).second) << m.name << " reuses id " << id;
      EXPECT_EQ(class_of(id), m.msg_class);
    }
  }
}

TEST(MessageTable, EstopOutranksStatusWhichOutranksEverythingElse) {
  std::uint16_t max_estop = 0;
  std::uint16_t min_status = 0x7FF;
  std::uint16_t max_status = 0;
  std::uint16_t min_other = 0x7FF;
  int estops = 0;
  int statuses = 0;
  for (const MessageDesc& m : kMessages) {
    for (std::uint16_t id : ids_of(m)) {
      if (m.msg_class == MsgClass::kEstop) {
        max_estop = std::max(max_estop, id);
        ++estops;
      } else if (m.msg_class == MsgClass::kStrutStatus) {
        min_status = std::min(min_status, id);
        max_status = std::max(max_status, id);
        ++statuses;
      } else {
        min_other = std::min(min_other, id);
      }
    }
  }
  EXPECT_GE(estops, 1);
  EXPECT_EQ(statuses, 6);
  EXPECT_LT(max_estop, min_status);
  EXPECT_LT(max_status, min_other);
}

TEST(MessageTable, ReservedUploadClassesStayFree) {
  for (const MessageDesc& m : kMessages) {
    for (MsgClass reserved : kReservedClasses) EXPECT_NE(m.msg_class, reserved) << m.name;
  }
}

TEST(MessageTable, NamesAreUniqueAndDescribed) {
  std::set<std::string> names;
  for (const MessageDesc& m : kMessages) {
    ASSERT_NE(m.name, nullptr);
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_GT(std::strlen(m.comment), 0u) << m.name;
    std::set<std::string> signal_names;
    for (int i = 0; i < m.signal_count(); ++i) {
      EXPECT_TRUE(signal_names.insert(m.signals[i].name).second) << m.name << "." << i;
      EXPECT_NE(m.signals[i].unit, nullptr);
    }
  }
}

TEST(MessageTable, SignalsFitTheirDlcAndDoNotOverlap) {
  for (const MessageDesc& m : kMessages) {
    EXPECT_GE(m.dlc, 1) << m.name;
    EXPECT_LE(m.dlc, hal::kMaxDataBytes) << m.name;
    EXPECT_GE(m.signal_count(), 1) << m.name;
    std::uint64_t used = 0;
    for (int i = 0; i < m.signal_count(); ++i) {
      const SignalDesc& s = m.signals[i];
      EXPECT_GE(s.bit_length, s.is_signed ? 2 : 1) << m.name << "." << s.name;
      EXPECT_LE(s.start_bit + s.bit_length, 8 * m.dlc) << m.name << "." << s.name;
      EXPECT_GT(s.scale, 0.0) << m.name << "." << s.name;
      const std::uint64_t mask = low_bits_mask(s.bit_length) << s.start_bit;
      EXPECT_EQ(used & mask, 0u) << m.name << "." << s.name << " overlaps";
      used |= mask;
    }
    // The last data byte carries something: the dlc is not larger than needed.
    EXPECT_NE(used >> (8 * (m.dlc - 1)), 0u) << m.name << " dlc too large";
  }
}

TEST(MessageTable, PeriodicLoadIsWellUnderHalfTheBus) {
  EXPECT_LT(periodic_bus_load(), 0.5);
  EXPECT_EQ(message(MsgId::kStrutStatus).period_ms, 10);
}

TEST(MessageTable, FindMessageInvertsCanId) {
  for (const MessageDesc& m : kMessages) {
    for (int k = 0; k < m.node_count; ++k) {
      int instance = -1;
      EXPECT_EQ(find_message(m.can_id(k), &instance), &m);
      EXPECT_EQ(instance, k);
    }
  }
  for (MsgClass reserved : kReservedClasses)
    EXPECT_EQ(find_message(make_can_id(reserved, 0)), nullptr);
  EXPECT_EQ(find_message(make_can_id(MsgClass::kStrutStatus, 6)), nullptr);
}

TEST(SignalCodec, IsLittleEndianFromStartBit) {
  constexpr SignalDesc s16 = uint_sig("a", 4, 16, "");
  Payload p{};
  pack_signal(s16, 0xABCD, p);
  EXPECT_EQ(p[0], 0xD0);
  EXPECT_EQ(p[1], 0xBC);
  EXPECT_EQ(p[2], 0x0A);
  EXPECT_EQ(unpack_signal(s16, p), 0xABCD);
  constexpr SignalDesc i12 = scaled("b", 20, 12, true, 1.0, "", "");
  pack_signal(i12, -3, p);
  EXPECT_EQ(unpack_signal(i12, p), -3);
  EXPECT_EQ(unpack_signal(s16, p), 0xABCD) << "neighbouring signal untouched";
  static_assert(raw_min(scaled("c", 0, 16, true, 1.0, "", "")) == -32768);
  static_assert(raw_max(scaled("c", 0, 16, true, 1.0, "", "")) == 32767);
  static_assert(raw_max(uint_sig("d", 0, 8, "")) == 255);
}

TEST(SignalCodec, PhysicalConversionRoundsAndSaturates) {
  const SignalDesc& len = message(MsgId::kMuscleSetpoint).signals[0];
  EXPECT_EQ(physical_to_raw(len, 0.61234), 6123);
  EXPECT_EQ(physical_to_raw(len, 0.61236), 6124);
  EXPECT_EQ(physical_to_raw(len, -1.0), 0);
  EXPECT_EQ(physical_to_raw(len, 100.0), 65535);
  EXPECT_EQ(physical_to_raw(len, std::nan("")), 0);
  const SignalDesc& dir = message(MsgId::kGoal).signals[0];
  EXPECT_EQ(physical_to_raw(dir, 1.0), 32767);
  EXPECT_EQ(physical_to_raw(dir, -1.0), -32767);
  EXPECT_EQ(physical_to_raw(dir, -2.0), -32768);
}

// Every message, every instance, raw values at the edges of every signal's range and random ones.
TEST(SignalCodec, EveryMessageRoundTripsThroughTheTable) {
  std::mt19937_64 rng(1234);
  for (const MessageDesc& m : kMessages) {
    for (int k = 0; k < m.node_count; ++k) {
      for (int trial = 0; trial < 40; ++trial) {
        RawSignals raw{};
        for (int i = 0; i < m.signal_count(); ++i) {
          const SignalDesc& s = m.signals[i];
          const std::int64_t lo = raw_min(s);
          const std::int64_t hi = raw_max(s);
          if (trial == 0)
            raw[i] = lo;
          else if (trial == 1)
            raw[i] = hi;
          else if (trial == 2)
            raw[i] = 0;
          else
            raw[i] =
                lo + static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
        }
        hal::CanFrame frame;
        ASSERT_TRUE(pack_message(m, k, raw, frame)) << m.name;
        EXPECT_EQ(frame.id, m.can_id(k));
        EXPECT_EQ(frame.dlc, m.dlc);
        for (int b = m.dlc; b < hal::kMaxDataBytes; ++b) EXPECT_EQ(frame.data[b], 0) << m.name;
        RawSignals back{};
        int instance = -1;
        ASSERT_TRUE(unpack_message(m, frame, back, instance)) << m.name;
        EXPECT_EQ(instance, k);
        EXPECT_EQ(back, raw) << m.name << " trial " << trial;
      }
    }
    hal::CanFrame frame;
    EXPECT_FALSE(pack_message(m, m.node_count, RawSignals{}, frame)) << "no such instance";
  }
}

// The compile-time codec (what the firmware's messages use) must write and read exactly the bits
// the table-walking one does, for every message.
template <MsgId M>
void expect_compile_time_codec_matches_table(std::mt19937_64& rng) {
  const MessageDesc& m = message(M);
  for (int trial = 0; trial < 200; ++trial) {
    RawSignals raw{};
    for (int i = 0; i < m.signal_count(); ++i) {
      const SignalDesc& s = m.signals[i];
      raw[i] = raw_min(s) + static_cast<std::int64_t>(
                                rng() % static_cast<std::uint64_t>(raw_max(s) - raw_min(s) + 1));
    }
    const int k = static_cast<int>(rng() % static_cast<std::uint64_t>(m.node_count));
    hal::CanFrame walked;
    hal::CanFrame fixed;
    ASSERT_TRUE(pack_message(m, k, raw, walked));
    ASSERT_TRUE(pack_message<M>(k, raw, fixed));
    EXPECT_EQ(fixed.id, walked.id) << m.name;
    EXPECT_EQ(fixed.dlc, walked.dlc) << m.name;
    EXPECT_EQ(fixed.data, walked.data) << m.name;
    // Random payload bytes, including bits no signal uses.
    hal::CanFrame noisy = walked;
    for (auto& byte : noisy.data) byte = static_cast<std::uint8_t>(rng());
    RawSignals a{};
    RawSignals b{};
    int ka = -1;
    int kb = -1;
    ASSERT_TRUE(unpack_message(m, noisy, a, ka));
    ASSERT_TRUE(unpack_message<M>(noisy, b, kb));
    EXPECT_EQ(a, b) << m.name;
    EXPECT_EQ(ka, kb) << m.name;
  }
  hal::CanFrame frame;
  EXPECT_FALSE(pack_message<M>(m.node_count, RawSignals{}, frame)) << "no such instance";
}

template <std::size_t... I>
void expect_compile_time_codec_matches_table_for_all(std::index_sequence<I...> /*unused*/) {
  std::mt19937_64 rng(99);
  (expect_compile_time_codec_matches_table<static_cast<MsgId>(I)>(rng), ...);
}

TEST(SignalCodec, CompileTimeCodecMatchesTheTableWalkingOne) {
  expect_compile_time_codec_matches_table_for_all(std::make_index_sequence<kMessageCount>{});
}

TEST(SignalCodec, RejectsShortFramesAndForeignIds) {
  hal::CanFrame frame;
  ASSERT_TRUE(encode(StrutStatusMsg{.strut = 2, .face = 4}, frame));
  StrutStatusMsg out;
  EXPECT_TRUE(decode(frame, out));
  frame.dlc = 7;
  EXPECT_FALSE(decode(frame, out));
  frame.dlc = 8;
  frame.id = make_can_id(MsgClass::kGoal, 0);
  EXPECT_FALSE(decode(frame, out));
}

TEST(Messages, TypedRoundTrips) {
  hal::CanFrame f;
  {
    const EstopMsg in{.stop = true, .sequence = 200, .source_node = kHostNode};
    EstopMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, 0x000);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  for (int strut = 0; strut < 6; ++strut) {
    const StrutStatusMsg in{.strut = strut,
                            .contact_lo = true,
                            .contact_hi = strut % 2 == 0,
                            .contact_valid = true,
                            .sequence = static_cast<std::uint8_t>(250 + strut),
                            .face = static_cast<std::uint8_t>(strut == 5 ? kUnknown8 : 19),
                            .flop_state = 47,
                            .pool_version = 0xBEEF,
                            .pool_crc8 = 0x5A,
                            .fault_word = 0x81};
    StrutStatusMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, 0x080 + strut);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const float s = 1.0f / std::sqrt(3.0f);
    const GoalMsg in{.direction_body = {s, -s, s}, .sequence = 9, .valid = true};
    GoalMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_NEAR(out.direction_body.x, s, 1.0 / 32767);
    EXPECT_NEAR(out.direction_body.y, -s, 1.0 / 32767);
    EXPECT_NEAR(out.direction_body.z, s, 1.0 / 32767);
    EXPECT_EQ(out.sequence, 9);
    EXPECT_TRUE(out.valid);
  }
  {
    const EndcapContactsMsg in{.strut = 3,
                               .contact_lo = true,
                               .contact_hi = false,
                               .valid_lo = true,
                               .valid_hi = true,
                               .sequence = 77};
    EndcapContactsMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const MuscleSetpointMsg in{.strut = 5, .rest_length_m = {0.6f, 0.75f, 1.0999f, 1.1f}};
    MuscleSetpointMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (4 << 7) | 5);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out.strut, 5);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.rest_length_m[i], in.rest_length_m[i], 0.5e-4);
  }
  {
    const MuscleRestLengthMsg in{.strut = 0, .rest_length_m = {0.8f, 0.9f, 0.95f, 0.61f}};
    MuscleRestLengthMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (5 << 7) | 0);
    ASSERT_TRUE(decode(f, out));
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.rest_length_m[i], in.rest_length_m[i], 0.5e-4);
  }
  {
    const MuscleTensionMsg in{.strut = 1, .tension_N = {0.0f, 50.0f, 180.3f, 299.9f}};
    MuscleTensionMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (5 << 7) | 9);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out.strut, 1);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out.tension_N[i], in.tension_N[i], 0.05);
  }
  {
    const HeartbeatMsg in{
        .node = kNavigatorNode, .state = NodeState::kRunning, .sequence = 3, .uptime_s = 86400};
    HeartbeatMsg out;
    ASSERT_TRUE(encode(in, f));
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const CommandBeginMsg in{.session = 15, .command = 2, .targets = 0x3F, .robot_id = 0xFFFE};
    CommandBeginMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 15);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const CommandArgsMsg in{.session = 0, .pool_version = 0xFFFFFFFFu, .pool_crc32 = 0x89ABCDEFu};
    CommandArgsMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 16);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
  }
  {
    const CommandSignatureMsg in{.session = 10, .part = 9, .data = {1, 2, 3, 4, 5, 6, 0xFF}};
    CommandSignatureMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 42);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
    EXPECT_FALSE(encode(CommandSignatureMsg{.session = kUploadSessions}, f));
  }
  {
    const CommandReplyMsg in{.strut = 5,
                             .session = 10,
                             .command = 5,
                             .result = 4,
                             .detail = 1,
                             .challenge_tag = 0xFEDCBA98u};
    CommandReplyMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 69);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
    EXPECT_FALSE(encode(CommandReplyMsg{.strut = 6}, f));
  }
  {
    // The challenge's 48 bits end to end, the highest one included.
    const CommandNonceMsg in{.session = 15, .strut = 5, .challenge = 0xFFFF'FFFF'FFFEull};
    CommandNonceMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 63);
    EXPECT_EQ(f.dlc, 7);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
    EXPECT_FALSE(encode(CommandNonceMsg{.session = kUploadSessions}, f));
  }
  {
    const CommandChallengeMsg in{.strut = 5, .challenge = 0x8000'0000'0001ull, .robot_id = 0xFFFF};
    CommandChallengeMsg out;
    ASSERT_TRUE(encode(in, f));
    EXPECT_EQ(f.id, (9 << 7) | 77);
    ASSERT_TRUE(decode(f, out));
    EXPECT_EQ(out, in);
    EXPECT_FALSE(encode(CommandChallengeMsg{.strut = 6}, f));
  }
  EXPECT_FALSE(encode(StrutStatusMsg{.strut = 6}, f));
}

}  // namespace
}  // namespace sb::fw::proto
