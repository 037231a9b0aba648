// Checks the committed docs/superball.dbc against kMessages through a DBC reader that never looks
// at the table: every frame id, dlc, transmitter and cycle time, every signal's start bit, length,
// byte order, sign, scale and offset, and nothing extra.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/signal_codec.hpp"
#include "tools/protocol/dbc.hpp"

namespace sb::protocol {
namespace {

using fw::proto::kMessages;
using fw::proto::MessageDesc;

const std::string kDbcPath = std::string(SB_SOURCE_DIR) + "/docs/superball.dbc";

const Dbc& committed_dbc() {
  static const DbcParseResult r = load_dbc_file(kDbcPath);
  EXPECT_TRUE(r.dbc.has_value()) << r.error;
  static const Dbc empty{};
  return r.dbc ? *r.dbc : empty;
}

TEST(Dbc, CommittedFileParses) {
  const DbcParseResult r = load_dbc_file(kDbcPath);
  ASSERT_TRUE(r.dbc.has_value()) << r.error;
  const std::set<std::string> nodes(r.dbc->nodes.begin(), r.dbc->nodes.end());
  for (const char* n : {"strut0", "strut1", "strut2", "strut3", "strut4", "strut5", "navigator",
                        "virtual_robot", "host"}) {
    EXPECT_EQ(nodes.count(n), 1u) << n;
  }
}

TEST(Dbc, EveryTableFrameIsThereWithItsLayout) {
  const Dbc& dbc = committed_dbc();
  std::size_t frames = 0;
  for (const MessageDesc& m : kMessages) {
    for (int k = 0; k < m.node_count; ++k) {
      ++frames;
      const DbcMessage* bo = dbc.find(m.can_id(k));
      ASSERT_NE(bo, nullptr) << m.name << " instance " << k << " id " << m.can_id(k);
      EXPECT_FALSE(bo->extended);
      EXPECT_EQ(bo->dlc, m.dlc) << bo->name;
      EXPECT_EQ(bo->cycle_time_ms, m.period_ms) << bo->name;
      EXPECT_EQ(bo->signals.size(), static_cast<std::size_t>(m.signal_count())) << bo->name;
      if (m.node_count == 6) {
        EXPECT_NE(bo->name.find("STRUT" + std::to_string(k)), std::string::npos) << bo->name;
      }
      if (m.sender == fw::proto::Sender::kStrutBoard) {
        EXPECT_EQ(bo->transmitter, "strut" + std::to_string(k)) << bo->name;
      }
      for (int i = 0; i < m.signal_count(); ++i) {
        const fw::proto::SignalDesc& s = m.signals[i];
        const DbcSignal* sg = bo->find_signal(s.name);
        ASSERT_NE(sg, nullptr) << bo->name << "." << s.name;
        EXPECT_EQ(sg->start_bit, s.start_bit) << bo->name << "." << s.name;
        EXPECT_EQ(sg->bit_length, s.bit_length) << bo->name << "." << s.name;
        EXPECT_TRUE(sg->little_endian) << bo->name << "." << s.name;
        EXPECT_EQ(sg->is_signed, s.is_signed) << bo->name << "." << s.name;
        // Exact: the DBC carries the shortest text that reads back as the same double.
        EXPECT_EQ(sg->scale, s.scale) << bo->name << "." << s.name;
        EXPECT_EQ(sg->offset, s.offset) << bo->name << "." << s.name;
        EXPECT_EQ(sg->unit, s.unit) << bo->name << "." << s.name;
        EXPECT_EQ(sg->comment, s.comment) << bo->name << "." << s.name;
        const double lo = fw::proto::raw_to_physical(s, fw::proto::raw_min(s));
        const double hi = fw::proto::raw_to_physical(s, fw::proto::raw_max(s));
        EXPECT_NEAR(sg->minimum, lo, 1e-9 * (1 + std::abs(lo))) << bo->name << "." << s.name;
        EXPECT_NEAR(sg->maximum, hi, 1e-9 * (1 + std::abs(hi))) << bo->name << "." << s.name;
        EXPECT_FALSE(sg->receivers.empty()) << bo->name << "." << s.name;
      }
      EXPECT_EQ(bo->comment, m.comment) << bo->name;
    }
  }
  EXPECT_EQ(dbc.messages.size(), frames) << "the DBC has frames the table does not";
}

TEST(Dbc, SignalsFitTheirFrames) {
  for (const DbcMessage& m : committed_dbc().messages) {
    std::uint64_t used = 0;
    for (const DbcSignal& s : m.signals) {
      ASSERT_LE(s.start_bit + s.bit_length, 8 * m.dlc) << m.name << "." << s.name;
      const std::uint64_t mask = fw::proto::low_bits_mask(s.bit_length) << s.start_bit;
      EXPECT_EQ(used & mask, 0u) << m.name << "." << s.name << " overlaps";
      used |= mask;
    }
  }
}

TEST(Dbc, NamesEnumValues) {
  const DbcMessage* hb = committed_dbc().find("HEARTBEAT_NODE8");
  ASSERT_NE(hb, nullptr);
  EXPECT_EQ(hb->transmitter, "navigator");
  const DbcSignal* state = hb->find_signal("state");
  ASSERT_NE(state, nullptr);
  EXPECT_EQ(state->value_names.at(static_cast<int>(fw::proto::NodeState::kEstopped)), "estopped");
  const DbcMessage* estop =
      committed_dbc().find(fw::proto::make_can_id(fw::proto::MsgClass::kEstop, 0));
  ASSERT_NE(estop, nullptr);
  EXPECT_EQ(estop->extra_transmitters.size(), 9u) << "any node may send an e-stop";
}

TEST(DbcReader, RejectsMalformedInput) {
  EXPECT_FALSE(parse_dbc("").dbc.has_value());
  EXPECT_FALSE(parse_dbc("BO_ 2048 X: 8 a\n").dbc.has_value()) << "standard id too large";
  EXPECT_FALSE(parse_dbc(" SG_ a : 0|8@1+ (1,0) [0|1] \"\" x\n").dbc.has_value())
      << "signal without message";
  const DbcParseResult bad = parse_dbc("BO_ 1 X: 8 a\n SG_ a : 0|8@1+ (one,0) [0|1] \"\" x\n");
  ASSERT_FALSE(bad.dbc.has_value());
  EXPECT_NE(bad.error.find("line 2"), std::string::npos) << bad.error;
  EXPECT_FALSE(parse_dbc("BO_ 1 X: 8 a\nBO_ 1 Y: 8 a\n").dbc.has_value()) << "duplicate id";
}

TEST(DbcReader, ReadsMotorolaSignalsToo) {
  const DbcParseResult r = parse_dbc(
      "BO_ 256 M: 2 a\n SG_ be : 7|16@0+ (1,0) [0|65535] \"\" x\n SG_ s : 8|4@1- "
      "(0.5,1) [0|1] \"V\" x\n");
  ASSERT_TRUE(r.dbc.has_value()) << r.error;
  std::int64_t raw = 0;
  ASSERT_TRUE(extract_raw(r.dbc->messages[0].signals[0], {0x12, 0x34}, raw));
  EXPECT_EQ(raw, 0x1234);
  ASSERT_TRUE(extract_raw(r.dbc->messages[0].signals[1], {0x00, 0x0F}, raw));
  EXPECT_EQ(raw, -1);
  EXPECT_FALSE(extract_raw(r.dbc->messages[0].signals[0], {0x12}, raw)) << "beyond the data";
}

}  // namespace
}  // namespace sb::protocol
