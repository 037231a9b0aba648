// Frames built by the firmware's typed encoders, written as candump -L lines, decoded through the
// committed DBC (not the C++ table): the values must come back, so a capture decoded by any DBC
// tool reads what the boards meant.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/protocol/messages.hpp"
#include "tools/protocol/candump_decoder.hpp"

namespace sb::protocol {
namespace {

namespace proto = fw::proto;

const CandumpDecoder& decoder() {
  static const CandumpDecoder d = [] {
    DbcParseResult r = load_dbc_file(std::string(SB_SOURCE_DIR) + "/docs/superball.dbc");
    EXPECT_TRUE(r.dbc.has_value()) << r.error;
    return CandumpDecoder(r.dbc ? std::move(*r.dbc) : Dbc{});
  }();
  return d;
}

std::string line_of(const hal::CanFrame& f, const char* ts = "1700000000.123456") {
  return format_candump_line(ts, "vcan0", f.id,
                             std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + f.dlc));
}

template <typename Msg>
DecodedFrame through_dbc(const Msg& m) {
  hal::CanFrame f;
  EXPECT_TRUE(proto::encode(m, f));
  DecodedFrame d = decoder().decode_line(line_of(f));
  EXPECT_NE(d.message, nullptr) << line_of(f);
  EXPECT_TRUE(d.problem.empty()) << d.problem;
  return d;
}

double value(const DecodedFrame& d, const char* name) {
  const DecodedSignal* s = d.find(name);
  EXPECT_NE(s, nullptr) << name;
  return s != nullptr ? s->value : NAN;
}

TEST(CandumpLine, ParsesTheCandumpLogFormat) {
  const CandumpParseResult r = parse_candump_line("(1700000000.123456) vcan0 081#0102030405060708");
  ASSERT_TRUE(r.frame.has_value()) << r.error;
  EXPECT_EQ(r.frame->timestamp, "1700000000.123456");
  EXPECT_EQ(r.frame->interface, "vcan0");
  EXPECT_EQ(r.frame->id, 0x081u);
  EXPECT_FALSE(r.frame->extended);
  EXPECT_EQ(r.frame->data, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(parse_candump_line("(1.0) can0 7FF#").frame.has_value()) << "empty payload";
  EXPECT_TRUE(parse_candump_line("(1.0) can0 123#R").frame->remote);
  EXPECT_TRUE(parse_candump_line("(1.0) can0 12345678#00").frame->extended);
  for (const char* bad :
       {"", "vcan0 081#01", "(1.0) vcan0 081", "(1.0) vcan0 81#01", "(1.0) vcan0 800#01",
        "(1.0) vcan0 081#0", "(1.0) vcan0 081#zz", "(1.0) vcan0 081#010203040506070809"}) {
    EXPECT_FALSE(parse_candump_line(bad).frame.has_value()) << bad;
  }
}

TEST(CandumpDecoder, StrutStatusRoundTrips) {
  const proto::StrutStatusMsg m{.strut = 4,
                                .contact_lo = true,
                                .contact_hi = false,
                                .contact_valid = true,
                                .sequence = 201,
                                .face = 17,
                                .flop_state = 33,
                                .pool_version = 0xBEEF,
                                .pool_crc8 = 0x5A,
                                .fault_word = 0x82};
  const DecodedFrame d = through_dbc(m);
  EXPECT_EQ(d.message->name, "STRUT_STATUS_STRUT4");
  EXPECT_EQ(value(d, "contact_lo"), 1);
  EXPECT_EQ(value(d, "contact_hi"), 0);
  EXPECT_EQ(value(d, "contact_valid"), 1);
  EXPECT_EQ(value(d, "sequence"), 201);
  EXPECT_EQ(value(d, "face"), 17);
  EXPECT_EQ(value(d, "flop_state"), 33);
  EXPECT_EQ(value(d, "pool_version"), 0xBEEF);
  EXPECT_EQ(value(d, "pool_crc8"), 0x5A);
  EXPECT_EQ(value(d, "fault_word"), 0x82);
  const DecodedFrame unknown = through_dbc(proto::StrutStatusMsg{.strut = 0});
  EXPECT_EQ(unknown.find("face")->value_name, "unknown");
}

TEST(CandumpDecoder, GoalKeepsItsSignedScaledComponents) {
  const proto::GoalMsg m{.direction_body = {0.6f, -0.8f, -1.0f}, .sequence = 9, .valid = true};
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(m, f));
  proto::GoalMsg firmware_view;
  ASSERT_TRUE(proto::decode(f, firmware_view));
  const DecodedFrame d = through_dbc(m);
  EXPECT_EQ(d.message->name, "GOAL");
  // The DBC's reading equals the firmware's own decoding of the same bytes.
  EXPECT_NEAR(value(d, "dir_x"), firmware_view.direction_body.x, 1e-6);
  EXPECT_NEAR(value(d, "dir_y"), firmware_view.direction_body.y, 1e-6);
  EXPECT_NEAR(value(d, "dir_z"), firmware_view.direction_body.z, 1e-6);
  EXPECT_NEAR(value(d, "dir_y"), -0.8, 1.0 / 32767);
  EXPECT_EQ(value(d, "valid"), 1);
  EXPECT_EQ(value(d, "sequence"), 9);
}

TEST(CandumpDecoder, MuscleFramesOfEveryStrut) {
  for (int r = 0; r < 6; ++r) {
    const auto fr = static_cast<float>(r);
    const std::array<float, 4> len{0.6f + 0.01f * fr, 0.75f, 0.9123f, 1.1f};
    const std::array<float, 4> ten{0.0f, 49.9f, 180.0f, 299.5f + fr};
    const DecodedFrame sp = through_dbc(proto::MuscleSetpointMsg{.strut = r, .rest_length_m = len});
    const DecodedFrame fb =
        through_dbc(proto::MuscleRestLengthMsg{.strut = r, .rest_length_m = len});
    const DecodedFrame tn = through_dbc(proto::MuscleTensionMsg{.strut = r, .tension_N = ten});
    EXPECT_EQ(sp.message->name, "MUSCLE_SETPOINT_STRUT" + std::to_string(r));
    EXPECT_EQ(fb.message->name, "MUSCLE_REST_LENGTH_STRUT" + std::to_string(r));
    EXPECT_EQ(tn.message->name, "MUSCLE_TENSION_STRUT" + std::to_string(r));
    for (int k = 0; k < 4; ++k) {
      const std::string rl = "rest_length_" + std::to_string(k);
      const std::string t = "tension_" + std::to_string(k);
      EXPECT_NEAR(value(sp, rl.c_str()), len[k], 0.5e-4) << r << " " << k;
      EXPECT_NEAR(value(fb, rl.c_str()), len[k], 0.5e-4) << r << " " << k;
      EXPECT_NEAR(value(tn, t.c_str()), ten[k], 0.05) << r << " " << k;
      EXPECT_EQ(sp.find(rl)->unit, "m");
      EXPECT_EQ(tn.find(t)->unit, "N");
    }
  }
}

TEST(CandumpDecoder, EventAndHousekeepingFrames) {
  const DecodedFrame e =
      through_dbc(proto::EstopMsg{.stop = true, .sequence = 3, .source_node = 10});
  EXPECT_EQ(value(e, "stop"), 1);
  EXPECT_EQ(value(e, "source_node"), 10);
  const DecodedFrame c = through_dbc(proto::EndcapContactsMsg{.strut = 2,
                                                              .contact_lo = false,
                                                              .contact_hi = true,
                                                              .valid_lo = true,
                                                              .valid_hi = false,
                                                              .sequence = 77});
  EXPECT_EQ(c.message->name, "ENDCAP_CONTACTS_STRUT2");
  EXPECT_EQ(value(c, "contact_hi"), 1);
  EXPECT_EQ(value(c, "valid_hi"), 0);
  EXPECT_EQ(value(c, "sequence"), 77);
  const DecodedFrame h = through_dbc(proto::HeartbeatMsg{.node = proto::kVirtualRobotNode,
                                                         .state = proto::NodeState::kHolding,
                                                         .sequence = 1,
                                                         .uptime_s = 16'000'000u,
                                                         .estop_source = 10});
  EXPECT_EQ(h.message->name, "HEARTBEAT_NODE9");
  EXPECT_EQ(value(h, "uptime"), 16'000'000.0);
  EXPECT_EQ(value(h, "estop_source"), 10.0);
  EXPECT_EQ(h.find("state")->value_name, "holding");
  const DecodedFrame cb = through_dbc(proto::CommandBeginMsg{
      .session = proto::kHostNode, .command = 5, .targets = 0x3F, .robot_id = 65'000});
  EXPECT_EQ(value(cb, "robot_id"), 65'000.0);
  EXPECT_EQ(cb.find("command")->value_name, "clear_faults");
  const DecodedFrame cr = through_dbc(proto::CommandReplyMsg{.strut = 2, .result = 4});
  EXPECT_EQ(cr.find("result")->value_name, "stale_challenge");
  const DecodedFrame ch = through_dbc(
      proto::CommandChallengeMsg{.strut = 1, .challenge = 0xFFFF'FFFF'FFFFull, .robot_id = 7});
  EXPECT_EQ(value(ch, "challenge"), 281'474'976'710'655.0);
  EXPECT_EQ(value(ch, "robot_id"), 7.0);
}

TEST(CandumpDecoder, SaysWhatItCannotDecode) {
  const DecodedFrame unknown = decoder().decode_line("(2.5) vcan0 7FF#00");
  EXPECT_EQ(unknown.message, nullptr);
  EXPECT_FALSE(unknown.problem.empty());
  hal::CanFrame f;
  ASSERT_TRUE(proto::encode(proto::StrutStatusMsg{.strut = 1, .face = 5}, f));
  f.dlc = 3;
  const DecodedFrame shorter = decoder().decode_line(line_of(f));
  ASSERT_NE(shorter.message, nullptr);
  EXPECT_EQ(shorter.problem, "short frame");
  EXPECT_EQ(value(shorter, "face"), 5) << "what fits is still decoded";
  EXPECT_EQ(shorter.find("fault_word"), nullptr);
  EXPECT_FALSE(decoder().decode_line("garbage").problem.empty());
}

TEST(CandumpDecoder, FormatsOneLinePerFrame) {
  const DecodedFrame d =
      through_dbc(proto::MuscleTensionMsg{.strut = 0, .tension_N = {1, 2, 3, 4}});
  const std::string text = format_decoded(d);
  EXPECT_EQ(text.find('\n'), std::string::npos);
  EXPECT_NE(text.find("MUSCLE_TENSION_STRUT0"), std::string::npos) << text;
  EXPECT_NE(text.find("tension_2=3 N"), std::string::npos) << text;
}

}  // namespace
}  // namespace sb::protocol
