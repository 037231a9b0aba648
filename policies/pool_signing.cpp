#include "policies/pool_signing.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace sb::policies {
namespace {

constexpr const char* kPublicTag = "superball-ed25519-public ";
constexpr const char* kSecretTag = "superball-ed25519-secret ";

[[noreturn]] void fail(const std::filesystem::path& where, const std::string& problem) {
  throw SigningError(where.string() + ": " + problem);
}

void init_sodium() {
  if (sodium_init() < 0) throw SigningError("libsodium: initialisation failed");
}

template <std::size_t N>
std::string hex(const std::array<std::uint8_t, N>& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : bytes) {
    out += kDigits[b >> 4];
    out += kDigits[b & 0xF];
  }
  return out;
}

// One line "<tag><2N hex digits>" with an optional newline.
template <std::size_t N>
std::array<std::uint8_t, N> read_key_file(const std::filesystem::path& path, const char* tag) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream text;
  text << f.rdbuf();
  std::string s = text.str();
  if (!s.empty() && s.back() == '\n') s.pop_back();
  const std::string prefix = tag;
  std::array<std::uint8_t, N> out{};
  bool ok = s.size() == prefix.size() + 2 * N && s.compare(0, prefix.size(), prefix) == 0;
  for (std::size_t i = 0; ok && i < N; ++i) {
    const char* at = s.data() + prefix.size() + 2 * i;
    const auto r = std::from_chars(at, at + 2, out[i], 16);
    ok = r.ec == std::errc{} && r.ptr == at + 2;
  }
  if (!ok)
    fail(path, "not a key file: expected \"" + prefix + "\" and " + std::to_string(2 * N) +
                   " hex digits");
  return out;
}

// Creates the file exclusively with `mode`, so an existing key is never overwritten.
void write_new_file(const std::filesystem::path& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) fail(path, "already exists; refusing to overwrite a key");
    fail(path, std::string("cannot create: ") + std::strerror(errno));
  }
  // The umask may have narrowed the mode; a secret key must be exactly owner-only.
  bool ok = ::fchmod(fd, mode) == 0;
  ok = ok && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    const int err = errno;
    std::filesystem::remove(path);
    fail(path, std::string("cannot write: ") + std::strerror(err));
  }
}

}  // namespace

KeyPair generate_key_pair(const std::filesystem::path& dir) {
  init_sodium();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail(dir, "cannot create: " + ec.message());
  const auto pub_path = dir / kPublicKeyFileName;
  const auto sec_path = dir / kSecretKeyFileName;
  // Both checked first, so a refusal leaves nothing half-made.
  for (const auto& p : {pub_path, sec_path}) {
    if (std::filesystem::exists(p)) fail(p, "already exists; refusing to overwrite a key");
  }
  KeyPair pair;
  crypto_sign_keypair(pair.public_key.data(), pair.secret_key.data());
  write_new_file(sec_path, kSecretTag + hex(pair.secret_key) + "\n", 0600);
  write_new_file(pub_path, kPublicTag + hex(pair.public_key) + "\n", 0644);
  return pair;
}

hal::PublicKey read_public_key(const std::filesystem::path& file_or_dir) {
  const auto path =
      std::filesystem::is_directory(file_or_dir) ? file_or_dir / kPublicKeyFileName : file_or_dir;
  return read_key_file<hal::kPublicKeyBytes>(path, kPublicTag);
}

KeyPair read_key_pair(const std::filesystem::path& dir) {
  init_sodium();
  KeyPair pair;
  pair.public_key = read_public_key(dir);
  const auto sec_path = dir / kSecretKeyFileName;
  pair.secret_key = read_key_file<std::tuple_size_v<SecretKey>>(sec_path, kSecretTag);
  hal::PublicKey derived{};
  crypto_sign_ed25519_sk_to_pk(derived.data(), pair.secret_key.data());
  if (derived != pair.public_key) fail(dir, "public.key does not belong to secret.key");
  return pair;
}

std::string key_id_hex(const fw::KeyId& id) {
  return hex(id);
}
std::string key_id_hex(const hal::PublicKey& key) {
  return hex(fw::key_id_of(key));
}

std::array<std::uint8_t, fw::kPoolDigestBytes> provenance_digest(const PoolMetadata& metadata) {
  init_sodium();
  const std::string text = provenance_text(metadata);
  std::array<std::uint8_t, fw::kPoolDigestBytes> digest{};
  static_assert(fw::kPoolDigestBytes == crypto_hash_sha256_BYTES);
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(text.data()),
                     text.size());
  return digest;
}

fw::PoolRecord pool_record(const PoolFile& file) {
  fw::PoolRecord r;
  r.pool = fw::make_pool(file.pool.version, file.pool.targets_m);
  const std::string& kind = file.metadata.origin.kind;
  // The kind is checked printable by the record parser; the full text is in the digest.
  for (std::size_t i = 0; i < r.provenance.origin_kind.size() && i < kind.size(); ++i) {
    const char c = kind[i];
    r.provenance.origin_kind[i] = (c >= 0x20 && c <= 0x7E) ? c : '?';
  }
  r.provenance.digest = provenance_digest(file.metadata);
  if (file.signature) {
    r.signature.key_id = file.signature->key_id;
    r.signature.ed25519 = file.signature->ed25519;
  }
  return r;
}

std::vector<std::uint8_t> pool_record_bytes(const PoolFile& file) {
  std::vector<std::uint8_t> bytes(fw::kPoolRecordBytes);
  fw::serialize_pool(pool_record(file), bytes);
  return bytes;
}

void sign_pool_file(PoolFile& file, const KeyPair& key) {
  init_sodium();
  PoolFileSignature sig;
  sig.key_id = fw::key_id_of(key.public_key);
  file.signature = sig;  // the key id is part of what is signed
  std::vector<std::uint8_t> bytes = pool_record_bytes(file);
  crypto_sign_detached(file.signature->ed25519.data(), nullptr, bytes.data(), fw::kPoolSignedBytes,
                       key.secret_key.data());
}

hal::Signature sign_message(std::span<const std::uint8_t> message, const KeyPair& key) {
  init_sodium();
  hal::Signature sig{};
  crypto_sign_detached(sig.data(), nullptr, message.data(), message.size(), key.secret_key.data());
  return sig;
}

bool pool_file_signed_by(const PoolFile& file, const hal::PublicKey& key) {
  init_sodium();
  if (!file.signature || file.signature->key_id != fw::key_id_of(key)) return false;
  const std::vector<std::uint8_t> bytes = pool_record_bytes(file);
  return crypto_sign_verify_detached(file.signature->ed25519.data(), bytes.data(),
                                     fw::kPoolSignedBytes, key.data()) == 0;
}

std::vector<std::uint8_t> make_key_record(const hal::PublicKey& new_key, std::uint32_t serial,
                                          const KeyPair& signer) {
  init_sodium();
  if (serial == 0) throw SigningError("key rotation: the serial must be 1 or more");
  fw::KeyRecord r;
  r.serial = serial;
  r.key = new_key;
  r.signer = fw::key_id_of(signer.public_key);
  std::vector<std::uint8_t> bytes(fw::kKeyRecordBytes);
  fw::serialize_key_record(r, bytes);
  crypto_sign_detached(r.signature.data(), nullptr, bytes.data(), fw::kKeyRecordSignedBytes,
                       signer.secret_key.data());
  fw::serialize_key_record(r, bytes);
  return bytes;
}

void write_binary_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                       bool replace) {
  if (!replace && std::filesystem::exists(path)) fail(path, "already exists (not replaced)");
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) fail(tmp, "cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail(path, "cannot replace: " + ec.message());
  }
}

}  // namespace sb::policies
