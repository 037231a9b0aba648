// superball replay RUN_DIR [--out FILE.html] [--serve PORT]: a run as one self-contained 3D page.
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "tools/cli/commands.hpp"
#include "tools/replay/replay_data.hpp"
#include "tools/replay/replay_page.hpp"
#include "tools/replay/replay_serve.hpp"

namespace sb::cli {
namespace {

struct ReplayArgs {
  std::string run;
  std::string out;
  int port = 0;
};

void replay_command(const ReplayArgs& a) {
  const replay::RunFiles files = replay::find_run_files(a.run);
  const nlohmann::json data = replay::build_replay_data(files);
  const std::string html = replay::render_page(data);
  std::string out = a.out;
  if (out.empty() && a.port == 0)
    out = files.csv.substr(0, files.csv.rfind('/') + 1) + "replay.html";
  if (!out.empty()) {
    std::ofstream f(out, std::ios::binary);
    f << html;
    if (!f) throw std::runtime_error(out + ": cannot write the page");
    std::fprintf(stderr, "replay: %s (%zu rows, %zu markers, %.1f MB)\n", out.c_str(),
                 data["rows"].get<std::size_t>(), data["markers"].size(),
                 static_cast<double>(html.size()) / 1e6);
  }
  if (a.port != 0) replay::serve_page(html, a.port);
}

}  // namespace

void register_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "a run directory (run --trajectory, hil run --log-dir, the demo) as a 3D web page");
  cmd->add_option("run", args->run, "run directory holding trajectory.csv, or the CSV itself")
      ->required();
  cmd->add_option("--out", args->out, "write the page here (default: replay.html beside the CSV)");
  cmd->add_option("--serve", args->port, "serve the page on 127.0.0.1:PORT until interrupted")
      ->check(CLI::Range(1, 65535));
  cmd->callback([args] { replay_command(*args); });
}

}  // namespace sb::cli
