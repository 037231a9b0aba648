// superball sim bench | episode: the bare virtual robot, without firmware.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "sim_hal/episode/episode.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/sim_options.hpp"

namespace sb::cli {
namespace {

struct BenchArgs {
  SimOptions sim;
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  bool json = false;
};

struct EpisodeArgs {
  SimOptions sim;
  double duration_s = 60.0;
  std::uint64_t seed = 1;
  bool json = false;
  std::string trajectory_path;
  double trajectory_rate_hz = 50.0;
};

void run_bench_command(const BenchArgs& a) {
  const sim::BenchResult r = sim::run_bench(a.sim.resolve(), a.duration_s, a.seed);
  if (a.json) {
    nlohmann::json j{{"us_per_step", r.us_per_step},
                     {"real_time_factor", r.real_time_factor},
                     {"steps", r.steps},
                     {"duration_s", a.duration_s}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%llu physics steps, %.2f us/step, %.1fx real time\n",
                static_cast<unsigned long long>(r.steps), r.us_per_step, r.real_time_factor);
  }
}

void run_episode_command(const EpisodeArgs& a) {
  const sim::EpisodeSummary s = sim::run_episode(a.sim.resolve(), a.seed, a.duration_s,
                                                 a.trajectory_path, a.trajectory_rate_hz);
  nlohmann::json j{
      {"duration_s", s.duration_s},
      {"settled", s.settled},
      {"start_com_m", {s.start_com_m.x, s.start_com_m.y, s.start_com_m.z}},
      {"final_com_m", {s.final_com_m.x, s.final_com_m.y, s.final_com_m.z}},
      {"displacement_m", s.displacement_m},
      {"mean_tension_N", s.mean_tension_N},
      {"max_tension_N", s.max_tension_N},
      {"face_down", s.face_down},
      {"contacts", s.contacts},
      {"rod_contacts", s.rod_contacts.contacts},
      {"min_rod_clearance_m", s.rod_contacts.min_clearance_m},
  };
  if (!a.trajectory_path.empty()) j["trajectory"] = a.trajectory_path;
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s\n", j.dump(2).c_str());
  }
}

}  // namespace

void register_sim_commands(CLI::App& app) {
  CLI::App* sim = app.add_subcommand("sim", "the bare virtual robot (no firmware)");
  sim->require_subcommand(1);

  auto bench = std::make_shared<BenchArgs>();
  CLI::App* b = sim->add_subcommand("bench", "physics throughput on a commanded 60 s episode");
  bench->sim.add_to(*b);
  b->add_option("--duration", bench->duration_s, "simulated seconds")->check(CLI::PositiveNumber);
  b->add_option("--seed", bench->seed, "seed of the random commands");
  b->add_flag("--json", bench->json, "print one JSON object");
  b->callback([bench] { run_bench_command(*bench); });

  auto episode = std::make_shared<EpisodeArgs>();
  CLI::App* e = sim->add_subcommand("episode", "drop, settle, then random muscle commands");
  episode->sim.add_to(*e);
  e->add_option("--duration", episode->duration_s, "commanded seconds")->check(CLI::PositiveNumber);
  e->add_option("--seed", episode->seed, "run seed");
  e->add_flag("--json", episode->json, "print one JSON object");
  e->add_option("--trajectory", episode->trajectory_path, "write the trajectory CSV here");
  e->add_option("--trajectory-rate", episode->trajectory_rate_hz, "trajectory rows per second")
      ->check(CLI::PositiveNumber);
  e->callback([episode] { run_episode_command(*episode); });
}

}  // namespace sb::cli
