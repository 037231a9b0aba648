#pragma once
// `strut-fw --version`: which firmware, for which target, with which built-in pool.
#include <cstdio>

namespace sb::fw::app {

// Lines of "key: value", one fact each, so a script (or the flashing tool) can pick one out.
void write_version(std::FILE* out);

}  // namespace sb::fw::app
