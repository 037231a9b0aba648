// SimConfig <-> JSON, and the CLI's "dotted.key=value" overrides.
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {
namespace {

// Ordered, so that saved files list the keys in the order of the struct.
using json = nlohmann::ordered_json;

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Reads the fields of one JSON object, remembering which keys it consumed so that whatever is
// left over can be reported as unknown, by its full dotted name.
class ObjectReader {
 public:
  ObjectReader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) {
      throw ConfigError((path_.empty() ? std::string("config") : path_) + ": expected an object");
    }
  }

  void number(const char* key, double& out) {
    if (const json* v = take(key)) {
      if (!v->is_number()) throw ConfigError(join(path_, key) + ": expected a number");
      out = v->get<double>();
    }
  }

  void integer(const char* key, int& out) {
    if (const json* v = take(key)) {
      if (!v->is_number_integer()) throw ConfigError(join(path_, key) + ": expected an integer");
      const auto wide = v->get<long long>();
      if (wide < -1000000 || wide > 1000000) {
        throw ConfigError(join(path_, key) + ": integer out of range");
      }
      out = static_cast<int>(wide);
    }
  }

  void unsigned64(const char* key, std::uint64_t& out) {
    if (const json* v = take(key)) {
      if (!v->is_number_unsigned()) {
        throw ConfigError(join(path_, key) + ": expected a non-negative integer");
      }
      out = v->get<std::uint64_t>();
    }
  }

  void terrain_kind(const char* key, TerrainKind& out) {
    if (const json* v = take(key)) {
      for (TerrainKind k : {TerrainKind::kFlat, TerrainKind::kIncline, TerrainKind::kHills}) {
        if (v->is_string() && v->get<std::string>() == terrain_kind_name(k)) {
          out = k;
          return;
        }
      }
      throw ConfigError(join(path_, key) + ": expected one of \"flat\", \"incline\", \"hills\"");
    }
  }

  void vec3(const char* key, std::array<double, 3>& out) {
    if (const json* v = take(key)) {
      if (!v->is_array() || v->size() != 3) {
        throw ConfigError(join(path_, key) + ": expected an array of 3 numbers");
      }
      for (std::size_t i = 0; i < 3; ++i) {
        if (!(*v)[i].is_number()) {
          throw ConfigError(join(path_, key) + ": expected an array of 3 numbers");
        }
        out[i] = (*v)[i].get<double>();
      }
    }
  }

  // A nested object or array, or nullptr when absent.
  const json* child(const char* key) { return take(key); }
  std::string path_of(const char* key) const { return join(path_, key); }

  void finish() const {
    for (const auto& item : object_.items()) {
      if (!seen_.count(item.key())) throw ConfigError(join(path_, item.key()) + ": unknown key");
    }
  }

 private:
  const json* take(const char* key) {
    seen_.insert(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  const json& object_;
  std::string path_;
  std::set<std::string> seen_;
};

void read_cable_faults(const json* list, const std::string& path, std::vector<CableFault>& out) {
  if (!list) return;
  if (!list->is_array()) throw ConfigError(path + ": expected an array");
  out.clear();
  for (std::size_t i = 0; i < list->size(); ++i) {
    ObjectReader r((*list)[i], path + "[" + std::to_string(i) + "]");
    CableFault f;
    r.integer("cable", f.cable);
    r.number("time_s", f.time_s);
    r.finish();
    out.push_back(f);
  }
}

void read_faults(const json* j, FaultConfig& out) {
  if (!j) return;
  ObjectReader r(*j, "faults");
  if (const json* list = r.child("impulses")) {
    if (!list->is_array()) throw ConfigError("faults.impulses: expected an array");
    out.impulses.clear();
    for (std::size_t i = 0; i < list->size(); ++i) {
      ObjectReader ir((*list)[i], "faults.impulses[" + std::to_string(i) + "]");
      ImpulseFault f;
      ir.number("time_s", f.time_s);
      ir.vec3("impulse_Ns", f.impulse_Ns);
      ir.finish();
      out.impulses.push_back(f);
    }
  }
  read_cable_faults(r.child("stuck_motors"), "faults.stuck_motors", out.stuck_motors);
  read_cable_faults(r.child("broken_cables"), "faults.broken_cables", out.broken_cables);
  r.finish();
}

void read_terrain(const json* j, TerrainConfig& out) {
  if (!j) return;
  ObjectReader r(*j, "terrain");
  r.terrain_kind("kind", out.kind);
  r.number("grade", out.grade);
  r.number("incline_direction_rad", out.incline_direction_rad);
  if (const json* hj = r.child("hills")) {
    ObjectReader h(*hj, "terrain.hills");
    h.unsigned64("seed", out.hills.seed);
    h.number("max_grade", out.hills.max_grade);
    h.number("feature_size_m", out.hills.feature_size_m);
    h.number("extent_m", out.hills.extent_m);
    h.number("grid_m", out.hills.grid_m);
    h.finish();
  }
  r.finish();
}

SimConfig from_json(const json& j) {
  SimConfig c;
  ObjectReader top(j, "");
  if (const json* rj = top.child("rod")) {
    ObjectReader r(*rj, "rod");
    r.number("length_m", c.rod.length_m);
    r.number("mass_kg", c.rod.mass_kg);
    r.number("radius_m", c.rod.radius_m);
    r.finish();
  }
  if (const json* cj = top.child("cable")) {
    ObjectReader r(*cj, "cable");
    r.number("stiffness_N_per_m", c.cable.stiffness_N_per_m);
    r.number("damping_Ns_per_m", c.cable.damping_Ns_per_m);
    r.number("pretension_N", c.cable.pretension_N);
    r.finish();
  }
  if (const json* mj = top.child("motor")) {
    ObjectReader r(*mj, "motor");
    r.number("speed_mps", c.motor.speed_mps);
    r.number("speed_scale", c.motor.speed_scale);
    r.number("min_rest_length_m", c.motor.min_rest_length_m);
    r.number("max_rest_length_m", c.motor.max_rest_length_m);
    r.number("stall_tension_N", c.motor.stall_tension_N);
    r.finish();
  }
  if (const json* kj = top.child("contact")) {
    ObjectReader r(*kj, "contact");
    r.number("friction", c.contact.friction);
    r.number("restitution", c.contact.restitution);
    r.number("sensor_threshold_N", c.contact.sensor_threshold_N);
    r.number("noise_flip_probability", c.contact.noise_flip_probability);
    r.number("dropout_probability", c.contact.dropout_probability);
    r.finish();
  }
  read_terrain(top.child("terrain"), c.terrain);
  read_faults(top.child("faults"), c.faults);
  if (const json* sj = top.child("start")) {
    ObjectReader r(*sj, "start");
    r.integer("face_down", c.start.face_down);
    r.number("yaw_rad", c.start.yaw_rad);
    r.number("drop_height_m", c.start.drop_height_m);
    r.number("x_m", c.start.x_m);
    r.number("y_m", c.start.y_m);
    r.finish();
  }
  top.number("control_rate_hz", c.control_rate_hz);
  top.number("physics_dt_s", c.physics_dt_s);
  top.number("gravity_mps2", c.gravity_mps2);
  top.integer("solver_iterations", c.solver_iterations);
  top.finish();
  validate(c);
  return c;
}

json cable_faults_json(const std::vector<CableFault>& faults) {
  json list = json::array();
  for (const CableFault& f : faults) list.push_back({{"cable", f.cable}, {"time_s", f.time_s}});
  return list;
}

json to_json(const SimConfig& c) {
  json impulses = json::array();
  for (const ImpulseFault& f : c.faults.impulses) {
    impulses.push_back({{"time_s", f.time_s}, {"impulse_Ns", f.impulse_Ns}});
  }
  const HillsConfig& h = c.terrain.hills;
  return {
      {"rod",
       {{"length_m", c.rod.length_m}, {"mass_kg", c.rod.mass_kg}, {"radius_m", c.rod.radius_m}}},
      {"cable",
       {{"stiffness_N_per_m", c.cable.stiffness_N_per_m},
        {"damping_Ns_per_m", c.cable.damping_Ns_per_m},
        {"pretension_N", c.cable.pretension_N}}},
      {"motor",
       {{"speed_mps", c.motor.speed_mps},
        {"speed_scale", c.motor.speed_scale},
        {"min_rest_length_m", c.motor.min_rest_length_m},
        {"max_rest_length_m", c.motor.max_rest_length_m},
        {"stall_tension_N", c.motor.stall_tension_N}}},
      {"contact",
       {{"friction", c.contact.friction},
        {"restitution", c.contact.restitution},
        {"sensor_threshold_N", c.contact.sensor_threshold_N},
        {"noise_flip_probability", c.contact.noise_flip_probability},
        {"dropout_probability", c.contact.dropout_probability}}},
      {"terrain",
       {{"kind", std::string(terrain_kind_name(c.terrain.kind))},
        {"grade", c.terrain.grade},
        {"incline_direction_rad", c.terrain.incline_direction_rad},
        {"hills",
         {{"seed", h.seed},
          {"max_grade", h.max_grade},
          {"feature_size_m", h.feature_size_m},
          {"extent_m", h.extent_m},
          {"grid_m", h.grid_m}}}}},
      {"faults",
       {{"impulses", impulses},
        {"stuck_motors", cable_faults_json(c.faults.stuck_motors)},
        {"broken_cables", cable_faults_json(c.faults.broken_cables)}}},
      {"start",
       {{"face_down", c.start.face_down},
        {"yaw_rad", c.start.yaw_rad},
        {"drop_height_m", c.start.drop_height_m},
        {"x_m", c.start.x_m},
        {"y_m", c.start.y_m}}},
      {"control_rate_hz", c.control_rate_hz},
      {"physics_dt_s", c.physics_dt_s},
      {"gravity_mps2", c.gravity_mps2},
      {"solver_iterations", c.solver_iterations},
  };
}

}  // namespace

SimConfig parse_sim_config(std::string_view json_text) {
  json j = json::parse(json_text.begin(), json_text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ConfigError("config: not valid JSON");
  return from_json(j);
}

SimConfig load_sim_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  json j = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ConfigError(path + ": not valid JSON");
  return from_json(j);
}

std::string to_json_text(const SimConfig& config) {
  return to_json(config).dump(2) + "\n";
}

void save_sim_config(const SimConfig& config, const std::string& path) {
  std::ofstream out(path);
  out << to_json_text(config);
  if (!out) throw ConfigError(path + ": cannot write");
}

void apply_override(SimConfig& config, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw ConfigError(std::string(assignment) + ": expected key=value");
  }
  const std::string key(assignment.substr(0, eq));
  const std::string text(assignment.substr(eq + 1));

  json j = to_json(config);
  json* node = &j;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!node->is_object() || !node->contains(part)) throw ConfigError(key + ": unknown key");
    node = &(*node)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  *node = value.is_discarded() ? json(text) : value;
  config = from_json(j);
}

}  // namespace sb::sim
