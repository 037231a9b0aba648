#pragma once
// Signed commands for firmware tests: the frames a host sends, signed with the fake verifier's
// scheme (fake_verifier.hpp) by a given key.
#include <array>

#include "firmware/command/signed_command.hpp"
#include "tests/unit/fake_verifier.hpp"

namespace sb::fw::test {

inline std::array<hal::CanFrame, command::kCommandFrames> fake_signed_command(
    const command::SignedCommand& c, const hal::PublicKey& key) {
  const command::CommandRecord record = command::command_record(c);
  std::array<hal::CanFrame, command::kCommandFrames> frames{};
  command::encode_command_frames(c, fake_sign(record, key), frames);
  return frames;
}

}  // namespace sb::fw::test
