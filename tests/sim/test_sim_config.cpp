// SimConfig: the defaults are the design brief's table, JSON round-trips, and every bad input is
// rejected with one error that names its key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "sim_hal/config/sim_config.hpp"

namespace sb::sim {
namespace {

std::string error_of(const std::string& json_text) {
  try {
    parse_sim_config(json_text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

TEST(SimConfig, DefaultsAreTheDesignBriefTable) {
  const SimConfig c;
  EXPECT_EQ(c.rod.length_m, 1.5);
  EXPECT_EQ(c.rod.mass_kg, 3.0);
  EXPECT_EQ(c.rod.radius_m, 0.031);
  EXPECT_EQ(c.cable.stiffness_N_per_m, 3000.0);
  EXPECT_EQ(c.cable.pretension_N, 50.0);
  EXPECT_EQ(c.motor.speed_mps, 0.2);
  EXPECT_EQ(c.motor.speed_scale, 1.0);
  EXPECT_EQ(c.motor.min_rest_length_m, 0.6);
  EXPECT_EQ(c.motor.max_rest_length_m, 1.1);
  EXPECT_EQ(c.motor.stall_tension_N, 300.0);
  EXPECT_EQ(c.control_rate_hz, 100.0);
  EXPECT_EQ(c.physics_dt_s, 0.001);
  EXPECT_EQ(c.gravity_mps2, 9.81);
  EXPECT_EQ(c.contact.friction, 1.0);
  EXPECT_EQ(c.physics_steps_per_control_period(), 10);
  EXPECT_EQ(c.total_mass_kg(), 18.0);
  EXPECT_NO_THROW(validate(c));
}

TEST(SimConfig, InitialRestLengthIsDerivedFromPretension) {
  const SimConfig c;
  EXPECT_DOUBLE_EQ(c.nominal_cable_length_m(), 1.5 * std::sqrt(3.0 / 8.0));
  EXPECT_DOUBLE_EQ(c.initial_rest_length_m(), 1.5 * std::sqrt(3.0 / 8.0) - 50.0 / 3000.0);
}

TEST(SimConfig, CommittedDefaultFileEqualsTheDefaults) {
  const SimConfig loaded = load_sim_config(SB_SOURCE_DIR "/sim_hal/config/default.json");
  EXPECT_EQ(to_json_text(loaded), to_json_text(SimConfig{}));
}

SimConfig unusual_config() {
  SimConfig c;
  c.cable.damping_Ns_per_m = 200.0;
  c.motor.speed_mps = 0.02;
  c.contact.noise_flip_probability = 0.01;
  c.contact.rod_rod = false;
  c.contact.endcap_sphere_only = false;
  c.contact.force_noise_N = 2.5;
  c.contact.latency_s = 0.03;
  c.rod.endcap_mass_share = 0.5;
  c.motor.model = MotorModel::kWinch;
  c.motor.no_load_speed_mps = 0.3;
  c.motor.holding_tension_N = 420.0;
  c.motor.lag_time_constant_s = 0.05;
  c.terrain.kind = TerrainKind::kHills;
  c.terrain.hills.seed = 18446744073709551615ull;
  c.terrain.hills.max_grade = 0.25;
  c.faults.impulses.push_back({12.5, {30.0, -4.0, 0.1}});
  c.faults.stuck_motors.push_back({7, 3.0});
  c.faults.broken_cables.push_back({23, 0.25});
  c.faults.broken_cables.push_back({0, 9.0});
  c.start = {19, 0.7, 0.2, 1.0, -2.0};
  return c;
}

TEST(SimConfig, JsonRoundTripKeepsEveryField) {
  const SimConfig c = unusual_config();
  const std::string text = to_json_text(c);
  const SimConfig back = parse_sim_config(text);
  EXPECT_EQ(to_json_text(back), text);
  EXPECT_EQ(back.terrain.hills.seed, 18446744073709551615ull);
  ASSERT_EQ(back.faults.broken_cables.size(), 2u);
  EXPECT_EQ(back.faults.broken_cables[0].cable, 23);
  EXPECT_EQ(back.faults.impulses[0].impulse_Ns[1], -4.0);
  EXPECT_EQ(back.motor.model, MotorModel::kWinch);
  EXPECT_FALSE(back.contact.rod_rod);
  EXPECT_FALSE(back.contact.endcap_sphere_only);
  EXPECT_EQ(back.contact.latency_s, 0.03);
  EXPECT_EQ(back.rod.endcap_mass_share, 0.5);
  EXPECT_EQ(back.motor.holding_tension_N, 420.0);
}

// Every key the writer emits is one the reader accepts and sets: changing any single leaf value
// of the written file changes the parsed config. Catches a field added to one direction only.
TEST(SimConfig, EveryWrittenKeyIsReadBack) {
  const std::string text = to_json_text(unusual_config());
  const auto j = nlohmann::ordered_json::parse(text);
  int leaves = 0;
  const auto flat = j.flatten();
  for (const auto& item : flat.items()) {
    const std::string pointer = item.key();
    auto changed = j;
    auto& v = changed[nlohmann::ordered_json::json_pointer(pointer)];
    if (v.is_boolean()) {
      v = !v.get<bool>();
    } else if (v.is_string()) {
      v = v.get<std::string>() == "ideal" ? "winch"
                                          : (v.get<std::string>() == "flat" ? "hills" : "flat");
    } else if (v.is_number_unsigned()) {
      v = v.get<std::uint64_t>() == 0 ? 1u : v.get<std::uint64_t>() - 1;
    } else if (v.is_number_integer()) {
      v = v.get<long long>() == 0 ? 1 : v.get<long long>() - 1;
    } else if (v.is_number()) {
      continue;  // numbers may be bounded; covered by the bool/int/enum cases and the round trip
    } else {
      continue;
    }
    ++leaves;
    SimConfig parsed;
    try {
      parsed = parse_sim_config(changed.dump());
    } catch (const ConfigError&) {
      continue;  // the changed value is invalid: it was read
    }
    EXPECT_NE(to_json_text(parsed), text) << pointer;
  }
  EXPECT_GT(leaves, 5);
}

TEST(SimConfig, SaveThenLoadRoundTrips) {
  const std::string path = ::testing::TempDir() + "sim_config_roundtrip.json";
  save_sim_config(unusual_config(), path);
  EXPECT_EQ(to_json_text(load_sim_config(path)), to_json_text(unusual_config()));
  std::remove(path.c_str());
}

TEST(SimConfig, MissingKeysKeepTheirDefaults) {
  const SimConfig c = parse_sim_config(R"({"motor": {"speed_mps": 0.3}})");
  EXPECT_EQ(c.motor.speed_mps, 0.3);
  SimConfig expected;
  expected.motor.speed_mps = 0.3;
  EXPECT_EQ(to_json_text(c), to_json_text(expected));
  EXPECT_EQ(to_json_text(parse_sim_config("{}")), to_json_text(SimConfig{}));
}

TEST(SimConfig, UnknownKeysAreRejectedByName) {
  EXPECT_EQ(error_of(R"({"motor": {"sped_mps": 0.3}})"), "motor.sped_mps: unknown key");
  EXPECT_EQ(error_of(R"({"gravity": 9.81})"), "gravity: unknown key");
  EXPECT_EQ(error_of(R"({"terrain": {"hills": {"height": 1}}})"),
            "terrain.hills.height: unknown key");
  EXPECT_EQ(error_of(R"({"faults": {"impulses": [{"time_s": 1, "force_N": [1, 2, 3]}]}})"),
            "faults.impulses[0].force_N: unknown key");
}

TEST(SimConfig, BadValuesAreRejectedByName) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"cable": {"stiffness_N_per_m": -1}})", "cable.stiffness_N_per_m: "},
      {R"({"cable": {"stiffness_N_per_m": "stiff"}})", "cable.stiffness_N_per_m: "},
      {R"({"rod": {"mass_kg": 0}})", "rod.mass_kg: "},
      {R"({"motor": {"min_rest_length_m": 1.2}})", "motor.min_rest_length_m: "},
      {R"({"motor": {"speed_scale": -0.5}})", "motor.speed_scale: "},
      {R"({"cable": {"pretension_N": 2000}})", "cable.pretension_N: "},
      {R"({"contact": {"dropout_probability": 1.5}})", "contact.dropout_probability: "},
      {R"({"terrain": {"kind": "moon"}})", "terrain.kind: "},
      {R"({"terrain": {"hills": {"seed": -3}}})", "terrain.hills.seed: "},
      {R"({"terrain": {"hills": {"extent_m": 5}}})", "terrain.hills.extent_m: "},
      {R"({"faults": {"stuck_motors": [{"cable": 24, "time_s": 1}]}})",
       "faults.stuck_motors[0].cable: "},
      {R"({"faults": {"broken_cables": [{"cable": 2, "time_s": -1}]}})",
       "faults.broken_cables[0].time_s: "},
      {R"({"faults": {"impulses": [{"time_s": 1, "impulse_Ns": [1, 2]}]}})",
       "faults.impulses[0].impulse_Ns: "},
      {R"({"faults": {"impulses": {}}})", "faults.impulses: "},
      {R"({"start": {"face_down": 20}})", "start.face_down: "},
      {R"({"start": {"face_down": 1.5}})", "start.face_down: "},
      {R"({"physics_dt_s": 0.003})", "physics_dt_s: "},
      {R"({"solver_iterations": 0})", "solver_iterations: "},
      {R"({"rod": 3})", "rod: "},
      {R"({"motor": {"model": "servo"}})", "motor.model: "},
      {R"({"motor": {"model": "winch", "holding_tension_N": 100}})", "motor.holding_tension_N: "},
      {R"({"contact": {"rod_rod": 1}})", "contact.rod_rod: "},
      {R"({"contact": {"latency_s": 0.015}})", "contact.latency_s: "},
      {R"({"rod": {"endcap_mass_share": 1.5}})", "rod.endcap_mass_share: "},
  };
  for (const auto& [text, key] : cases) {
    const std::string error = error_of(text);
    EXPECT_TRUE(starts_with(error, key)) << text << " gave \"" << error << "\"";
  }
  EXPECT_TRUE(starts_with(error_of("{\"rod\": "), "config: ")) << error_of("{\"rod\": ");
}

TEST(SimConfig, TheIdealMotorsStallCanBeRaisedAlone) {
  EXPECT_EQ(error_of(R"({"motor": {"stall_tension_N": 1e9}})"), "");
  EXPECT_NE(error_of(R"({"motor": {"model": "winch", "stall_tension_N": 1e9}})"), "");
}

TEST(SimConfig, OverridesSetDottedKeys) {
  SimConfig c;
  apply_override(c, "motor.speed_mps=0.3");
  apply_override(c, "terrain.kind=hills");
  apply_override(c, "terrain.hills.seed=42");
  apply_override(c, R"(faults.impulses=[{"time_s": 5, "impulse_Ns": [30, 0, 0]}])");
  apply_override(c, "solver_iterations=20");
  EXPECT_EQ(c.motor.speed_mps, 0.3);
  EXPECT_EQ(c.terrain.kind, TerrainKind::kHills);
  EXPECT_EQ(c.terrain.hills.seed, 42u);
  ASSERT_EQ(c.faults.impulses.size(), 1u);
  EXPECT_EQ(c.faults.impulses[0].impulse_Ns[0], 30.0);
  EXPECT_EQ(c.solver_iterations, 20);
}

TEST(SimConfig, BadOverridesNameTheKeyAndChangeNothing) {
  SimConfig c;
  const std::string before = to_json_text(c);
  auto error_of_override = [&](const char* assignment) {
    try {
      apply_override(c, assignment);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of_override("motor.sped_mps=0.3"), "motor.sped_mps: unknown key");
  EXPECT_EQ(error_of_override("motor.speed_mps.x=0.3"), "motor.speed_mps.x: unknown key");
  EXPECT_TRUE(starts_with(error_of_override("motor.speed_mps=fast"), "motor.speed_mps: "));
  EXPECT_TRUE(starts_with(error_of_override("motor.speed_mps=-1"), "motor.speed_mps: "));
  EXPECT_TRUE(starts_with(error_of_override("motor.speed_mps"), "motor.speed_mps: "));
  EXPECT_EQ(to_json_text(c), before);
}

}  // namespace
}  // namespace sb::sim
