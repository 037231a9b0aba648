// SimConfig <-> JSON, and the CLI's "dotted.key=value" overrides.
#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>

#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {
namespace {

// Ordered, so that saved files list the keys in the order of the struct.
using json = nlohmann::ordered_json;

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

template <class E>
struct EnumNames;
template <>
struct EnumNames<TerrainKind> {
  static constexpr std::array kValues{TerrainKind::kFlat, TerrainKind::kIncline,
                                      TerrainKind::kHills};
  static std::string_view name(TerrainKind k) { return terrain_kind_name(k); }
};
template <>
struct EnumNames<MotorModel> {
  static constexpr std::array kValues{MotorModel::kIdeal, MotorModel::kWinch};
  static std::string_view name(MotorModel m) { return motor_model_name(m); }
};

// The one list of (key, member) pairs, walked by both directions: V is JsonReader over a
// SimConfig or JsonWriter over a const SimConfig. Keys appear in files in this order.
template <class V, class Faults>
void cable_fault_fields(V& v, Faults& f) {
  v.field("cable", f.cable);
  v.field("time_s", f.time_s);
}

template <class V, class Config>
void config_fields(V& v, Config& c) {
  v.group("rod", c.rod, [](auto& g, auto& r) {
    g.field("length_m", r.length_m);
    g.field("mass_kg", r.mass_kg);
    g.field("radius_m", r.radius_m);
    g.field("endcap_mass_share", r.endcap_mass_share);
  });
  v.group("cable", c.cable, [](auto& g, auto& k) {
    g.field("stiffness_N_per_m", k.stiffness_N_per_m);
    g.field("damping_Ns_per_m", k.damping_Ns_per_m);
    g.field("pretension_N", k.pretension_N);
  });
  v.group("motor", c.motor, [](auto& g, auto& m) {
    g.field("model", m.model);
    g.field("speed_mps", m.speed_mps);
    g.field("speed_scale", m.speed_scale);
    g.field("min_rest_length_m", m.min_rest_length_m);
    g.field("max_rest_length_m", m.max_rest_length_m);
    g.field("stall_tension_N", m.stall_tension_N);
    g.field("no_load_speed_mps", m.no_load_speed_mps);
    g.field("holding_tension_N", m.holding_tension_N);
    g.field("lag_time_constant_s", m.lag_time_constant_s);
  });
  v.group("contact", c.contact, [](auto& g, auto& k) {
    g.field("friction", k.friction);
    g.field("restitution", k.restitution);
    g.field("rod_rod", k.rod_rod);
    g.field("sensor_threshold_N", k.sensor_threshold_N);
    g.field("endcap_sphere_only", k.endcap_sphere_only);
    g.field("force_noise_N", k.force_noise_N);
    g.field("noise_flip_probability", k.noise_flip_probability);
    g.field("dropout_probability", k.dropout_probability);
    g.field("latency_s", k.latency_s);
  });
  v.group("imu", c.imu, [](auto& g, auto& i) {
    g.field("output_rate_hz", i.output_rate_hz);
    g.field("accel_noise_density_mps2_per_sqrt_hz", i.accel_noise_density_mps2_per_sqrt_hz);
    g.field("rate_noise_density_radps_per_sqrt_hz", i.rate_noise_density_radps_per_sqrt_hz);
    g.field("accel_bias_mps2", i.accel_bias_mps2);
    g.field("rate_bias_radps", i.rate_bias_radps);
    g.field("accel_bias_walk_mps2_per_sqrt_s", i.accel_bias_walk_mps2_per_sqrt_s);
    g.field("rate_bias_walk_radps_per_sqrt_s", i.rate_bias_walk_radps_per_sqrt_s);
    g.field("accel_range_mps2", i.accel_range_mps2);
    g.field("rate_range_radps", i.rate_range_radps);
  });
  v.group("terrain", c.terrain, [](auto& g, auto& t) {
    g.field("kind", t.kind);
    g.field("grade", t.grade);
    g.field("incline_direction_rad", t.incline_direction_rad);
    g.group("hills", t.hills, [](auto& hg, auto& h) {
      hg.field("seed", h.seed);
      hg.field("max_grade", h.max_grade);
      hg.field("feature_size_m", h.feature_size_m);
      hg.field("extent_m", h.extent_m);
      hg.field("grid_m", h.grid_m);
    });
  });
  v.group("faults", c.faults, [](auto& g, auto& f) {
    g.list("impulses", f.impulses, [](auto& e, auto& i) {
      e.field("time_s", i.time_s);
      e.field("impulse_Ns", i.impulse_Ns);
    });
    g.list("stuck_motors", f.stuck_motors, [](auto& e, auto& m) { cable_fault_fields(e, m); });
    g.list("broken_cables", f.broken_cables, [](auto& e, auto& m) { cable_fault_fields(e, m); });
  });
  v.group("start", c.start, [](auto& g, auto& s) {
    g.field("face_down", s.face_down);
    g.field("yaw_rad", s.yaw_rad);
    g.field("drop_height_m", s.drop_height_m);
    g.field("x_m", s.x_m);
    g.field("y_m", s.y_m);
  });
  v.group("randomise", c.randomise, [](auto& g, auto& r) {
    g.field("damping_Ns_per_m", r.damping_Ns_per_m);
    g.field("stiffness_N_per_m", r.stiffness_N_per_m);
    g.field("endcap_mass_share", r.endcap_mass_share);
    g.field("friction", r.friction);
    g.field("sensor_noise_scale", r.sensor_noise_scale);
    g.field("winch_probability", r.winch_probability);
  });
  v.field("control_rate_hz", c.control_rate_hz);
  v.field("physics_dt_s", c.physics_dt_s);
  v.field("gravity_mps2", c.gravity_mps2);
  v.field("solver_iterations", c.solver_iterations);
}

// Reads the fields of one JSON object, remembering which keys it consumed so that whatever is
// left over can be reported as unknown, by its full dotted name.
class JsonReader {
 public:
  JsonReader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) {
      throw ConfigError((path_.empty() ? std::string("config") : path_) + ": expected an object");
    }
  }

  void field(const char* key, double& out) {
    if (const json* v = take(key)) {
      if (!v->is_number()) fail(key, "expected a number");
      out = v->get<double>();
    }
  }

  void field(const char* key, bool& out) {
    if (const json* v = take(key)) {
      if (!v->is_boolean()) fail(key, "expected true or false");
      out = v->get<bool>();
    }
  }

  void field(const char* key, int& out) {
    if (const json* v = take(key)) {
      if (!v->is_number_integer()) fail(key, "expected an integer");
      const auto wide = v->get<long long>();
      if (wide < -1000000 || wide > 1000000) fail(key, "integer out of range");
      out = static_cast<int>(wide);
    }
  }

  void field(const char* key, std::uint64_t& out) {
    if (const json* v = take(key)) {
      if (!v->is_number_unsigned()) fail(key, "expected a non-negative integer");
      out = v->get<std::uint64_t>();
    }
  }

  template <std::size_t N>
  void field(const char* key, std::array<double, N>& out) {
    const std::string expected = "expected an array of " + std::to_string(N) + " numbers";
    if (const json* v = take(key)) {
      if (!v->is_array() || v->size() != N) fail(key, expected);
      for (std::size_t i = 0; i < N; ++i) {
        if (!(*v)[i].is_number()) fail(key, expected);
        out[i] = (*v)[i].get<double>();
      }
    }
  }

  template <class E>
  requires std::is_enum_v<E>
  void field(const char* key, E& out) {
    if (const json* v = take(key)) {
      std::string choices;
      for (E e : EnumNames<E>::kValues) {
        const std::string_view name = EnumNames<E>::name(e);
        if (v->is_string() && v->get<std::string>() == name) {
          out = e;
          return;
        }
        choices += (choices.empty() ? "\"" : ", \"") + std::string(name) + "\"";
      }
      fail(key, "expected one of " + choices);
    }
  }

  template <class T, class Fields>
  void group(const char* key, T& out, Fields&& fields) {
    if (const json* v = take(key)) {
      JsonReader inner(*v, join(path_, key));
      fields(inner, out);
      inner.finish();
    }
  }

  template <class T, class Fields>
  void list(const char* key, std::vector<T>& out, Fields&& fields) {
    if (const json* v = take(key)) {
      if (!v->is_array()) fail(key, "expected an array");
      out.clear();
      for (std::size_t i = 0; i < v->size(); ++i) {
        JsonReader inner((*v)[i], join(path_, key) + "[" + std::to_string(i) + "]");
        T item{};
        fields(inner, item);
        inner.finish();
        out.push_back(item);
      }
    }
  }

  void finish() const {
    for (const auto& item : object_.items()) {
      if (!seen_.count(item.key())) throw ConfigError(join(path_, item.key()) + ": unknown key");
    }
  }

 private:
  [[noreturn]] void fail(const char* key, const std::string& what) const {
    throw ConfigError(join(path_, key) + ": " + what);
  }

  const json* take(const char* key) {
    seen_.insert(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  const json& object_;
  std::string path_;
  std::set<std::string> seen_;
};

class JsonWriter {
 public:
  explicit JsonWriter(json& out) : out_(out) { out_ = json::object(); }

  template <class T>
  void field(const char* key, const T& value) {
    if constexpr (std::is_enum_v<T>) {
      out_[key] = std::string(EnumNames<T>::name(value));
    } else {
      out_[key] = value;
    }
  }

  template <class T, class Fields>
  void group(const char* key, const T& value, Fields&& fields) {
    JsonWriter inner(out_[key]);
    fields(inner, value);
  }

  template <class T, class Fields>
  void list(const char* key, const std::vector<T>& values, Fields&& fields) {
    json& array = out_[key] = json::array();
    for (const T& value : values) {
      json item;
      JsonWriter inner(item);
      fields(inner, value);
      array.push_back(std::move(item));
    }
  }

 private:
  json& out_;
};

SimConfig from_json(const json& j) {
  SimConfig c;
  JsonReader top(j, "");
  config_fields(top, c);
  top.finish();
  validate(c);
  return c;
}

json to_json(const SimConfig& c) {
  json j;
  JsonWriter top(j);
  config_fields(top, c);
  return j;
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
