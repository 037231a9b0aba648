#include "tools/train/checkpoint.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace sb::train {
namespace {

constexpr const char* kFormat = "superball-train-checkpoint/1";

using json = nlohmann::ordered_json;

json team_json(const TeamGenes& genes) {
  json out = json::array();
  for (const auto& g : genes) out.push_back(g);
  return out;
}

TeamGenes team_from_json(const json& j) {
  TeamGenes out;
  for (const auto& g : j) out.push_back(g.get<std::vector<double>>());
  return out;
}

}  // namespace

std::string checkpoint_json(const TrainOptions& options, const TrainState& state) {
  json pops = json::array();
  for (const Population& pop : state.populations) {
    json members = json::array();
    for (const Member& m : pop) members.push_back({{"genes", m.genes}, {"history", m.history}});
    pops.push_back(std::move(members));
  }
  json curve = json::array();
  for (const GenerationStats& g : state.curve) {
    curve.push_back({{"generation", g.generation},
                     {"episodes", g.episodes},
                     {"best_fitness_m", g.best_fitness_m},
                     {"mean_fitness_m", g.mean_fitness_m},
                     {"median_fitness_m", g.median_fitness_m},
                     {"best_speed_m_per_min", g.best_speed_m_per_min}});
  }
  json best = nullptr;
  if (state.best_seen.generation >= 0) {
    best = {{"generation", state.best_seen.generation},
            {"team", state.best_seen.team},
            {"fitness_m", state.best_seen.fitness_m},
            {"genes", team_json(state.best_seen.genes)}};
  }
  const json j{{"format", kFormat},
               {"generations_done", state.generations_done},
               {"options", json::parse(to_json_text(options))},
               {"rng", state.rng.state_text()},
               {"curve", std::move(curve)},
               {"best_seen", std::move(best)},
               {"populations", std::move(pops)}};
  return j.dump(1) + "\n";
}

Checkpoint parse_checkpoint(const std::string& json_text, const std::string& source) {
  try {
    const json j = json::parse(json_text);
    if (j.at("format") != kFormat) {
      throw std::runtime_error("format is not " + std::string(kFormat));
    }
    Checkpoint c;
    c.options = parse_train_options(j.at("options").dump());
    TrainState& s = c.state;
    s.generations_done = j.at("generations_done").get<int>();
    s.rng.set_state_text(j.at("rng").get<std::string>());
    for (const json& g : j.at("curve")) {
      s.curve.push_back({.generation = g.at("generation").get<int>(),
                         .episodes = g.at("episodes").get<std::int64_t>(),
                         .best_fitness_m = g.at("best_fitness_m").get<double>(),
                         .mean_fitness_m = g.at("mean_fitness_m").get<double>(),
                         .median_fitness_m = g.at("median_fitness_m").get<double>(),
                         .best_speed_m_per_min = g.at("best_speed_m_per_min").get<double>()});
    }
    const json& best = j.at("best_seen");
    if (!best.is_null()) {
      s.best_seen.generation = best.at("generation").get<int>();
      s.best_seen.team = best.at("team").get<int>();
      s.best_seen.fitness_m = best.at("fitness_m").get<double>();
      s.best_seen.genes = team_from_json(best.at("genes"));
    }
    for (const json& pop : j.at("populations")) {
      Population p;
      for (const json& m : pop) {
        p.push_back(
            {m.at("genes").get<std::vector<double>>(), m.at("history").get<std::vector<double>>()});
      }
      s.populations.push_back(std::move(p));
    }
    return c;
  } catch (const std::exception& e) {
    throw std::runtime_error(source + ": not a usable checkpoint: " + e.what());
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

void save_checkpoint(const std::filesystem::path& path, const TrainOptions& options,
                     const TrainState& state) {
  write_file_atomically(path, checkpoint_json(options, state));
}

Checkpoint load_checkpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the checkpoint");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_checkpoint(text.str(), path.string());
}

}  // namespace sb::train
