#pragma once
// The record a signed command's Ed25519 signature covers (board: command_server, host:
// tools/upload/command_client). Little-endian, 20 bytes, never sent as such: the board rebuilds
// it from command_begin and command_args and checks the signature of command_signature against
// it.
//
//   offset  size  field
//        0     4  magic "SBCM" (0x4D434253): a command signature is never a pool's or a key's
//        4     1  format (1)
//        5     1  command (command_codes.hpp)
//        6     1  targets, bit r: strut r
//        7     1  session (the host's node id)
//        8     4  counter: a board takes only one above every counter it accepted before
//       12     4  pool version (activate; else 0)
//       16     4  pool CRC-32 (activate; else 0)
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/command/command_codes.hpp"
#include "firmware/protocol/message_table.hpp"
#include "hal/can_frame.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw::command {

inline constexpr std::uint32_t kCommandMagic = 0x4D434253u;  // "SBCM" read little-endian
inline constexpr std::uint8_t kCommandFormat = 1;
inline constexpr std::size_t kCommandRecordBytes = 20;
// command_signature frames per command: the 64 signature bytes, 7 a frame.
inline constexpr int kSignatureParts = static_cast<int>(
    (hal::kSignatureBytes + proto::kSignaturePartBytes - 1) / proto::kSignaturePartBytes);

struct SignedCommand {
  Command command = Command::kNone;
  std::uint8_t targets = 0;
  std::uint8_t session = 0;
  std::uint32_t counter = 0;
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  constexpr bool operator==(const SignedCommand&) const = default;
};

// The frames of one signed command: command_begin, command_args, the signature parts.
inline constexpr int kCommandFrames = 2 + kSignatureParts;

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
  put32(8, c.counter);
  put32(12, c.pool_version);
  put32(16, c.pool_crc32);
  return r;
}

// Whether a command changes what a board does, so it must be signed and take a counter.
constexpr bool is_signed(Command c) {
  return c == Command::kActivate || c == Command::kRollBack || c == Command::kBuiltin ||
         c == Command::kClearFaults;
}

// The frames the host sends for `c` signed with `signature`, in order; false when the session is
// out of range.
bool encode_command_frames(const SignedCommand& c, const hal::Signature& signature,
                           std::array<hal::CanFrame, kCommandFrames>& out);

}  // namespace sb::fw::command
