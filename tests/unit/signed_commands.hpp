#pragma once
// Signed commands for firmware tests: the frames a host sends, signed with the fake verifier's
// scheme (fake_verifier.hpp) by a given key, and the challenge round before them.
#include <cstdint>
#include <vector>

#include "firmware/command/signed_command.hpp"
#include "firmware/config.hpp"
#include "firmware/protocol/messages.hpp"
#include "tests/unit/fake_verifier.hpp"

namespace sb::fw::test {

// CommandConfig's robot, the one a test board belongs to unless the test says otherwise.
inline constexpr auto kTestRobot = static_cast<std::uint16_t>(CommandConfig{}.robot_id);

inline std::vector<hal::CanFrame> fake_signed_command(const command::SignedCommand& c,
                                                      const hal::PublicKey& key) {
  const command::CommandRecord record = command::command_record(c);
  command::CommandFrames frames{};
  const int n = command::encode_command_frames(c, fake_sign(record, key), frames);
  return {frames.begin(), frames.begin() + n};
}

// The query that asks `targets` for their challenges.
inline hal::CanFrame challenge_query(std::uint8_t targets, int session = proto::kHostNode) {
  hal::CanFrame f;
  proto::encode(proto::CommandBeginMsg{.session = session,
                                       .command = static_cast<std::uint8_t>(
                                           command::Command::kQueryChallenge),
                                       .targets = targets},
                f);
  return f;
}

// The challenge `strut` last sent on `can` (a FakeCanPort), or 0.
template <class Port>
std::uint64_t sent_challenge(const Port& can, int strut) {
  const hal::CanFrame* f =
      can.last_sent(proto::message(proto::MsgId::kCommandChallenge).can_id(strut));
  proto::CommandChallengeMsg m;
  return f != nullptr && proto::decode(*f, m) ? m.challenge : 0;
}

// `c` for robot kTestRobot naming `challenge` for `strut`; its other targets, whose boards are
// not under test, get placeholders.
inline command::SignedCommand naming(command::SignedCommand c, int strut, std::uint64_t challenge) {
  c.robot_id = kTestRobot;
  for (int s = 0; s < topo::kRods; ++s) {
    if ((c.targets & (1u << s)) != 0) {
      c.challenges[static_cast<std::size_t>(s)] = 0xC0FFEE00u + static_cast<std::uint64_t>(s);
    }
  }
  c.challenges[static_cast<std::size_t>(strut)] = challenge;
  return c;
}

}  // namespace sb::fw::test
