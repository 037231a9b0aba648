// libFuzzer target: the pool-file parser (policies/pool_file, JSON "superball-pool/1"). Any text
// either parses or is refused with a PoolFileError (one line); any other exception escaping is a
// finding. A file that parses is written back (format_pool_file) and parses to the same pool and
// metadata.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "policies/pool_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sb;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  policies::PoolFile file;
  try {
    file = policies::parse_pool_file(text, "fuzz");
  } catch (const policies::PoolFileError& e) {
    fuzz::check(std::strchr(e.what(), '\n') == nullptr, "an error of more than one line");
    return 0;
  }
  for (const auto& kind : file.pool.targets_m) {
    for (float t : kind) {
      fuzz::check(t >= static_cast<float>(hal::kMinRestLength_m) &&
                      t <= static_cast<float>(hal::kMaxRestLength_m),
                  "a target outside the drives' travel was taken");
    }
  }
  const std::string written = policies::format_pool_file(file);
  const policies::PoolFile back = policies::parse_pool_file(written, "fuzz-written");
  fuzz::check(
      back.pool.version == file.pool.version && back.pool.crc32 == file.pool.crc32 &&
          std::memcmp(&back.pool.targets_m, &file.pool.targets_m, sizeof file.pool.targets_m) == 0,
      "a written pool file reads back another pool");
  fuzz::check(back.metadata.description == file.metadata.description &&
                  back.metadata.origin.kind == file.metadata.origin.kind &&
                  back.metadata.origin.seed == file.metadata.origin.seed &&
                  back.signature.has_value() == file.signature.has_value(),
              "a written pool file reads back other metadata");
  return 0;
}
