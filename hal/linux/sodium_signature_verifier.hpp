#pragma once
// hal::SignatureVerifier on libsodium's crypto_sign_verify_detached (Ed25519).
#include "hal/signature_verifier.hpp"

namespace sb::hal {

class SodiumSignatureVerifier final : public SignatureVerifier {
 public:
  // Initialises libsodium (idempotent and thread-safe); ok() is false if that failed, and every
  // verify() then refuses.
  SodiumSignatureVerifier();
  bool ok() const { return ok_; }
  bool verify(std::span<const std::uint8_t> message, const Signature& signature,
              const PublicKey& public_key) const override;

 private:
  bool ok_ = false;
};

}  // namespace sb::hal
