#pragma once
// Ed25519 signature verification, the one piece of cryptography a board needs: it checks that a
// pool record (or a key-rotation record) was signed by a key it trusts. An interface, so that
// the firmware does not depend on a crypto library (hal/linux has the libsodium backend; unit
// tests use a fake).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace sb::hal {

inline constexpr std::size_t kPublicKeyBytes = 32;
inline constexpr std::size_t kSignatureBytes = 64;

using PublicKey = std::array<std::uint8_t, kPublicKeyBytes>;
using Signature = std::array<std::uint8_t, kSignatureBytes>;

class SignatureVerifier {
 public:
  virtual ~SignatureVerifier() = default;
  // True when `signature` is a valid signature of `message` under `public_key`. Does not
  // allocate; it may take a fraction of a millisecond, so it belongs in boot and upload, not in
  // the control step.
  virtual bool verify(std::span<const std::uint8_t> message, const Signature& signature,
                      const PublicKey& public_key) const = 0;
};

}  // namespace sb::hal
