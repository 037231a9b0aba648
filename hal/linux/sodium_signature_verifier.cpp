#include "hal/linux/sodium_signature_verifier.hpp"

#include <sodium.h>

namespace sb::hal {

static_assert(kPublicKeyBytes == crypto_sign_PUBLICKEYBYTES);
static_assert(kSignatureBytes == crypto_sign_BYTES);

SodiumSignatureVerifier::SodiumSignatureVerifier() : ok_(sodium_init() >= 0) {}

bool SodiumSignatureVerifier::verify(std::span<const std::uint8_t> message,
                                     const Signature& signature,
                                     const PublicKey& public_key) const {
  if (!ok_) return false;
  return crypto_sign_verify_detached(signature.data(), message.data(), message.size(),
                                     public_key.data()) == 0;
}

}  // namespace sb::hal
