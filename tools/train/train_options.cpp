#include "tools/train/train_options.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace sb::train {

std::string controller_name(ControllerKind kind) {
  return kind == ControllerKind::kFlop ? "flop" : "sine";
}

ControllerKind parse_controller(const std::string& name) {
  if (name == "flop") return ControllerKind::kFlop;
  if (name == "sine") return ControllerKind::kSine;
  throw std::invalid_argument("--controller: '" + name + "' is not flop or sine");
}

void TrainOptions::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(generations >= 1, "--generations: must be >= 1");
  require(teams >= 1 && teams <= 1'000'000, "--teams: must be in 1..1000000");
  require(population >= 2 && population <= 10'000, "--population: must be in 2..10000");
  require(keep_fraction > 0.0 && keep_fraction < 1.0, "--keep: must be in (0, 1)");
  require(sigma_fraction >= 0.0 && sigma_fraction <= 1.0, "--sigma: must be in [0, 1]");
  require(validation_episodes >= 1, "--validation-episodes: must be >= 1");
  require(episode.duration_s > 0.0, "--episode-s: must be > 0");
  require(episode.settle_s >= 0.0, "--settle-s: must be >= 0");
  require(episode.goal_distance_m > 0.0, "--goal-distance: must be > 0");
  require(episode.stop_penalty_bound_s > 0.0, "--stop-penalty-bound: must be > 0 s");
  require(sine.max_amplitude_m > 0.0, "--sine-max-amplitude: must be > 0");
  require(sine.min_frequency_hz > 0.0 && sine.max_frequency_hz > sine.min_frequency_hz,
          "--sine-frequency-range: needs 0 < min < max");
  require(sine.shared_frequency_hz >= 0.0, "--sine-frequency: must be >= 0");
  require(initial_team.empty() || controller == ControllerKind::kFlop,
          "--from-pool: only a flop run starts from a pool");
  sim::validate(episode.sim);
}

std::string to_json_text(const TrainOptions& o) {
  const nlohmann::ordered_json j{
      {"controller", controller_name(o.controller)},
      {"generations", o.generations},
      {"teams", o.teams},
      {"population", o.population},
      {"keep_fraction", o.keep_fraction},
      {"sigma_fraction", o.sigma_fraction},
      {"seed", o.seed},
      {"validation_episodes", o.validation_episodes},
      {"episode",
       {{"duration_s", o.episode.duration_s},
        {"settle_s", o.episode.settle_s},
        {"goal_distance_m", o.episode.goal_distance_m},
        {"broken_muscle_random", o.episode.broken_muscle_random},
        {"penalise_over_stall", o.episode.penalise_over_stall},
        {"penalise_stops", o.episode.penalise_stops},
        {"stop_penalty_bound_s", o.episode.stop_penalty_bound_s},
        {"penalise_unknown", o.episode.penalise_unknown},
        {"jitter", o.episode.jitter},
        {"randomise", o.episode.randomise},
        {"sim", nlohmann::ordered_json::parse(sim::to_json_text(o.episode.sim))}}},
      {"sine",
       {{"max_amplitude_m", o.sine.max_amplitude_m},
        {"min_frequency_hz", o.sine.min_frequency_hz},
        {"max_frequency_hz", o.sine.max_frequency_hz},
        {"shared_frequency_hz", o.sine.shared_frequency_hz}}},
      {"initial_team", o.initial_team},
      {"initial_pool", o.initial_pool},
      {"command", o.command},
  };
  return j.dump();
}

TrainOptions parse_train_options(const std::string& json_text) {
  const nlohmann::json j = nlohmann::json::parse(json_text);
  TrainOptions o;
  o.controller = parse_controller(j.at("controller").get<std::string>());
  o.generations = j.at("generations").get<int>();
  o.teams = j.at("teams").get<int>();
  o.population = j.at("population").get<int>();
  o.keep_fraction = j.at("keep_fraction").get<double>();
  o.sigma_fraction = j.at("sigma_fraction").get<double>();
  o.seed = j.at("seed").get<std::uint64_t>();
  o.validation_episodes = j.at("validation_episodes").get<int>();
  const nlohmann::json& e = j.at("episode");
  o.episode.duration_s = e.at("duration_s").get<double>();
  o.episode.settle_s = e.at("settle_s").get<double>();
  o.episode.goal_distance_m = e.at("goal_distance_m").get<double>();
  o.episode.broken_muscle_random = e.at("broken_muscle_random").get<bool>();
  // Absent from checkpoints written before the option existed.
  o.episode.penalise_over_stall = e.value("penalise_over_stall", false);
  o.episode.penalise_stops = e.value("penalise_stops", false);
  o.episode.stop_penalty_bound_s = e.value("stop_penalty_bound_s", sim::kLongestAllowedStop_s);
  o.episode.penalise_unknown = e.value("penalise_unknown", false);
  o.episode.jitter = e.value("jitter", false);
  o.episode.randomise = e.value("randomise", false);
  o.episode.sim = sim::parse_sim_config(e.at("sim").dump());
  const nlohmann::json& s = j.at("sine");
  o.sine.max_amplitude_m = s.at("max_amplitude_m").get<double>();
  o.sine.min_frequency_hz = s.at("min_frequency_hz").get<double>();
  o.sine.max_frequency_hz = s.at("max_frequency_hz").get<double>();
  o.sine.shared_frequency_hz = s.at("shared_frequency_hz").get<double>();
  // Absent from checkpoints written before the option existed.
  o.initial_team = j.value("initial_team", std::vector<std::vector<double>>{});
  o.initial_pool = j.value("initial_pool", std::string{});
  o.command = j.at("command").get<std::string>();
  return o;
}

}  // namespace sb::train
