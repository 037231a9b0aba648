// superball: the host CLI. Every verb lives in its own cmd_*.cpp and registers itself here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "tools/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"superball: SUPERball simulation, hardware-in-the-loop, training and experiments"};
  app.require_subcommand(1);
  sb::cli::register_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "superball: error: %s\n", e.what());
    return 1;
  }
  return sb::cli::exit_code();
}
