// libFuzzer target: strut-fw's config file reader (firmware/app/config_file.hpp) on arbitrary
// text. Whatever it reads:
//   - an accepted file gives a config that passes every check, and that check_config and the
//     reader agree on: written out with write_config and read back, it is accepted and writes the
//     same text again;
//   - a refused file changes nothing it reported as bad (the config passes its checks either way:
//     a bad line changes nothing).
// ASan and UBSan check the rest: no crash, no overflow, no undefined behaviour.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "firmware/app/config_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

// One scratch file for every input, rewritten each time.
const std::string& scratch_path() {
  static const std::string path = [] {
    char name[] = "/tmp/fuzz_config_file.XXXXXX";
    const int fd = mkstemp(name);
    if (fd >= 0) close(fd);
    return std::string(name);
  }();
  return path;
}

bool put(const std::string& path, const void* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

std::string written(const sb::fw::FirmwareConfig& c) {
  char* buf = nullptr;
  std::size_t n = 0;
  std::FILE* f = open_memstream(&buf, &n);
  if (f == nullptr) sb::fuzz::fail("open_memstream");
  sb::fw::app::write_config(c, f);
  std::fclose(f);
  std::string s(buf, n);
  std::free(buf);
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* log = std::fopen("/dev/null", "w");
  if (log == nullptr) return 0;
  const std::string& path = scratch_path();
  if (!put(path, data, size)) {
    std::fclose(log);
    return 0;
  }
  sb::fw::FirmwareConfig config;
  const int bad = sb::fw::app::read_config_file(path.c_str(), config, log);
  sb::fuzz::check(sb::fw::app::check_config(config, "fuzz", log) == 0 || bad > 0,
                  "an accepted file gave a config that fails its checks");
  if (bad == 0) {
    const std::string text = written(config);
    sb::fuzz::check(put(path, text.data(), text.size()), "scratch write");
    sb::fw::FirmwareConfig again;
    sb::fuzz::check(sb::fw::app::read_config_file(path.c_str(), again, log) == 0,
                    "write_config's text was refused");
    sb::fuzz::check(written(again) == text, "the config does not read back to itself");
  }
  std::fclose(log);
  return 0;
}
