#include "tools/replay/replay_data.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "firmware/control/recovery_kind.hpp"
#include "firmware/topology/edges.hpp"
#include "firmware/topology/geometry.hpp"
#include "tools/protocol/value_tables.hpp"
#include "tools/replay/markers.hpp"
#include "tools/replay/run_table.hpp"

namespace sb::replay {
namespace fs = std::filesystem;
namespace {

// Hills are drawn only this far around the path: a 100 m field is 40,000 samples.
constexpr double kTerrainMargin_m = 8.0;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = b0 << 16 | b1 << 8 | b2;
    out.push_back(kAlphabet[v >> 18 & 63]);
    out.push_back(kAlphabet[v >> 12 & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kAlphabet[v & 63] : '=');
  }
  return out;
}

// A small integer column (-128..255: faces, states, fault words) as one byte; the page reads it
// as int8 and masks the fault word back to 0..255.
std::uint8_t byte_of(double v) {
  return static_cast<std::uint8_t>(static_cast<int>(v) & 0xFF);
}

template <typename T>
void put(std::vector<std::uint8_t>& bytes, T v) {
  for (std::size_t k = 0; k < sizeof(T); ++k) {
    bytes.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * k)));
  }
}

nlohmann::json read_json(const std::string& path) {
  if (path.empty()) return nullptr;
  std::ifstream in(path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not JSON (" + e.what() + ")");
  }
}

// Node coordinates in whole millimetres, each row as the difference from the one before: int16
// when every step fits (it does unless rows are seconds apart), else int32.
nlohmann::json pack_nodes(const RunTable& run) {
  std::vector<int> cols;
  for (int n = 0; n < topo::kNodes; ++n) {
    for (const char* axis : {"x", "y", "z"}) {
      cols.push_back(run.require(column_name("n", n, std::string("_") + axis + "_m")));
    }
  }
  std::vector<std::int64_t> mm;
  mm.reserve(run.rows() * cols.size());
  for (std::size_t r = 0; r < run.rows(); ++r) {
    for (int c : cols) mm.push_back(std::llround(run.at(r, c) * 1000.0));
  }
  bool fits16 = true;
  for (std::size_t i = cols.size(); i < mm.size(); ++i) {
    const std::int64_t d = mm[i] - mm[i - cols.size()];
    fits16 = fits16 && d >= std::numeric_limits<std::int16_t>::min() &&
             d <= std::numeric_limits<std::int16_t>::max();
  }
  std::vector<std::uint8_t> first;
  std::vector<std::uint8_t> steps;
  for (std::size_t i = 0; i < cols.size(); ++i) put(first, static_cast<std::int32_t>(mm[i]));
  for (std::size_t i = cols.size(); i < mm.size(); ++i) {
    const std::int64_t d = mm[i] - mm[i - cols.size()];
    if (fits16) {
      put(steps, static_cast<std::int16_t>(d));
    } else {
      put(steps, static_cast<std::int32_t>(d));
    }
  }
  return {{"first_mm_i32", base64(first)},
          {"steps_mm", base64(steps)},
          {"step_type", fits16 ? "i16" : "i32"}};
}

nlohmann::json pack_terrain(const nlohmann::json& meta, const RunTable& run) {
  if (!meta.is_object() || !meta.contains("terrain")) return {{"kind", "flat"}};
  nlohmann::json t = meta["terrain"];
  if (t.value("kind", "flat") != "hills") return t;
  // Crop the field to the path's box and the targets, plus a margin.
  const int xc = run.require("com_x_m");
  const int yc = run.require("com_y_m");
  double x0 = run.at(0, xc), x1 = x0, y0 = run.at(0, yc), y1 = y0;
  for (std::size_t r = 0; r < run.rows(); ++r) {
    x0 = std::min(x0, run.at(r, xc));
    x1 = std::max(x1, run.at(r, xc));
    y0 = std::min(y0, run.at(r, yc));
    y1 = std::max(y1, run.at(r, yc));
  }
  for (const auto& target : meta.value("targets_m", nlohmann::json::array())) {
    x0 = std::min(x0, target.at(0).get<double>());
    x1 = std::max(x1, target.at(0).get<double>());
    y0 = std::min(y0, target.at(1).get<double>());
    y1 = std::max(y1, target.at(1).get<double>());
  }
  const int n = t.at("samples_per_side").get<int>();
  const double grid = t.at("grid_m").get<double>();
  const double half = t.at("half_extent_m").get<double>();
  const auto index = [&](double v) {
    return std::clamp(static_cast<int>(std::floor((v + half) / grid)), 0, n - 1);
  };
  const int i0 = index(x0 - kTerrainMargin_m), i1 = index(x1 + kTerrainMargin_m);
  const int j0 = index(y0 - kTerrainMargin_m), j1 = index(y1 + kTerrainMargin_m);
  const auto& all = t.at("heights_mm");
  std::vector<long> heights;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) heights.push_back(all.at(j * n + i).get<long>());
  }
  return {{"kind", "hills"},           {"grid_m", grid},    {"x0_m", -half + i0 * grid},
          {"y0_m", -half + j0 * grid}, {"nx", i1 - i0 + 1}, {"ny", j1 - j0 + 1},
          {"heights_mm", heights}};
}

std::string outcome_of(const nlohmann::json& summary) {
  if (!summary.is_object()) return "";
  if (summary.contains("outcome_detail")) return summary["outcome_detail"].get<std::string>();
  if (summary.contains("outcome")) return summary["outcome"].get<std::string>();
  return "";
}

}  // namespace

RunFiles find_run_files(const std::string& run_dir_or_csv) {
  RunFiles f;
  const fs::path p(run_dir_or_csv);
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    f.csv = (p / "trajectory.csv").string();
    f.title = fs::absolute(p).filename().string();
  } else {
    f.csv = p.string();
    f.title = p.stem().string();
  }
  if (!fs::is_regular_file(f.csv, ec)) {
    throw std::runtime_error(
        f.csv + ": no trajectory (write one with run --trajectory or hil run --log-dir)");
  }
  std::string meta = f.csv;
  if (meta.size() > 4 && meta.ends_with(".csv")) meta.resize(meta.size() - 4);
  meta += ".meta.json";
  if (fs::is_regular_file(meta, ec)) f.meta = meta;
  const fs::path summary = fs::path(f.csv).parent_path() / "summary.json";
  if (fs::is_regular_file(summary, ec)) f.summary = summary.string();
  return f;
}

nlohmann::json build_replay_data(const RunFiles& files) {
  const RunTable run = RunTable::load(files.csv);
  const nlohmann::json meta = read_json(files.meta);
  const nlohmann::json summary = read_json(files.summary);

  nlohmann::json d;
  d["format"] = 1;
  d["title"] = files.title;
  d["rows"] = run.rows();
  const int time_col = run.require("time_s");
  const double t0 = run_start_s(run, meta);
  d["t0_s"] = t0;
  std::vector<std::uint8_t> times;
  for (std::size_t r = 0; r < run.rows(); ++r) {
    put(times, static_cast<std::int32_t>(std::lround((run.at(r, time_col) - t0) * 1000.0)));
  }
  d["time_ms_i32"] = base64(times);
  d["nodes"] = pack_nodes(run);

  // Tensions in 0.1 N (uint16, to 6553.5 N); contacts and the true face as written.
  std::vector<std::uint8_t> tension;
  std::vector<std::uint8_t> contacts;
  std::vector<std::uint8_t> face;
  std::vector<int> tension_cols;
  tension_cols.reserve(topo::kCables);
  for (int c = 0; c < topo::kCables; ++c) {
    tension_cols.push_back(run.require(column_name("tension", c, "_N")));
  }
  const int contacts_col = run.require("contacts");
  const int face_col = run.require("face_down");
  for (std::size_t r = 0; r < run.rows(); ++r) {
    for (int c : tension_cols) {
      const double v = std::clamp(run.at(r, c) * 10.0, 0.0, 65535.0);
      put(tension, static_cast<std::uint16_t>(std::lround(v)));
    }
    put(contacts, static_cast<std::uint16_t>(run.at(r, contacts_col)));
    face.push_back(byte_of(run.at(r, face_col)));
  }
  d["tension_dN_u16"] = base64(tension);
  d["contacts_u16"] = base64(contacts);
  d["face_i8"] = base64(face);

  // Per row and board: alive, face, flop state (-1 unknown), fault word, recovery kind, gave up.
  if (run.column("b0_alive") >= 0) {
    std::vector<std::uint8_t> boards;
    std::vector<int> cols;
    for (int b = 0; b < topo::kRods; ++b) {
      for (const char* f : {"alive", "face", "state", "fault", "recovery", "gave_up"}) {
        cols.push_back(run.require(column_name("b", b, std::string("_") + f)));
      }
    }
    for (std::size_t r = 0; r < run.rows(); ++r) {
      for (int c : cols) boards.push_back(byte_of(run.at(r, c)));
    }
    d["boards_i8"] = base64(boards);
  }

  nlohmann::json cables = nlohmann::json::array();
  for (const topo::Edge& e : topo::kCableEdges) cables.push_back({e.a, e.b});
  d["cables"] = cables;
  nlohmann::json fault_names = nlohmann::json::array();
  for (const protocol::FaultBitName& f : protocol::fault_bits()) {
    fault_names.push_back({{"mask", f.mask}, {"name", f.name}, {"inhibiting", f.inhibiting}});
  }
  d["fault_bits"] = fault_names;
  nlohmann::json recovery_names = nlohmann::json::array();
  for (int k = 0; k < fw::kRecoveryKinds; ++k) {
    recovery_names.push_back(std::string(fw::recovery_name(static_cast<fw::RecoveryKind>(k))));
  }
  d["recovery_names"] = recovery_names;

  const nlohmann::json config =
      meta.is_object() ? meta.value("config", nlohmann::json::object()) : nlohmann::json::object();
  d["rod_radius_m"] = config.value("rod", nlohmann::json::object()).value("radius_m", 0.031);
  d["stall_tension_N"] =
      config.value("motor", nlohmann::json::object()).value("stall_tension_N", 300.0);
  d["targets_m"] =
      meta.is_object() ? meta.value("targets_m", nlohmann::json::array()) : nlohmann::json::array();
  d["reach_radius_m"] = meta.is_object() ? meta.value("reach_radius_m", 1.0) : 1.0;
  d["terrain"] = pack_terrain(meta, run);
  // Broken cables are not drawn from their break on: [cable, seconds on the page's clock].
  nlohmann::json broken = nlohmann::json::array();
  for (const auto& f : config.value("faults", nlohmann::json::object())
                           .value("broken_cables", nlohmann::json::array())) {
    broken.push_back({f.at("cable").get<int>(), f.at("time_s").get<double>() - t0});
  }
  d["broken_cables"] = broken;
  d["outcome"] = outcome_of(summary);

  nlohmann::json markers = nlohmann::json::array();
  for (const Marker& m : find_markers(run, meta)) {
    markers.push_back(
        {{"start_s", m.start_s}, {"end_s", m.end_s}, {"kind", m.kind}, {"label", m.label}});
  }
  d["markers"] = markers;
  return d;
}

}  // namespace sb::replay
