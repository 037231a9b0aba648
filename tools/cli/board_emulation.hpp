#pragma once
// `hil run --emulate 0=arm64,3=armhf`: chosen boards run the cross-built board image under
// qemu-user instead of the host's strut-fw, so the very image that is flashed proves itself on
// the bus. One parser and one place that knows how each architecture is emulated.
#include <array>
#include <string>
#include <vector>

#include "firmware/topology/geometry.hpp"

namespace sb::cli {

// Per strut: "" (native), "arm64" or "armhf".
using BoardImages = std::array<std::string, topo::kRods>;

// STRUT=ARCH[,STRUT=ARCH...], each strut 0..kRods-1 at most once, ARCH arm64 or armhf; "" is no
// board emulated. Throws std::runtime_error (one line naming the text) otherwise.
BoardImages parse_emulate_spec(const std::string& text);

struct EmulatedImages {
  std::string arm64;  // strut-fw cross-built for aarch64-linux-gnu
  std::string armhf;  // strut-fw cross-built for arm-linux-gnueabihf
};

// The argv that starts strut `s`'s board: {native} or {qemu, -L, sysroot, -E, ..., image}. Throws
// one line when an emulated board's image was not given or is not an executable file.
std::array<std::vector<std::string>, topo::kRods> board_commands(const std::string& native,
                                                                 const BoardImages& images,
                                                                 const EmulatedImages& paths);

}  // namespace sb::cli
