#include "tools/cli/hil_status_line.hpp"

#include <cstdio>

namespace sb::cli {

std::string hil_status_text(const sim::hil::ServerSnapshot& s, double bus_load) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s t=%.1fs pos=(%.2f,%.2f) to target %.2fm face %d |",
                s.armed ? "" : "waiting for boards", s.run_time_s, s.com.x, s.com.y,
                s.distance_to_target_m, s.truth_face);
  std::string out = buf;
  for (int i = 0; i < static_cast<int>(s.struts.size()); ++i) {
    const sim::hil::StrutView& v = s.struts[static_cast<std::size_t>(i)];
    if (!v.alive) {
      std::snprintf(buf, sizeof buf, " %d:--", i);
    } else if (v.fault_word != 0) {
      std::snprintf(buf, sizeof buf, " %d:%d/%d!%02x", i, v.face, v.flop_state, v.fault_word);
    } else {
      std::snprintf(buf, sizeof buf, " %d:%d/%d", i, v.face, v.flop_state);
    }
    out += buf;
    // A recovering board: R and its kind's number, G when it gave up and holds.
    if (v.alive && v.recovery_gave_up) {
      out += 'G';
    } else if (v.alive && v.recovery != fw::RecoveryKind::kNone) {
      out += 'R';
      out += static_cast<char>('0' + static_cast<int>(v.recovery));
    }
  }
  std::snprintf(buf, sizeof buf, " | alive %d missed %llu load %.1f%%", s.alive,
                static_cast<unsigned long long>(s.missed_deadlines), 100.0 * bus_load);
  out += buf;
  return out;
}

}  // namespace sb::cli
