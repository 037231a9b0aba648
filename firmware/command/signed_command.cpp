#include "firmware/command/signed_command.hpp"

#include "firmware/protocol/messages.hpp"

namespace sb::fw::command {

bool encode_command_frames(const SignedCommand& c, const hal::Signature& signature,
                           std::array<hal::CanFrame, kCommandFrames>& out) {
  bool ok = proto::encode(proto::CommandBeginMsg{.session = c.session,
                                                 .command = static_cast<std::uint8_t>(c.command),
                                                 .targets = c.targets,
                                                 .counter = c.counter},
                          out[0]);
  ok = proto::encode(
           proto::CommandArgsMsg{
               .session = c.session, .pool_version = c.pool_version, .pool_crc32 = c.pool_crc32},
           out[1]) &&
       ok;
  for (int part = 0; part < kSignatureParts; ++part) {
    proto::CommandSignatureMsg m;
    m.session = c.session;
    m.part = static_cast<std::uint8_t>(part);
    const std::size_t offset =
        static_cast<std::size_t>(part) * static_cast<std::size_t>(proto::kSignaturePartBytes);
    for (std::size_t i = 0; i < m.data.size() && offset + i < signature.size(); ++i) {
      m.data[i] = signature[offset + i];
    }
    ok = proto::encode(m, out[static_cast<std::size_t>(2 + part)]) && ok;
  }
  return ok;
}

}  // namespace sb::fw::command
