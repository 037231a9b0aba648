// Signed pools with the real Ed25519 (libsodium): key files (secret 0600, never overwritten),
// signing a pool file and verifying it exactly as a board does (fw::check_pool_record on the
// hal/linux verifier), what breaks a signature, key rotation, the `superball keys` / `superball
// pool` round trip, and what a verification costs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/control/pool_trust.hpp"
#include "hal/crc32.hpp"
#include "hal/linux/sodium_signature_verifier.hpp"
#include "policies/pool_file.hpp"
#include "policies/pool_signing.hpp"
#include "tests/hal/temp_dir.hpp"
#include "tests/unit/thread_cpu_clock.hpp"

namespace sb::policies {
namespace {

namespace fs = std::filesystem;

using sb::test::TempDir;

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

unsigned mode_of(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? (st.st_mode & 07777u) : 0u;
}

void reseal(std::vector<std::uint8_t>& bytes) {
  const std::uint32_t crc =
      sb::crc32(std::span<const std::uint8_t>(bytes).first(fw::kPoolCrcOffset));
  for (std::size_t i = 0; i < 4; ++i) {
    bytes[fw::kPoolCrcOffset + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
}

class Signing : public testing::Test {
 protected:
  void SetUp() override {
    robot = generate_key_pair(dir.file("robot"));
    other = generate_key_pair(dir.file("other"));
    trust.verifier = &verifier;
    trust.robot_key = robot.public_key;
    file = read_pool_file(SB_DEFAULT_POOL_FILE);
  }
  fw::PoolError board_check(const std::vector<std::uint8_t>& bytes) const {
    return fw::check_pool_record(bytes, fw::RestLengthLimits{}, trust);
  }

  TempDir dir;
  KeyPair robot, other;
  hal::SodiumSignatureVerifier verifier;
  fw::PoolTrust trust;
  PoolFile file;
};

TEST_F(Signing, KeyFilesAreOwnerOnlyAndNeverOverwritten) {
  EXPECT_EQ(mode_of(dir.file("robot") / kSecretKeyFileName), 0600u);
  EXPECT_EQ(mode_of(dir.file("robot") / kPublicKeyFileName), 0644u);
  const std::string before = read_text(dir.file("robot") / kSecretKeyFileName);
  EXPECT_THROW(generate_key_pair(dir.file("robot")), SigningError);
  EXPECT_EQ(read_text(dir.file("robot") / kSecretKeyFileName), before);
  const KeyPair back = read_key_pair(dir.file("robot"));
  EXPECT_EQ(back.public_key, robot.public_key);
  EXPECT_EQ(back.secret_key, robot.secret_key);
  EXPECT_EQ(key_id_hex(robot.public_key).size(), 16u);
  // A public key that is not the secret key's is refused, as is a file that is no key.
  fs::copy_file(dir.file("other") / kPublicKeyFileName, dir.file("robot") / kPublicKeyFileName,
                fs::copy_options::overwrite_existing);
  EXPECT_THROW(read_key_pair(dir.file("robot")), SigningError);
  std::ofstream(dir.file("junk.key")) << "superball-ed25519-public 1234\n";
  try {
    read_public_key(dir.file("junk.key"));
    ADD_FAILURE() << "a short key was read";
  } catch (const SigningError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.key: not a key file"), std::string::npos)
        << e.what();
  }
}

TEST_F(Signing, ASignedPoolPassesTheBoardsCheckAndSurvivesTheFile) {
  EXPECT_FALSE(file.signature);
  EXPECT_EQ(board_check(pool_record_bytes(file)), fw::PoolError::kUnsigned);
  sign_pool_file(file, robot);
  ASSERT_TRUE(file.signature);
  EXPECT_EQ(file.signature->key_id, fw::key_id_of(robot.public_key));
  EXPECT_TRUE(pool_file_signed_by(file, robot.public_key));
  EXPECT_FALSE(pool_file_signed_by(file, other.public_key));
  EXPECT_EQ(board_check(pool_record_bytes(file)), fw::PoolError::kOk);
  // Through the JSON text and back: the signature is a field of the file.
  const PoolFile back = parse_pool_file(format_pool_file(file), "mem");
  ASSERT_TRUE(back.signature);
  EXPECT_EQ(back.signature->ed25519, file.signature->ed25519);
  EXPECT_EQ(pool_record_bytes(back), pool_record_bytes(file));
  // Provenance is signed: a changed description or origin breaks it.
  PoolFile edited = back;
  edited.metadata.description += ".";
  EXPECT_EQ(board_check(pool_record_bytes(edited)), fw::PoolError::kBadSignature);
  edited = back;
  edited.metadata.origin.seed += 1;
  EXPECT_FALSE(pool_file_signed_by(edited, robot.public_key));
  // Another key's signature, and one flipped bit in a length (CRC resealed).
  PoolFile by_other = back;
  sign_pool_file(by_other, other);
  EXPECT_EQ(board_check(pool_record_bytes(by_other)), fw::PoolError::kUnknownSigner);
  std::vector<std::uint8_t> bytes = pool_record_bytes(back);
  bytes[fw::kPoolTargetsOffset + std::size_t{2} * 17] ^= 0x01;
  reseal(bytes);
  EXPECT_EQ(board_check(bytes), fw::PoolError::kBadSignature);
}

TEST_F(Signing, MalformedSignatureFieldsAreOneClearLine) {
  sign_pool_file(file, robot);
  std::string text = format_pool_file(file);
  const std::string id = key_id_hex(robot.public_key);
  const std::string bad = std::string(text).replace(text.find(id), 16, "0123");
  try {
    parse_pool_file(bad, "x.json");
    ADD_FAILURE() << "a short key id was read";
  } catch (const PoolFileError& e) {
    EXPECT_STREQ(e.what(), "x.json: signature.key_id must be 16 hex digits");
  }
}

TEST_F(Signing, ARotationRecordSignedByTheRobotKeyLetsTheSecondKeySign) {
  const std::vector<std::uint8_t> record = make_key_record(other.public_key, 1, robot);
  ASSERT_EQ(record.size(), fw::kKeyRecordBytes);
  PoolFile by_other = file;
  sign_pool_file(by_other, other);
  EXPECT_EQ(board_check(pool_record_bytes(by_other)), fw::PoolError::kUnknownSigner);
  fw::KeyRecord rotated;
  ASSERT_EQ(fw::check_key_record(record, trust, &rotated), fw::PoolError::kOk);
  trust.rotated = rotated;
  trust.has_rotated_key = true;
  EXPECT_EQ(board_check(pool_record_bytes(by_other)), fw::PoolError::kOk);
  // A record the second key signs for itself, or for a third key, is not taken.
  const KeyPair third = generate_key_pair(dir.file("third"));
  EXPECT_EQ(fw::check_key_record(make_key_record(third.public_key, 2, other), trust),
            fw::PoolError::kUnknownSigner);
  EXPECT_EQ(fw::check_key_record(record, trust), fw::PoolError::kStaleKey);
  EXPECT_THROW(make_key_record(other.public_key, 0, robot), SigningError);
}

// The figure for the results: one board-side check of a signed record, CRC and Ed25519, in the
// thread's CPU time (a busy machine stretches the wall clock, not this).
TEST_F(Signing, VerificationTakesWellUnderAMillisecond) {
  sign_pool_file(file, robot);
  const std::vector<std::uint8_t> bytes = pool_record_bytes(file);
  constexpr int kRounds = 500;
  int ok = 0;
  const double t0 = sb::test::thread_cpu_s();
  for (int i = 0; i < kRounds; ++i) ok += board_check(bytes) == fw::PoolError::kOk;
  const double us = (sb::test::thread_cpu_s() - t0) * 1e6 / kRounds;
  EXPECT_EQ(ok, kRounds);
  std::printf("check_pool_record (parse + CRC + Ed25519 verify): %.1f us per pool\n", us);
  RecordProperty("verify_us_per_pool", std::to_string(us));
  EXPECT_LT(us, 1000.0);
}

struct RunResult {
  int exit_code = -1;
  std::string out;
};

RunResult superball(const std::string& args, const TempDir& dir) {
  const fs::path out = dir.file("out.txt");
  const std::string cmd = "'" SB_SUPERBALL "' " + args + " >'" + out.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out)};
}

TEST(SigningCli, KeysGenerateSignVerifyRotateRoundTrip) {
  TempDir dir;
  const std::string k1 = dir.file("k1").string(), k2 = dir.file("k2").string();
  const std::string pool = dir.file("pool.json").string();
  fs::copy_file(SB_DEFAULT_POOL_FILE, pool);
  RunResult r = superball("keys generate " + k1, dir);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(key_id_hex(read_public_key(k1))), std::string::npos) << r.out;
  EXPECT_EQ(mode_of(dir.file("k1") / kSecretKeyFileName), 0600u);
  r = superball("keys generate " + k1, dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("refusing to overwrite"), std::string::npos) << r.out;
  ASSERT_EQ(superball("keys generate " + k2, dir).exit_code, 0);

  r = superball("pool verify " + pool + " --key " + k1, dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("refused: unsigned"), std::string::npos) << r.out;
  const std::string record = dir.file("pool.sbpl").string();
  r = superball("pool sign " + pool + " --key " + k1 + " --record " + record, dir);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(fs::file_size(record), fw::kPoolRecordBytes);
  r = superball("pool verify " + pool + " --key " + k1, dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(": ok: pool version"), std::string::npos) << r.out;
  r = superball("pool verify " + pool + " --key " + k2, dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("signed by an untrusted key"), std::string::npos) << r.out;
  // The binary record is what a board stores: it checks under k1 there too.
  std::vector<std::uint8_t> bytes(fw::kPoolRecordBytes);
  std::ifstream(record, std::ios::binary)
      .read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const hal::SodiumSignatureVerifier verifier;
  fw::PoolTrust trust{&verifier, read_public_key(k1)};
  EXPECT_EQ(fw::check_pool_record(bytes, fw::RestLengthLimits{}, trust), fw::PoolError::kOk);

  const std::string rotation = dir.file("k2.sbkr").string();
  r = superball("keys rotate --old " + k1 + " --new " + k2 + " --out " + rotation, dir);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string pool2 = dir.file("pool2.json").string();
  ASSERT_EQ(superball("pool sign " + pool + " --key " + k2 + " --out " + pool2, dir).exit_code, 0);
  EXPECT_NE(superball("pool verify " + pool2 + " --key " + k1, dir).exit_code, 0);
  r = superball("pool verify " + pool2 + " --key " + k1 + " --key-record " + rotation, dir);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  r = superball("keys rotate --old " + k1 + " --new " + k2 + " --out " + rotation, dir);
  EXPECT_NE(r.exit_code, 0) << "an existing record is not replaced without --replace";
}

}  // namespace
}  // namespace sb::policies
