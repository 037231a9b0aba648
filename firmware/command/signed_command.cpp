#include "firmware/command/signed_command.hpp"

#include "firmware/protocol/messages.hpp"

namespace sb::fw::command {

int encode_command_frames(const SignedCommand& c, const hal::Signature& signature,
                          CommandFrames& out) {
  int n = 0;
  bool ok = proto::encode(proto::CommandBeginMsg{.session = c.session,
                                                 .command = static_cast<std::uint8_t>(c.command),
                                                 .targets = c.targets,
                                                 .robot_id = c.robot_id},
                          out[n++]);
  ok = proto::encode(
           proto::CommandArgsMsg{
               .session = c.session, .pool_version = c.pool_version, .pool_crc32 = c.pool_crc32},
           out[n++]) &&
       ok;
  for (int s = 0; s < topo::kRods; ++s) {
    if ((c.targets & (1u << s)) == 0) continue;
    ok = proto::encode(proto::CommandNonceMsg{.session = c.session,
                                              .strut = static_cast<std::uint8_t>(s),
                                              .challenge = c.challenges[s] & kChallengeMask},
                       out[n++]) &&
         ok;
  }
  for (int part = 0; part < kSignatureParts; ++part) {
    proto::CommandSignatureMsg m;
    m.session = c.session;
    m.part = static_cast<std::uint8_t>(part);
    const std::size_t offset =
        static_cast<std::size_t>(part) * static_cast<std::size_t>(proto::kSignaturePartBytes);
    for (std::size_t i = 0; i < m.data.size() && offset + i < signature.size(); ++i) {
      m.data[i] = signature[offset + i];
    }
    ok = proto::encode(m, out[n++]) && ok;
  }
  return ok ? n : 0;
}

}  // namespace sb::fw::command
