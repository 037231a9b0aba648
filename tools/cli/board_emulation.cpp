#include "tools/cli/board_emulation.hpp"

#include <unistd.h>

#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace sb::cli {
namespace {

struct Emulator {
  const char* arch;
  const char* qemu;     // Debian qemu-user
  const char* sysroot;  // the cross libc, as the cross presets' CMAKE_CROSSCOMPILING_EMULATOR
  const char* option;   // the hil run option naming the image
};

constexpr Emulator kEmulators[] = {
    {"arm64", "qemu-aarch64", "/usr/aarch64-linux-gnu", "--strut-fw-arm64"},
    {"armhf", "qemu-arm", "/usr/arm-linux-gnueabihf", "--strut-fw-armhf"},
};

const Emulator* find_emulator(const std::string& arch) {
  for (const Emulator& e : kEmulators) {
    if (arch == e.arch) return &e;
  }
  return nullptr;
}

// spawn_process() runs a path, not a name: qemu is looked up on PATH here.
std::string find_on_path(const char* program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  throw std::runtime_error(std::string(program) +
                           " is not on PATH (Debian package qemu-user); --emulate needs it");
}

}  // namespace

BoardImages parse_emulate_spec(const std::string& text) {
  BoardImages images{};
  const auto bad = [&text](const std::string& why) {
    return std::runtime_error("--emulate '" + text + "': " + why +
                              " (STRUT=ARCH[,STRUT=ARCH...], ARCH arm64 or armhf)");
  };
  if (text.empty()) return images;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const std::size_t eq = item.find('=');
    if (eq != 1 || item[0] < '0' || item[0] >= '0' + topo::kRods) {
      throw bad("'" + item + "' does not start with a strut 0-" + std::to_string(topo::kRods - 1) +
                " and '='");
    }
    const std::string arch = item.substr(eq + 1);
    if (find_emulator(arch) == nullptr) throw bad("unknown architecture '" + arch + "'");
    std::string& slot = images[static_cast<std::size_t>(item[0] - '0')];
    if (!slot.empty()) throw bad("strut " + item.substr(0, 1) + " given twice");
    slot = arch;
  }
  if (text.back() == ',') throw bad("a trailing comma");
  return images;
}

std::array<std::vector<std::string>, topo::kRods> board_commands(const std::string& native,
                                                                 const BoardImages& images,
                                                                 const EmulatedImages& paths) {
  std::array<std::vector<std::string>, topo::kRods> commands;
  for (std::size_t s = 0; s < images.size(); ++s) {
    const Emulator* e = find_emulator(images[s]);
    if (e == nullptr) {
      commands[s] = {native};
      continue;
    }
    const std::string& image = images[s] == "arm64" ? paths.arm64 : paths.armhf;
    if (image.empty()) {
      throw std::runtime_error("--emulate runs strut " + std::to_string(s) + " as " + e->arch +
                               " but " + e->option + " PATH was not given");
    }
    if (access(image.c_str(), X_OK) != 0) {
      throw std::runtime_error(std::string(e->option) + " '" + image +
                               "' is not an executable file (build strut-fw in the " + e->arch +
                               " preset)");
    }
    // -L alone is not enough where the target's multiarch libc is installed too (libsodium-dev:
    // ARCH pulls it in): qemu maps a guest path into the sysroot only when the file exists there,
    // so ld.so came from the cross libc and libc.so.6 from /lib/<triplet>, two glibc builds whose
    // private ABI differs; pthread_create then spun (arm64) or crashed (armhf). The sysroot's /lib
    // first keeps ld.so and libc one build.
    commands[s] = {find_on_path(e->qemu), "-L", e->sysroot, "-E", "LD_LIBRARY_PATH=/lib", image};
  }
  return commands;
}

}  // namespace sb::cli
