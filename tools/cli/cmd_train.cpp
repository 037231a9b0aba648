// superball train [flop|sine|compare]: cooperative coevolution of flop-and-roll pools (paper §V)
// and of the open-loop sine baseline, and the two side by side (paper Fig. 4).
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "policies/pool_file.hpp"
#include "tools/cli/command_line.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/progress.hpp"
#include "tools/cli/sim_options.hpp"
#include "tools/train/checkpoint.hpp"
#include "tools/train/flop_team.hpp"
#include "tools/train/learning_curve.hpp"
#include "tools/train/parallel.hpp"
#include "tools/train/train_run.hpp"

namespace sb::cli {
namespace {

struct TrainArgs {
  train::TrainOptions options;
  SimOptions sim;
  std::string out_dir;
  std::string resume_dir;
  std::string controller;  // --controller, an alternative to the flop|sine subcommand
  std::string terrain;
  double max_grade = 0.0;
  bool max_grade_given = false;
  std::string broken_muscle = "none";
  std::string from_pool;
  double motor_speed_mps = 0.0;
  bool motor_speed_given = false;
  int threads = 0;
  bool quiet = false;
};

std::string duration_text(double s) {
  char buf[48];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  }
  return buf;
}

// Options that define a run come from the checkpoint on --resume; giving them again would
// silently mean nothing, so it is an error.
void refuse_with_resume(const CLI::App& cmd) {
  for (const char* name : {"--teams",
                           "--population",
                           "--episode-s",
                           "--seed",
                           "--terrain",
                           "--max-grade",
                           "--broken-muscle",
                           "--motor-speed",
                           "--set",
                           "--config",
                           "--sigma",
                           "--keep",
                           "--validation-episodes",
                           "--controller",
                           "--settle-s",
                           "--goal-distance",
                           "--sine-frequency",
                           "--sine-max-amplitude",
                           "--jitter",
                           "--randomise",
                           "--penalise-stops",
                           "--penalise-unknown",
                           "--stop-penalty-bound",
                           "--from-pool"}) {
    if (cmd.count(name) > 0) {
      throw std::runtime_error(
          std::string("--resume takes the run's options from its checkpoint; ") + name +
          " cannot be given with it (only --generations, --threads, "
          "--out, --quiet)");
    }
  }
}

train::TrainOptions resolve_options(const TrainArgs& a, train::ControllerKind kind) {
  train::TrainOptions o = a.options;
  o.controller = kind;
  o.episode.sim = a.sim.resolve();
  if (!a.terrain.empty()) {
    sim::apply_override(o.episode.sim, "terrain.kind=" + a.terrain);
  }
  if (a.max_grade_given) {
    if (!(a.max_grade >= 0)) throw std::runtime_error("--max-grade: must be >= 0");
    if (o.episode.sim.terrain.kind == sim::TerrainKind::kHills) {
      o.episode.sim.terrain.hills.max_grade = a.max_grade;
    } else if (o.episode.sim.terrain.kind == sim::TerrainKind::kIncline) {
      o.episode.sim.terrain.grade = a.max_grade;
    } else {
      throw std::runtime_error("--max-grade needs --terrain hills or incline");
    }
  }
  if (a.motor_speed_given) {
    if (!(a.motor_speed_mps > 0)) throw std::runtime_error("--motor-speed: must be > 0 m/s");
    o.episode.sim.motor.speed_mps = a.motor_speed_mps;
  }
  o.episode.broken_muscle_random = a.broken_muscle == "random";
  if (!a.from_pool.empty()) {
    const fw::Pool from = policies::load_pool_file(a.from_pool);
    o.initial_team = train::team_from_pool(from);
    // The file's name and its targets' CRC: a committed pool retrained in place is still named.
    o.initial_pool =
        own_portable_word(a.from_pool) + " (CRC " + policies::crc32_text(from.crc32) + ")";
  }
  o.command = own_portable_command_line("superball train");
  try {
    o.validate();
  } catch (const sim::ConfigError& e) {
    throw std::runtime_error(std::string("simulator config: ") + e.what());
  }
  return o;
}

// Prints one line per generation on stdout and keeps a live bar on stderr.
struct Display {
  Display(const std::string& label, const train::TrainOptions& o, bool quiet)
      : progress(label, !quiet), options(o), tty(isatty(STDERR_FILENO) != 0), quiet_(quiet) {}

  void clear_bar() const {
    if (!quiet_ && tty) std::fprintf(stderr, "\r\033[K");
  }

  train::RunHooks hooks(int first_generation) {
    train::RunHooks h;
    const int total_gens = options.generations - first_generation;
    h.on_episode = [this, first_generation, total_gens](int done, int total) {
      const int gen_done = generation - first_generation;
      const double fraction =
          total_gens > 0 ? (gen_done + static_cast<double>(done) / total) / total_gens : 1.0;
      char text[96];
      std::snprintf(text, sizeof text, "gen %d/%d episode %d/%d", generation + 1,
                    options.generations, done, total);
      progress.update(fraction, text);
    };
    h.on_generation = [this](const train::GenerationStats& g, const train::GenerationTiming& t) {
      generation = g.generation + 1;
      clear_bar();
      std::printf(
          "%s gen %3d (%d/%d)  episodes %6lld  best %7.2f m  mean %7.2f m  median %7.2f m  "
          "best speed %6.2f m/min  %5.2f ep/s  gen %5.1f s  eta %s\n",
          train::controller_name(options.controller).c_str(), g.generation, g.generation + 1,
          options.generations, static_cast<long long>(g.episodes), g.best_fitness_m,
          g.mean_fitness_m, g.median_fitness_m, g.best_speed_m_per_min, t.episodes_per_s, t.wall_s,
          duration_text(t.eta_s).c_str());
      std::fflush(stdout);
    };
    h.on_validation = [this](int done, int total) {
      char text[64];
      std::snprintf(text, sizeof text, "validation %d/%d", done, total);
      progress.update(static_cast<double>(done) / total, text);
    };
    h.on_warning = [this](const std::string& w) {
      clear_bar();
      std::fprintf(stderr, "superball train: warning: %s\n", w.c_str());
    };
    return h;
  }

  Progress progress;
  train::TrainOptions options;
  int generation = 0;
  bool tty;
  bool quiet_;
};

train::RunReport run_one(train::Trainer& trainer, const std::string& out_dir, const TrainArgs& a) {
  Display display(train::controller_name(trainer.options().controller), trainer.options(), a.quiet);
  display.generation = trainer.state().generations_done;
  const int threads = train::resolve_threads(a.threads);
  train::RunReport r =
      train::train_into(trainer, out_dir, threads, display.hooks(display.generation));
  display.progress.finish("");
  std::printf(
      "%s: %s (%s, validation %.2f m = %.2f m/min over %d episodes; %s %.2f m)\n"
      "%s: %lld episodes in %.1f s on %d threads = %.2f episodes/s (%.1f s with validation); "
      "outputs in %s\n",
      train::controller_name(trainer.options().controller).c_str(), r.result.string().c_str(),
      r.validation.chosen.name.c_str(), r.validation.chosen.fitness_m,
      r.validation.chosen.speed_m_per_min, trainer.options().validation_episodes,
      r.validation.other.name.c_str(), r.validation.other.fitness_m,
      train::controller_name(trainer.options().controller).c_str(),
      static_cast<long long>(r.episodes_run), r.training_wall_s, threads, r.episodes_per_s,
      r.wall_s, out_dir.c_str());
  const train::ValidationStops v = train::validation_stops(r.validation.chosen.episodes);
  if (v.measured) {
    int started = 0;
    int succeeded = 0;
    int gave_up = 0;
    for (const sim::RecoveryTally& t : v.recoveries) {
      started += t.started;
      succeeded += t.succeeded;
      gave_up += t.gave_up;
    }
    std::printf(
        "%s validation: %d of %d episodes with a stop longer than %.0f s (longest %.1f s), "
        "%.1f s in an unknown state, recoveries %d (%d succeeded, %d gave up)\n",
        r.validation.chosen.name.c_str(), v.episodes_with_long_stop,
        static_cast<int>(r.validation.chosen.episodes.size()), sim::kLongestAllowedStop_s,
        v.longest_without_state_change_s, v.unknown_state_s, started, succeeded, gave_up);
  }
  std::fflush(stdout);
  return r;
}

train::Trainer make_trainer(const TrainArgs& a, const CLI::App& cmd, train::ControllerKind kind,
                            const std::string& resume_dir) {
  if (resume_dir.empty()) return train::Trainer(resolve_options(a, kind));
  std::filesystem::path path = resume_dir;
  if (std::filesystem::is_directory(path)) path /= "checkpoint.json";
  train::Checkpoint c = train::load_checkpoint(path);
  if (c.options.controller != kind) {
    throw std::runtime_error(path.string() + " is a " +
                             train::controller_name(c.options.controller) + " run, not " +
                             train::controller_name(kind));
  }
  c.options.command += " && " + own_portable_command_line("superball train");
  if (cmd.count("--generations") > 0) c.options.generations = a.options.generations;
  train::Trainer trainer(c.options, c.state);
  return trainer;
}

void run_train(const TrainArgs& a, const CLI::App& cmd, const std::string& mode) {
  if (!a.resume_dir.empty()) refuse_with_resume(cmd);
  std::string out = a.out_dir;
  if (out.empty()) out = a.resume_dir;
  if (out.empty()) throw std::runtime_error("--out DIR is required (or --resume DIR)");

  if (mode != "compare") {
    const train::ControllerKind kind = train::parse_controller(mode);
    train::Trainer trainer = make_trainer(a, cmd, kind, a.resume_dir);
    run_one(trainer, out, a);
    return;
  }
  const std::filesystem::path dir = out;
  const std::filesystem::path resume = a.resume_dir;
  for (train::ControllerKind kind : {train::ControllerKind::kFlop, train::ControllerKind::kSine}) {
    const std::string name = train::controller_name(kind);
    train::Trainer trainer =
        make_trainer(a, cmd, kind, resume.empty() ? std::string() : (resume / name).string());
    run_one(trainer, (dir / name).string(), a);
  }
  const std::string why = train::plot_speed_curves(
      {{dir / "flop" / "curve.csv", train::speed_label(train::ControllerKind::kFlop)},
       {dir / "sine" / "curve.csv", train::speed_label(train::ControllerKind::kSine)}},
      dir / "compare.gp", dir / "compare.png",
      "Flop and roll vs the sine-wave baseline (cf. paper Fig. 4)", "m/min");
  if (!why.empty()) throw std::runtime_error("compare plot: " + why);
  std::printf("compare: %s (curves: %s, %s)\n", (dir / "compare.png").string().c_str(),
              (dir / "flop" / "curve.csv").string().c_str(),
              (dir / "sine" / "curve.csv").string().c_str());
}

}  // namespace

void register_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train", "evolve policies by cooperative coevolution: flop (default) | sine | compare");
  cmd->require_subcommand(0, 1);
  CLI::App* flop = cmd->add_subcommand("flop", "flop-and-roll pools, firmware in the loop");
  CLI::App* sine = cmd->add_subcommand("sine", "the open-loop sine-wave baseline");
  CLI::App* compare =
      cmd->add_subcommand("compare", "both, same episode budget, one plot (paper Fig. 4)");
  for (CLI::App* sub : {flop, sine, compare}) sub->fallthrough();

  train::TrainOptions& o = a->options;
  a->sim.add_to(*cmd);
  cmd->add_option("--out", a->out_dir, "output directory (checkpoint, curve, pool)");
  cmd->add_option("--resume", a->resume_dir, "continue the run in this directory");
  cmd->add_option("--controller", a->controller, "flop or sine (same as the subcommand)")
      ->check(CLI::IsMember({"flop", "sine"}));
  cmd->add_option("--generations", o.generations, "generations to reach")->capture_default_str();
  cmd->add_option("--teams", o.teams, "teams (episodes) per generation")->capture_default_str();
  cmd->add_option("--population", o.population, "members per population (one per role)")
      ->capture_default_str();
  cmd->add_option("--episode-s", o.episode.duration_s, "seconds of control per episode")
      ->capture_default_str();
  cmd->add_option("--settle-s", o.episode.settle_s, "seconds to settle before an episode")
      ->capture_default_str();
  cmd->add_option("--goal-distance", o.episode.goal_distance_m,
                  "goal distance (m), random direction")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "run seed")->capture_default_str();
  cmd->add_option("--sigma", o.sigma_fraction, "mutation sd, fraction of each gene's range")
      ->capture_default_str();
  cmd->add_option("--keep", o.keep_fraction, "fraction of each population kept")
      ->capture_default_str();
  cmd->add_option("--validation-episodes", o.validation_episodes, "episodes of final validation")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "worker threads (0: every core)")->capture_default_str();
  cmd->add_option("--terrain", a->terrain, "flat, incline or hills (random hill field per episode)")
      ->check(CLI::IsMember({"flat", "incline", "hills"}));
  cmd->add_option("--max-grade", a->max_grade, "hills: steepest slope; incline: its grade");
  cmd->add_option("--broken-muscle", a->broken_muscle,
                  "random: every episode breaks one cable at t=0")
      ->check(CLI::IsMember({"none", "random"}))
      ->capture_default_str();
  cmd->add_option("--motor-speed", a->motor_speed_mps, "motor rest-length speed (m/s)");
  cmd->add_flag("--jitter", o.episode.jitter,
                "flop: HIL's timing in every episode (board phases, late frames; as run --jitter)");
  cmd->add_flag("--randomise", o.episode.randomise,
                "flop: draw damping, stiffness, endcap masses, friction, sensor noise and the "
                "motor model per episode from the config's randomise ranges (validation stays "
                "nominal)");
  CLI::Option* penalise_stops =
      cmd->add_flag("--penalise-stops", o.episode.penalise_stops,
                    "flop: scale forward progress by the bound (--stop-penalty-bound, 5 s) / the "
                    "episode's longest stop when that is longer");
  cmd->add_option("--stop-penalty-bound", o.episode.stop_penalty_bound_s,
                  "flop: the stop --penalise-stops counts from (s)")
      ->capture_default_str()
      ->needs(penalise_stops);
  cmd->add_option("--from-pool", a->from_pool,
                  "flop: start every population around this pool's targets instead of at random")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--penalise-unknown", o.episode.penalise_unknown,
                "flop: scale forward progress by the square of the share of the episode every "
                "board named a face");
  cmd->add_flag("--penalise-over-stall", o.episode.penalise_over_stall,
                "flop (sine ignores it): scale progress by the share of the episode within the "
                "motors' stall tension");
  cmd->add_option("--sine-frequency", o.sine.shared_frequency_hz,
                  "sine: one shared frequency (Hz); 0: evolved per muscle")
      ->capture_default_str();
  cmd->add_option("--sine-max-amplitude", o.sine.max_amplitude_m, "sine: largest amplitude (m)")
      ->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "no progress bar");

  cmd->callback([a, cmd, flop, sine, compare] {
    a->max_grade_given = cmd->count("--max-grade") > 0;
    a->motor_speed_given = cmd->count("--motor-speed") > 0;
    std::string mode = flop->parsed()      ? "flop"
                       : sine->parsed()    ? "sine"
                       : compare->parsed() ? "compare"
                                           : "";
    if (!a->controller.empty()) {
      if (!mode.empty() && mode != a->controller) {
        throw std::runtime_error("--controller " + a->controller + " contradicts '" + mode + "'");
      }
      mode = a->controller;
    }
    if (mode.empty()) mode = "flop";
    try {
      run_train(*a, *cmd, mode);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  });
}

}  // namespace sb::cli
