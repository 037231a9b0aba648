// superball pool sign | verify: signed policy pools. The signature lives in the pool file's
// "signature" field (policies/README.md); --record also writes the binary store record (.sbpl)
// a board keeps. verify runs the board's own checks (fw::check_pool_record on the libsodium
// verifier), so "ok" here means a board with that key accepts the pool.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/control/pool_trust.hpp"
#include "hal/linux/sodium_signature_verifier.hpp"
#include "policies/pool_file.hpp"
#include "policies/pool_signing.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/pool_acceptance.hpp"

namespace sb::cli {
namespace {

struct SignArgs {
  std::string pool;
  std::string key_dir;
  std::string out;  // empty: the pool file itself
  std::string record;
};

struct VerifyArgs {
  std::string pool;
  std::string key;
  std::string key_record;  // optional: the board's second key
};

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(path + ": cannot open");
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[512];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) {
    bytes.insert(bytes.end(), buf, buf + n);
    if (bytes.size() > hal::kKeyRecordMaxBytes) break;
  }
  std::fclose(f);
  return bytes;
}

void run_sign(const SignArgs& a) {
  policies::PoolFile file = policies::read_pool_file(a.pool);
  const policies::KeyPair key = policies::read_key_pair(a.key_dir);
  policies::sign_pool_file(file, key);
  const std::string text = policies::format_pool_file(file);
  const std::string out = a.out.empty() ? a.pool : a.out;
  policies::write_binary_file(out, std::vector<std::uint8_t>(text.begin(), text.end()),
                              /*replace=*/true);
  std::printf("%s: pool version %u, crc32 0x%08x, signed by %s\n", out.c_str(), file.pool.version,
              file.pool.crc32, policies::key_id_hex(key.public_key).c_str());
  if (!a.record.empty()) {
    policies::write_binary_file(a.record, policies::pool_record_bytes(file), /*replace=*/true);
    std::printf("%s: store record, %zu bytes\n", a.record.c_str(), fw::kPoolRecordBytes);
  }
}

void run_verify(const VerifyArgs& a) {
  const policies::PoolFile file = policies::read_pool_file(a.pool);
  const hal::SodiumSignatureVerifier verifier;
  fw::PoolTrust trust;
  trust.verifier = &verifier;
  trust.robot_key = policies::read_public_key(a.key);
  if (!a.key_record.empty()) {
    const std::vector<std::uint8_t> record = read_bytes(a.key_record);
    fw::KeyRecord rotated;
    const fw::PoolError e = fw::check_key_record(record, trust, &rotated);
    if (e != fw::PoolError::kOk) {
      throw std::runtime_error(a.key_record + ": key record refused: " + fw::to_string(e));
    }
    trust.rotated = rotated;
    trust.has_rotated_key = true;
  }
  record_a_board_accepts(file, trust, a.pool + ": refused");
  std::printf("%s: ok: pool version %u, crc32 0x%08x, signed by %s\n", a.pool.c_str(),
              file.pool.version, file.pool.crc32,
              policies::key_id_hex(file.signature->key_id).c_str());
}

}  // namespace

void register_pool_command(CLI::App& app) {
  CLI::App* pool = app.add_subcommand("pool", "policy pool files: signing and checking");
  pool->require_subcommand(1);

  auto sign = std::make_shared<SignArgs>();
  CLI::App* s = pool->add_subcommand("sign", "sign a pool file with a key (adds \"signature\")");
  s->add_option("POOL", sign->pool, "pool file (JSON)")->required()->check(CLI::ExistingFile);
  s->add_option("--key", sign->key_dir, "key directory (superball keys generate)")->required();
  s->add_option("--out", sign->out, "write the signed pool here (default: replace POOL)");
  s->add_option("--record", sign->record, "also write the binary store record (.sbpl)");
  s->callback([sign] { run_sign(*sign); });

  auto verify = std::make_shared<VerifyArgs>();
  CLI::App* v = pool->add_subcommand("verify", "check a pool as a board trusting KEY would");
  v->add_option("POOL", verify->pool, "pool file (JSON)")->required()->check(CLI::ExistingFile);
  v->add_option("--key", verify->key, "the robot public key (file or key directory)")->required();
  v->add_option("--key-record", verify->key_record, "the board's key record (second key)");
  v->callback([verify] { run_verify(*verify); });
}

}  // namespace sb::cli
