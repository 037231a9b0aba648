#include "sim_hal/episode/trajectory_meta.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "sim_hal/terrain/terrain.hpp"

namespace sb::sim {
namespace {

nlohmann::json terrain_json(const SimConfig& config) {
  const Terrain terrain(config.terrain);
  nlohmann::json t;
  t["kind"] = terrain_kind_name(config.terrain.kind);
  if (terrain.kind() == TerrainKind::kIncline) {
    t["grade"] = config.terrain.grade;
    t["uphill_rad"] = config.terrain.incline_direction_rad;
  } else if (terrain.kind() == TerrainKind::kHills) {
    // Whole millimetres: the page draws the field, it does not collide with it.
    std::vector<long> heights_mm;
    heights_mm.reserve(terrain.heights().size());
    for (double h : terrain.heights()) heights_mm.push_back(std::lround(h * 1000.0));
    t["samples_per_side"] = terrain.samples_per_side();
    t["grid_m"] = terrain.grid_m();
    t["half_extent_m"] = terrain.half_extent_m();
    t["heights_mm"] = std::move(heights_mm);
  }
  return t;
}

}  // namespace

std::string trajectory_meta_path(const std::string& csv_path) {
  const std::string suffix = ".csv";
  const bool has_suffix =
      csv_path.size() > suffix.size() &&
      csv_path.compare(csv_path.size() - suffix.size(), suffix.size(), suffix) == 0;
  return (has_suffix ? csv_path.substr(0, csv_path.size() - suffix.size()) : csv_path) +
         ".meta.json";
}

void write_trajectory_meta(const std::string& csv_path, const SimConfig& config,
                           const std::vector<std::array<double, 2>>& targets_m,
                           double reach_radius_m, double release_time_s) {
  nlohmann::json j;
  j["format"] = "superball-trajectory-meta/1";
  j["targets_m"] = targets_m;
  j["reach_radius_m"] = reach_radius_m;
  j["release_time_s"] = release_time_s;
  j["terrain"] = terrain_json(config);
  j["config"] = nlohmann::json::parse(to_json_text(config));
  const std::string path = trajectory_meta_path(csv_path);
  std::ofstream out(path);
  out << j.dump() << '\n';
  if (!out) throw std::runtime_error(path + ": cannot write the trajectory's metadata");
}

}  // namespace sb::sim
