#pragma once
// A stand-in for Ed25519 in firmware unit tests (the firmware itself never links a crypto
// library): the "signature" of a message under a key is sixteen CRC-32s of (key, index, message),
// so any flipped bit of message, key or signature fails, and a test can sign without a secret.
// Not cryptography; the libsodium backend has its own tests (tests/policies/test_pool_signing.cpp).
#include <array>
#include <cstdint>
#include <span>

#include "firmware/control/key_record.hpp"
#include "firmware/control/pool.hpp"
#include "hal/crc32.hpp"
#include "hal/signature_verifier.hpp"

namespace sb::fw::test {

inline hal::Signature fake_sign(std::span<const std::uint8_t> message, const hal::PublicKey& key) {
  hal::Signature sig{};
  for (std::uint8_t j = 0; j < 16; ++j) {
    std::uint32_t c = crc32_update(crc32_init(), key);
    c = crc32_update(c, std::span(&j, 1));
    c = crc32_final(crc32_update(c, message));
    for (int b = 0; b < 4; ++b) sig[4 * j + b] = static_cast<std::uint8_t>(c >> (8 * b));
  }
  return sig;
}

class FakeVerifier final : public hal::SignatureVerifier {
 public:
  // User-provided, so a test fixture may hold a `const FakeVerifier` member: clang 14 does not
  // count a polymorphic class as const-default-constructible otherwise (the fuzz preset builds
  // the unit tests with it).
  FakeVerifier() {}  // NOLINT(modernize-use-equals-default)
  bool verify(std::span<const std::uint8_t> message, const hal::Signature& signature,
              const hal::PublicKey& public_key) const override {
    ++calls;
    return fake_sign(message, public_key) == signature;
  }
  mutable int calls = 0;
};

inline hal::PublicKey fake_key(std::uint8_t seed) {
  hal::PublicKey k{};
  for (std::size_t i = 0; i < k.size(); ++i)
    k[i] = static_cast<std::uint8_t>(seed * 31 + i * 7 + 1);
  return k;
}

// The store record of `pool`, signed with the fake by `key`.
inline std::array<std::uint8_t, kPoolRecordBytes> fake_signed_record(const Pool& pool,
                                                                     const hal::PublicKey& key) {
  PoolRecord r;
  r.pool = pool;
  r.provenance.origin_kind = {'t', 'e', 's', 't'};
  r.provenance.digest.fill(0x5D);
  r.signature.key_id = key_id_of(key);
  std::array<std::uint8_t, kPoolRecordBytes> bytes{};
  serialize_pool(r, bytes);
  r.signature.ed25519 = fake_sign(std::span(bytes).first(kPoolSignedBytes), key);
  serialize_pool(r, bytes);
  return bytes;
}

// A key record introducing `next`, signed with the fake by `signer`.
inline std::array<std::uint8_t, kKeyRecordBytes> fake_key_record(const hal::PublicKey& next,
                                                                 std::uint32_t serial,
                                                                 const hal::PublicKey& signer) {
  KeyRecord r;
  r.serial = serial;
  r.key = next;
  r.signer = key_id_of(signer);
  std::array<std::uint8_t, kKeyRecordBytes> bytes{};
  serialize_key_record(r, bytes);
  r.signature = fake_sign(std::span(bytes).first(kKeyRecordSignedBytes), signer);
  serialize_key_record(r, bytes);
  return bytes;
}

}  // namespace sb::fw::test
