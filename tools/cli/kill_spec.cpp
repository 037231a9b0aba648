#include "tools/cli/kill_spec.hpp"

#include <sstream>
#include <stdexcept>

#include "firmware/topology/geometry.hpp"

namespace sb::cli {

sim::BoardKill parse_kill_spec(const std::string& text) {
  const std::string form = "--kill '" + text + "' is not STRUT@T[-RESTART_T] with STRUT 0-" +
                           std::to_string(topo::kRods - 1) + " and T >= 0 in seconds";
  sim::BoardKill k;
  char at = 0;
  std::istringstream in(text);
  if (!(in >> k.strut >> at >> k.time_s) || at != '@' || k.strut < 0 || k.strut >= topo::kRods ||
      k.time_s < 0) {
    throw std::runtime_error(form);
  }
  if ((in >> std::ws).eof()) return k;
  char dash = 0;
  if (!(in >> dash) || dash != '-' || !(in >> k.restart_time_s) || !(in >> std::ws).eof()) {
    throw std::runtime_error(form);
  }
  if (k.restart_time_s <= k.time_s) {
    throw std::runtime_error("--kill '" + text + "': the restart time must come after the kill");
  }
  return k;
}

}  // namespace sb::cli
