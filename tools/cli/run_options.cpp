#include "tools/cli/run_options.hpp"

#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "firmware/app/config_file.hpp"
#include "firmware/topology/geometry.hpp"
#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "tools/cli/kill_spec.hpp"

namespace sb::cli {

std::vector<sim::Target> parse_targets(const std::string& text) {
  std::vector<sim::Target> out;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ';')) {
    sim::Target t;
    char comma = 0;
    std::stringstream one(item);
    if (!(one >> t.x_m >> comma >> t.y_m) || comma != ',' || !(one >> std::ws).eof()) {
      throw std::runtime_error("target '" + item + "' is not X,Y in metres");
    }
    out.push_back(t);
  }
  if (out.empty()) throw std::runtime_error("no target given");
  return out;
}

void ClosedLoopOptions::add_to(CLI::App& cmd) {
  sim.add_to(cmd);
  cmd.add_option("--pool", pool_path, "policy pool file; default: the one compiled into strut-fw")
      ->check(CLI::ExistingFile);
  cmd.add_option("--firmware-config", firmware_config_path,
                 "strut-fw --config file (key = value lines) for all six boards; default: the "
                 "firmware's defaults")
      ->check(CLI::ExistingFile);
  cmd.add_option("--goal,--targets", targets, "target(s) in metres: X,Y or X,Y;X,Y;...");
  cmd.add_option("--duration", duration_s, "seconds of closed-loop control")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--settle", settle_s, "seconds to settle before the boards start");
  cmd.add_option("--reach-radius", reach_radius_m, "a target is reached this close (m)");
  cmd.add_option("--seed", seed, "run seed");
  cmd.add_option("--start-face", start_face,
                 "face down at the start (0-" + std::to_string(topo::kFaces - 1) + ")")
      ->check(CLI::Range(0, topo::kFaces - 1));
  cmd.add_option("--yaw", yaw_rad, "start yaw about the vertical (rad)")
      ->each([this](const std::string&) { yaw_given = true; });
  cmd.add_option("--bus-drop", drop_probability, "probability that a bus frame is lost")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--bus-delay", late_probability,
                 "probability that a bus frame arrives one cycle late")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_flag("--jitter", jitter,
               "HIL's timing, seeded: each board at its own phase in the cycle, frames reaching "
               "boards stepped later at once, a small share a cycle late (unless --bus-delay)");
  cmd.add_option("--kill", kills,
                 "stop a board at T s of run time, restart it at RESTART_T: STRUT@T[-RESTART_T]");
}

namespace {

// The board's own reader and checks, so a file a run accepts is one strut-fw accepts.
fw::FirmwareConfig read_firmware_config(const std::string& path) {
  fw::FirmwareConfig config;
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* log = open_memstream(&text, &size);
  if (log == nullptr) throw std::runtime_error("cannot collect the config reader's messages");
  const int bad = fw::app::read_config_file(path.c_str(), config, log);
  std::fclose(log);
  const std::unique_ptr<char, decltype(&std::free)> owned(text, &std::free);
  if (bad > 0) {
    std::string why(text, size);
    while (!why.empty() && why.back() == '\n') why.pop_back();
    throw std::runtime_error(why);
  }
  return config;
}

}  // namespace

sim::RunOptions ClosedLoopOptions::resolve() const {
  sim::RunOptions o;
  if (!firmware_config_path.empty()) o.firmware = read_firmware_config(firmware_config_path);
  o.sim = sim.resolve();
  if (start_face >= 0) o.sim.start.face_down = start_face;
  if (yaw_given) o.sim.start.yaw_rad = yaw_rad;
  o.pool = pool_path.empty() ? policies::kBuiltinPool : policies::load_pool_file(pool_path);
  o.targets = parse_targets(targets);
  o.duration_s = duration_s;
  o.settle_s = settle_s;
  o.reach_radius_m = reach_radius_m;
  o.seed = seed;
  o.bus_faults.drop_probability = drop_probability;
  o.bus_faults.late_probability = late_probability;
  if (jitter) sim::apply_jitter(o);
  for (const std::string& k : kills) o.kills.push_back(parse_kill_spec(k));
  return o;
}

}  // namespace sb::cli
