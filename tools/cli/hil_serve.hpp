#pragma once
// `superball hil serve`: the virtual robot alone on a bus, for boards started by someone else.
#include <string>

#include "tools/cli/hil_options.hpp"

namespace sb::cli {

struct HilServeArgs {
  HilOptions common;
  std::string trajectory_csv;
};

void run_hil_serve(const HilServeArgs& args);

}  // namespace sb::cli
