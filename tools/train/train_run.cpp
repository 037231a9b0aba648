#include "tools/train/train_run.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "policies/pool_file.hpp"
#include "tools/cli/figures_json.hpp"
#include "tools/train/checkpoint.hpp"
#include "tools/train/flop_team.hpp"
#include "tools/train/learning_curve.hpp"
#include "tools/train/sine_team.hpp"

namespace sb::train {
namespace {

using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

json episode_json(const TeamResult& r) {
  json j{{"fitness_m", r.fitness_m},
         {"speed_m_per_min", r.speed_m_per_min},
         {"progress_toward_goal_m", r.progress_toward_goal_m},
         {"displacement_m", r.displacement_m},
         {"flops", r.flops},
         {"max_tension_N", r.max_tension_N}};
  if (r.has_figures) cli::add_figures(r.figures, j);
  return j;
}

void add_stop_figures(const std::vector<TeamResult>& episodes, json& out) {
  const ValidationStops v = validation_stops(episodes);
  if (!v.measured) return;
  out["long_stop_bound_s"] = sim::kLongestAllowedStop_s;
  out["episodes_with_long_stop"] = v.episodes_with_long_stop;
  out["longest_without_state_change_s"] = v.longest_without_state_change_s;
  out["unknown_state_s"] = v.unknown_state_s;
  out["recoveries"] = cli::recoveries_json<json>(v.recoveries);
}

json candidate_json(const Candidate& c) {
  json episodes = json::array();
  for (const TeamResult& r : c.episodes) episodes.push_back(episode_json(r));
  json j{{"team", c.name},
         {"validation_fitness_m", c.fitness_m},
         {"validation_speed_m_per_min", c.speed_m_per_min}};
  add_stop_figures(c.episodes, j);
  j["episodes"] = std::move(episodes);
  return j;
}

// What the pool file's origin.fitness records: the validation of the chosen pool and how the
// training ended.
json fitness_json(const TrainOptions& o, const TrainState& s, const Validation& v) {
  std::string flop_measure = "progress toward the goal (m) per episode";
  if (o.episode.penalise_over_stall) {
    flop_measure += ", scaled by the share of cycles within the motors' stall tension";
  }
  if (o.episode.penalise_stops) {
    char bound[80];
    std::snprintf(bound, sizeof bound, ", scaled by %g s / the longest stop when that is longer",
                  o.episode.stop_penalty_bound_s);
    flop_measure += bound;
  }
  if (o.episode.penalise_unknown) {
    flop_measure += ", scaled by the squared share of the episode on a named face";
  }
  json j{{"measure", o.controller == ControllerKind::kFlop
                         ? flop_measure
                         : "horizontal distance in any direction (m) per episode"},
         {"validation_episodes", o.validation_episodes},
         {"chosen", v.chosen.name},
         {"validation_fitness_m", v.chosen.fitness_m},
         {"validation_speed_m_per_min", v.chosen.speed_m_per_min},
         {"jitter", o.episode.jitter},
         {"randomise", o.episode.randomise},
         {"penalise_stops", o.episode.penalise_stops},
         {"stop_penalty_bound_s", o.episode.stop_penalty_bound_s},
         {"penalise_unknown", o.episode.penalise_unknown},
         {"other", v.other.name},
         {"other_validation_fitness_m", v.other.fitness_m},
         {"generations", s.generations_done},
         {"episodes", s.curve.empty() ? 0 : s.curve.back().episodes}};
  if (!s.curve.empty()) {
    j["last_generation_best_fitness_m"] = s.curve.back().best_fitness_m;
    j["last_generation_mean_fitness_m"] = s.curve.back().mean_fitness_m;
  }
  if (s.best_seen.generation >= 0) {
    j["best_seen_training_fitness_m"] = s.best_seen.fitness_m;
    j["best_seen_generation"] = s.best_seen.generation;
  }
  return j;
}

std::filesystem::path write_flop_pool(const std::filesystem::path& dir, const TrainOptions& o,
                                      const TrainState& s, const Validation& v) {
  policies::PoolMetadata meta;
  const bool penalised =
      o.episode.penalise_over_stall || o.episode.penalise_stops || o.episode.penalise_unknown;
  char description[400];
  std::snprintf(description, sizeof description,
                "Evolved by flop-and-roll coevolution%s: %d generations x %d teams x %g s "
                "episodes, seed %llu; validation %s%.2f m, %.1f m/min toward the goal, over %d "
                "episodes.",
                o.episode.penalise_over_stall
                    ? ", progress scaled by the time within the motors' stall tension"
                    : "",
                s.generations_done, o.teams, o.episode.duration_s,
                static_cast<unsigned long long>(o.seed), penalised ? "fitness " : "",
                v.chosen.fitness_m, v.chosen.speed_m_per_min, o.validation_episodes);
  meta.description = description;
  if (!o.initial_pool.empty()) meta.description += " Started from " + o.initial_pool + ".";
  meta.origin.kind = "evolved";
  meta.origin.command = o.command;
  meta.origin.seed = o.seed;
  meta.origin.config_json = to_json_text(o);
  meta.origin.fitness_json = fitness_json(o, s, v).dump();
  std::filesystem::path path = dir / "pool.json";
  policies::save_pool_file(path, pool_from_team(v.chosen.genes), meta);
  return path;
}

std::filesystem::path write_sine(const std::filesystem::path& dir, const TrainOptions& o,
                                 const TrainState& s, const Validation& v) {
  json muscles = json::array();
  for (const SineMuscle& m : sine_from_team(v.chosen.genes, o.sine)) {
    muscles.push_back({{"offset_m", m.offset_m},
                       {"amplitude_m", m.amplitude_m},
                       {"phase_rad", m.phase_rad},
                       {"frequency_hz", m.frequency_hz}});
  }
  const json j{{"format", "superball-sine/1"},
               {"description",
                "Open-loop sine baseline: rest length of muscle i = offset + "
                "amplitude * sin(2 pi frequency t + phase)"},
               {"command", o.command},
               {"seed", o.seed},
               {"config", json::parse(to_json_text(o))},
               {"fitness", fitness_json(o, s, v)},
               {"muscles", std::move(muscles)}};
  std::filesystem::path path = dir / "sine.json";
  write_file_atomically(path, j.dump(2) + "\n");
  return path;
}

}  // namespace

// How many validation episodes had a stop longer than the bound, the worst stop, the time in an
// unknown state and the recoveries: a pool that stands still somewhere shows here.
ValidationStops validation_stops(const std::vector<TeamResult>& episodes) {
  ValidationStops v;
  for (const TeamResult& r : episodes) {
    if (!r.has_figures) continue;
    v.measured = true;
    const sim::StopStats& st = r.figures.stops;
    v.episodes_with_long_stop +=
        st.longest_without_state_change_s > sim::kLongestAllowedStop_s ? 1 : 0;
    v.longest_without_state_change_s =
        std::max(v.longest_without_state_change_s, st.longest_without_state_change_s);
    v.unknown_state_s += st.unknown_state_s;
    for (std::size_t k = 0; k < v.recoveries.size(); ++k) {
      v.recoveries[k].started += r.figures.recoveries[k].started;
      v.recoveries[k].succeeded += r.figures.recoveries[k].succeeded;
      v.recoveries[k].gave_up += r.figures.recoveries[k].gave_up;
    }
  }
  return v;
}

std::string speed_label(ControllerKind kind) {
  return kind == ControllerKind::kFlop ? "flop and roll: best team's speed toward the goal"
                                       : "sine waves: best team's speed in any direction";
}

RunReport train_into(Trainer& trainer, const std::filesystem::path& out_dir, int threads,
                     const RunHooks& hooks) {
  std::filesystem::create_directories(out_dir);
  const TrainOptions& o = trainer.options();
  const auto run_start = Clock::now();
  RunReport report;
  auto warn = [&](const std::string& w) {
    if (!w.empty() && hooks.on_warning) hooks.on_warning(w);
  };
  bool plot_ok = true;
  auto write_curve = [&](const TrainState& s) {
    write_file_atomically(out_dir / "curve.csv", curve_csv(s.curve));
    if (!plot_ok) return;
    const std::string why = plot_speed_curves(
        {{out_dir / "curve.csv", speed_label(o.controller)}}, out_dir / "curve.gp",
        out_dir / "curve.png", "SUPERball " + controller_name(o.controller) + " training", "m/min");
    if (!why.empty()) {
      plot_ok = false;  // said once, not every generation
      warn("no plot: " + why);
    }
  };
  // A run resumed at its end still rewrites its outputs.
  save_checkpoint(out_dir / "checkpoint.json", o, trainer.state());
  while (!trainer.finished()) {
    const auto t0 = Clock::now();
    const GenerationStats g = trainer.run_generation(threads, hooks.on_episode);
    const TrainState s = trainer.state();
    save_checkpoint(out_dir / "checkpoint.json", o, s);
    write_curve(s);
    GenerationTiming timing;
    timing.wall_s = seconds_since(t0);
    timing.episodes_per_s = timing.wall_s > 0 ? o.teams / timing.wall_s : 0.0;
    timing.eta_s = timing.wall_s * (o.generations - s.generations_done);
    report.episodes_run += o.teams;
    if (hooks.on_generation) hooks.on_generation(g, timing);
  }
  const double train_wall_s = seconds_since(run_start);
  report.training_wall_s = train_wall_s;
  report.episodes_per_s =
      train_wall_s > 0 ? static_cast<double>(report.episodes_run) / train_wall_s : 0.0;
  const TrainState s = trainer.state();
  write_curve(s);
  report.validation = trainer.validate(threads, hooks.on_validation);
  report.curve = s.curve;
  report.result = o.controller == ControllerKind::kFlop
                      ? write_flop_pool(out_dir, o, s, report.validation)
                      : write_sine(out_dir, o, s, report.validation);
  report.wall_s = seconds_since(run_start);
  const json result{{"controller", controller_name(o.controller)},
                    {"command", o.command},
                    {"result_file", report.result.filename().string()},
                    {"chosen", candidate_json(report.validation.chosen)},
                    {"other", candidate_json(report.validation.other)},
                    {"generations_done", s.generations_done},
                    {"episodes_total", s.curve.empty() ? 0 : s.curve.back().episodes},
                    {"this_invocation",
                     {{"threads", threads},
                      {"episodes", report.episodes_run},
                      {"training_wall_s", train_wall_s},
                      {"episodes_per_s", report.episodes_per_s},
                      {"wall_s_with_validation", report.wall_s}}}};
  write_file_atomically(out_dir / "result.json", result.dump(2) + "\n");
  return report;
}

}  // namespace sb::train
