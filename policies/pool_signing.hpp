#pragma once
// Signing pools and keys on the host (libsodium Ed25519). The boards only verify
// (firmware/control/pool_trust.hpp through hal::SignatureVerifier); making keys and signatures
// is this library's, used by `superball keys` / `superball pool sign`, the key-table generator
// and the tests.
//
// A key directory holds two one-line text files:
//   public.key  "superball-ed25519-public <64 hex digits>"   mode 0644
//   secret.key  "superball-ed25519-secret <128 hex digits>"  mode 0600 (libsodium's 64-byte
//                                                            secret key: seed, then public key)
// A key's id is the hex of its first 8 bytes (fw::key_id_of), as the records carry it.
//
// Host only: errors are exceptions with one line naming the file and the problem.
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/control/key_record.hpp"
#include "firmware/control/pool.hpp"
#include "hal/signature_verifier.hpp"
#include "policies/pool_file.hpp"

namespace sb::policies {

inline constexpr const char* kPublicKeyFileName = "public.key";
inline constexpr const char* kSecretKeyFileName = "secret.key";

class SigningError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using SecretKey = std::array<std::uint8_t, 64>;

struct KeyPair {
  hal::PublicKey public_key{};
  SecretKey secret_key{};
};

// A fresh key pair written into dir (created if missing). Refuses to replace either file, so a
// key is never lost by a mistyped command.
KeyPair generate_key_pair(const std::filesystem::path& dir);
// A public key from its file, or from a key directory's public.key.
hal::PublicKey read_public_key(const std::filesystem::path& file_or_dir);
// Both halves from a key directory; checks that they belong together.
KeyPair read_key_pair(const std::filesystem::path& dir);

std::string key_id_hex(const fw::KeyId& id);
std::string key_id_hex(const hal::PublicKey& key);

// SHA-256 of provenance_text(metadata).
std::array<std::uint8_t, fw::kPoolDigestBytes> provenance_digest(const PoolMetadata& metadata);

// The store record for the file: its pool, provenance and (if present) signature.
fw::PoolRecord pool_record(const PoolFile& file);
std::vector<std::uint8_t> pool_record_bytes(const PoolFile& file);

// Sets file.signature: the signature of the record's signed bytes under `key`.
void sign_pool_file(PoolFile& file, const KeyPair& key);

// The Ed25519 signature of any message (the signed commands' record, firmware/command).
hal::Signature sign_message(std::span<const std::uint8_t> message, const KeyPair& key);

// Whether file.signature is a valid signature by `key` (false when absent or by another key).
bool pool_file_signed_by(const PoolFile& file, const hal::PublicKey& key);

// A key-rotation record introducing `new_key`, signed by `signer` (the key boards compile in).
std::vector<std::uint8_t> make_key_record(const hal::PublicKey& new_key, std::uint32_t serial,
                                          const KeyPair& signer);

// Writes bytes to path through a temporary and a rename; refuses to replace an existing file
// unless `replace`.
void write_binary_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                       bool replace);

}  // namespace sb::policies
