#pragma once
// The record a signed command's Ed25519 signature covers (board: command_server, host:
// tools/upload/command_client). Little-endian, 54 bytes, never sent as such: the board rebuilds
// it from command_begin, command_args and the command_nonce frames and checks the signature of
// command_signature against it. Each target's challenge binds the command to that board now
// (docs/ARCHITECTURE.md, "Signed commands"): a non-target's is 0.
//
//   offset  size  field
//        0     4  magic "SBCM" (0x4D434253): a command signature is never a pool's or a key's
//        4     1  format (2)
//        5     1  command (command_codes.hpp)
//        6     1  targets, bit r: strut r
//        7     1  session (the host's node id)
//        8     2  robot id (the boards' command.robot_id)
//       10     4  pool version (activate; else 0)
//       14     4  pool CRC-32 (activate; else 0)
//       18  6 x 6  challenge of strut 0..5, 48 bits each
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/command/command_codes.hpp"
#include "firmware/protocol/message_table.hpp"
#include "firmware/topology/geometry.hpp"
#include "hal/can_frame.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw::command {

inline constexpr std::uint32_t kCommandMagic = 0x4D434253u;  // "SBCM" read little-endian
inline constexpr std::uint8_t kCommandFormat = 2;
inline constexpr std::size_t kChallengeBytes = 6;
inline constexpr std::uint64_t kChallengeMask = (std::uint64_t{1} << (8 * kChallengeBytes)) - 1u;
inline constexpr std::size_t kChallengesAt = 18;
inline constexpr std::size_t kCommandRecordBytes = kChallengesAt + topo::kRods * kChallengeBytes;
// command_signature frames per command: the 64 signature bytes, 7 a frame.
inline constexpr int kSignatureParts = static_cast<int>(
    (hal::kSignatureBytes + proto::kSignaturePartBytes - 1) / proto::kSignaturePartBytes);

struct SignedCommand {
  Command command = Command::kNone;
  std::uint8_t targets = 0;
  std::uint8_t session = 0;
  std::uint16_t robot_id = 0;
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  std::array<std::uint64_t, topo::kRods> challenges{};  // 48 bits each; 0 for a non-target
  constexpr bool operator==(const SignedCommand&) const = default;
};

// The frames of one signed command at most: command_begin, command_args, a command_nonce per
// target, the signature parts.
inline constexpr int kMaxCommandFrames = 2 + topo::kRods + kSignatureParts;
using CommandFrames = std::array<hal::CanFrame, kMaxCommandFrames>;

using CommandRecord = std::array<std::uint8_t, kCommandRecordBytes>;

constexpr CommandRecord command_record(const SignedCommand& c) {
  CommandRecord r{};
  const auto put32 = [&r](std::size_t at, std::uint32_t v) {
    for (std::size_t i = 0; i < 4; ++i) r[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put32(0, kCommandMagic);
  r[4] = kCommandFormat;
  r[5] = static_cast<std::uint8_t>(c.command);
  r[6] = c.targets;
  r[7] = c.session;
  r[8] = static_cast<std::uint8_t>(c.robot_id);
  r[9] = static_cast<std::uint8_t>(c.robot_id >> 8);
  put32(10, c.pool_version);
  put32(14, c.pool_crc32);
  for (std::size_t s = 0; s < topo::kRods; ++s) {
    for (std::size_t i = 0; i < kChallengeBytes; ++i) {
      r[kChallengesAt + s * kChallengeBytes + i] =
          static_cast<std::uint8_t>(c.challenges[s] >> (8 * i));
    }
  }
  return r;
}

// Whether a command changes what a board does, so it must be signed and name a challenge.
constexpr bool is_signed(Command c) {
  return c == Command::kActivate || c == Command::kRollBack || c == Command::kBuiltin ||
         c == Command::kClearFaults;
}

// The frames the host sends for `c` signed with `signature`, in order, into `out`; returns how
// many (0 when the session or a target is out of range).
int encode_command_frames(const SignedCommand& c, const hal::Signature& signature,
                          CommandFrames& out);

}  // namespace sb::fw::command
