// libFuzzer target: the store's two record parsers (firmware/control): a pool record
// (parse_pool_record, and check_pool_record with signatures) and a key record (parse_key_record,
// check_key_record). The first byte picks the parser and whether the record's CRC is made right
// first, so the fuzzer gets past the CRC to the fields behind it. Properties: no crash or
// undefined behaviour; a record that parses serialises to a record that parses to the same
// content; nothing is trusted that was not signed by a trusted key; every target taken lies
// within the limits.
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "firmware/control/key_record.hpp"
#include "firmware/control/pool.hpp"
#include "firmware/control/pool_trust.hpp"
#include "hal/crc32.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/unit/fake_verifier.hpp"

namespace {

using namespace sb;
using fuzz::check;

void put_crc(std::vector<std::uint8_t>& b, std::size_t crc_offset) {
  if (b.size() < crc_offset + 4) return;
  const std::uint32_t c = sb::crc32(std::span<const std::uint8_t>(b.data(), crc_offset));
  for (int i = 0; i < 4; ++i) b[crc_offset + i] = static_cast<std::uint8_t>(c >> (8 * i));
}

bool same_pool(const fw::Pool& a, const fw::Pool& b) {
  return a.version == b.version && a.crc32 == b.crc32 &&
         std::memcmp(&a.targets_m, &b.targets_m, sizeof a.targets_m) == 0;
}

void pool_record(std::vector<std::uint8_t>& bytes, const fw::RestLengthLimits& limits,
                 const fw::PoolTrust& trust) {
  fw::PoolRecord r;
  const fw::PoolError e = fw::parse_pool_record(bytes, limits, r);
  fw::PoolRecord checked;
  const fw::PoolError trusted = fw::check_pool_record(bytes, limits, trust, &checked);
  check(trusted != fw::PoolError::kOk || e == fw::PoolError::kOk,
        "a record that does not parse (or is unsigned) was trusted");
  if (trusted == fw::PoolError::kOk) check(same_pool(checked.pool, r.pool), "two parses differ");
  // A format-1 record is kUnsigned unparsed (pool.hpp's parse_pool): content only when
  // parse_pool takes it too.
  fw::Pool content;
  const fw::PoolError as_pool = fw::parse_pool(bytes, limits, content);
  check((as_pool == fw::PoolError::kOk) ==
            (e == fw::PoolError::kOk || (e == fw::PoolError::kUnsigned && bytes.size() >= 6 &&
                                         bytes[4] == fw::kPoolFormatVersion && bytes[5] == 0)),
        "parse_pool and parse_pool_record disagree on a record's content");
  if (as_pool != fw::PoolError::kOk) return;
  check(same_pool(content, r.pool), "parse_pool and parse_pool_record give other pools");
  for (const auto& kind : r.pool.targets_m) {
    for (float t : kind) check(t >= limits.min_m && t <= limits.max_m, "a target out of range");
  }
  std::vector<std::uint8_t> again(fw::kPoolRecordBytes);
  check(fw::serialize_pool(r, again) == fw::kPoolRecordBytes, "a parsed record does not serialise");
  fw::PoolRecord r2;
  check(fw::parse_pool_record(again, limits, r2) == e, "a re-serialised record parses otherwise");
  check(same_pool(r.pool, r2.pool) && r.signature.key_id == r2.signature.key_id &&
            r.signature.ed25519 == r2.signature.ed25519 &&
            r.provenance.digest == r2.provenance.digest &&
            r.provenance.origin_kind == r2.provenance.origin_kind,
        "a record does not round-trip");
}

void key_record(std::vector<std::uint8_t>& bytes, const fw::PoolTrust& trust) {
  fw::KeyRecord k;
  const fw::PoolError e = fw::parse_key_record(bytes, k);
  fw::KeyRecord checked;
  const fw::PoolError trusted = fw::check_key_record(bytes, trust, &checked);
  check(trusted != fw::PoolError::kOk || e == fw::PoolError::kOk,
        "a key record that does not parse was trusted");
  if (trusted == fw::PoolError::kOk) {
    check(checked.signer == fw::key_id_of(trust.robot_key), "a key not signed by the robot key");
  }
  if (e != fw::PoolError::kOk) return;
  std::vector<std::uint8_t> again(fw::kKeyRecordBytes);
  check(fw::serialize_key_record(k, again) == fw::kKeyRecordBytes,
        "a key record does not serialise");
  fw::KeyRecord k2;
  check(fw::parse_key_record(again, k2) == fw::PoolError::kOk && k2.serial == k.serial &&
            k2.key == k.key && k2.signer == k.signer && k2.signature == k.signature,
        "a key record does not round-trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  static const fw::test::FakeVerifier verifier;
  fw::PoolTrust trust;
  trust.verifier = &verifier;
  trust.robot_key = fw::test::fake_key(1);
  const fw::RestLengthLimits limits =
      (mode & 4u) != 0 ? fw::RestLengthLimits{0.7f, 1.0f} : fw::RestLengthLimits{};
  if ((mode & 1u) == 0) {
    if ((mode & 2u) != 0) put_crc(bytes, fw::kPoolCrcOffset);
    pool_record(bytes, limits, trust);
  } else {
    if ((mode & 2u) != 0) put_crc(bytes, fw::kKeyRecordCrcOffset);
    key_record(bytes, trust);
  }
  return 0;
}
