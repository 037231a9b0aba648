#include "tools/replay/markers.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "firmware/control/recovery_kind.hpp"
#include "firmware/topology/faces.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::replay {
namespace {

std::string fixed(double v, const char* format = "%.2f") {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Opens an interval when `on` turns true, closes it when it turns false or the run ends.
class IntervalTracker {
 public:
  IntervalTracker(std::string kind, std::vector<Marker>& out) : kind_(std::move(kind)), out_(out) {}
  void update(double t_s, bool on, const std::string& label) {
    if (on && !open_) {
      open_ = true;
      start_s_ = t_s;
      label_ = label;
    } else if (!on && open_) {
      close(t_s);
    }
  }
  void close(double t_s) {
    if (!open_) return;
    out_.push_back({start_s_, t_s, kind_, label_});
    open_ = false;
  }

 private:
  std::string kind_;
  std::vector<Marker>& out_;
  bool open_ = false;
  double start_s_ = 0.0;
  std::string label_;
};

void add_fault_markers(const nlohmann::json& meta, double t0_s, std::vector<Marker>& out) {
  if (!meta.is_object() || !meta.contains("config")) return;
  const nlohmann::json faults = meta["config"].value("faults", nlohmann::json::object());
  for (const auto& f : faults.value("impulses", nlohmann::json::array())) {
    const auto& j = f.at("impulse_Ns");
    const std::string label = "impulse (" + fixed(j.at(0).get<double>(), "%.0f") + ", " +
                              fixed(j.at(1).get<double>(), "%.0f") + ", " +
                              fixed(j.at(2).get<double>(), "%.0f") + ") N s";
    const double t = f.at("time_s").get<double>() - t0_s;
    out.push_back({t, t, "fault", label});
  }
  for (const char* key : {"stuck_motors", "broken_cables"}) {
    const std::string what = key == std::string("stuck_motors") ? "stuck motor" : "broken cable";
    for (const auto& f : faults.value(key, nlohmann::json::array())) {
      const double t = f.at("time_s").get<double>() - t0_s;
      out.push_back({t, t, "fault", what + " " + std::to_string(f.at("cable").get<int>())});
    }
  }
}

}  // namespace

double run_start_s(const RunTable& run, const nlohmann::json& meta) {
  if (meta.is_object() && meta.contains("release_time_s")) {
    return std::min(meta["release_time_s"].get<double>(), run.at(0, run.require("time_s")));
  }
  return run.at(0, run.require("time_s"));
}

std::vector<Marker> find_markers(const RunTable& run, const nlohmann::json& meta) {
  std::vector<Marker> out;
  const int time_col = run.require("time_s");
  const int face_col = run.column("face_down");
  const int contacts_col = run.column("contacts");
  const double t0 = run_start_s(run, meta);
  add_fault_markers(meta, t0, out);

  // Board columns, when the writer had boards.
  struct BoardCols {
    int alive, face, recovery, gave_up;
  };
  std::vector<BoardCols> boards;
  for (int b = 0; b < topo::kRods; ++b) {
    const int alive = run.column(column_name("b", b, "_alive"));
    if (alive < 0) break;
    boards.push_back({alive, run.require(column_name("b", b, "_face")),
                      run.require(column_name("b", b, "_recovery")),
                      run.require(column_name("b", b, "_gave_up"))});
  }
  IntervalTracker unknown("unknown", out);
  IntervalTracker recovery("recovery", out);
  std::vector<IntervalTracker> lost;
  for (std::size_t b = 0; b < boards.size(); ++b) lost.emplace_back("board", out);
  std::vector<bool> talked(boards.size(), false);  // a board is lost only once it has talked

  int last_rest_face = -1;
  double t = 0.0;
  for (std::size_t r = 0; r < run.rows(); ++r) {
    t = run.at(r, time_col) - t0;
    if (face_col >= 0 && contacts_col >= 0) {
      // The runners' flop rule: a change of the resting face, at rest exactly on its endcaps.
      const int face = static_cast<int>(run.at(r, face_col));
      const auto contacts = static_cast<unsigned>(run.at(r, contacts_col));
      if (face >= 0 && face < topo::kFaces && contacts == topo::face_node_mask(face)) {
        if (last_rest_face >= 0 && face != last_rest_face) {
          out.push_back({t, t, "flop",
                         "flop " + std::to_string(last_rest_face) + " -> " + std::to_string(face)});
        }
        last_rest_face = face;
      }
    }
    if (boards.empty()) continue;
    bool any_unknown = false;
    int kind = 0;
    bool gave_up = false;
    for (std::size_t b = 0; b < boards.size(); ++b) {
      const bool alive = run.at(r, boards[b].alive) != 0.0;
      talked[b] = talked[b] || alive;
      lost[b].update(t, !alive && talked[b], "board " + std::to_string(b) + " silent");
      if (!alive) continue;
      any_unknown = any_unknown || run.at(r, boards[b].face) < 0;
      const int k = static_cast<int>(run.at(r, boards[b].recovery));
      if (k != 0 && kind == 0) kind = k;
      gave_up = gave_up || run.at(r, boards[b].gave_up) != 0.0;
    }
    unknown.update(t, any_unknown, "some board names no face");
    const std::string name(fw::recovery_name(
        static_cast<fw::RecoveryKind>(kind > 0 && kind < fw::kRecoveryKinds ? kind : 0)));
    recovery.update(t, kind != 0, "recovery: " + name + (gave_up ? " (gave up)" : ""));
  }
  unknown.close(t);
  recovery.close(t);
  for (IntervalTracker& l : lost) l.close(t);
  return out;
}

}  // namespace sb::replay
