#pragma once
// The pool file (JSON, format "superball-pool/1"; see policies/README.md): how a policy pool is
// committed, reviewed, handed from training to the table generator and to the upload tool.
//
// Host only: errors are exceptions, each with one line that names the file and the problem, so a
// build step or a CLI can print what() and stop.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "firmware/control/pool.hpp"

namespace sb::policies {

inline constexpr std::string_view kPoolFileFormat = "superball-pool/1";

// Where a pool came from. config_json and fitness_json hold JSON object text (any layout); they
// are kept as text so that this header does not tie its users to a JSON library.
struct PoolOrigin {
  std::string kind;     // "hand-written", "evolved", ...
  std::string command;  // the command that produced the pool, as a person would rerun it
  std::uint64_t seed = 0;
  std::string config_json = "{}";  // the training / simulation / heuristic configuration
  std::string fitness_json;        // empty: the file has no fitness
};

struct PoolMetadata {
  std::string description;
  PoolOrigin origin;
};

// The optional "signature" field: the Ed25519 signature of the pool's store record (version,
// targets, provenance; see policies/pool_signing.hpp) and the id of the key that made it.
struct PoolFileSignature {
  fw::KeyId key_id{};
  hal::Signature ed25519{};
};

struct PoolFile {
  fw::Pool pool;  // targets quantised to the firmware's 0.1 mm, crc32 = fw::pool_targets_crc32
  PoolMetadata metadata;
  std::optional<PoolFileSignature> signature;  // absent: unsigned (boards refuse to store it)
};

class PoolFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A pool's CRC-32 as the file's "crc32" field writes it: "0x2ebcf2b1".
std::string crc32_text(std::uint32_t crc32);

// Reads and validates a pool file; throws PoolFileError ("<path>: <problem>") on any defect.
PoolFile read_pool_file(const std::filesystem::path& path);
fw::Pool load_pool_file(const std::filesystem::path& path);

// The same validation on text already in memory; `source` names it in error messages.
PoolFile parse_pool_file(std::string_view json_text, std::string_view source);

// The file text for a pool: targets quantised as the firmware stores them, the CRC computed from
// them (pool.crc32 is not trusted). Throws PoolFileError when the pool or the metadata would not
// load back (target out of range, config_json not an object, ...).
std::string format_pool_file(const fw::Pool& pool, const PoolMetadata& metadata);
// The same, with the file's signature when it has one.
std::string format_pool_file(const PoolFile& file);

// The canonical text of description and origin (compact JSON, the file's key order) whose SHA-256
// is the provenance digest in the store record: edit any of it and the signature breaks.
std::string provenance_text(const PoolMetadata& metadata);

// Writes format_pool_file() to a temporary beside `path` and renames it over `path`, so a failure
// leaves the old file intact.
void save_pool_file(const std::filesystem::path& path, const fw::Pool& pool,
                    const PoolMetadata& metadata);

}  // namespace sb::policies
