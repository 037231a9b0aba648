#pragma once
// Registration of the CLI's verbs. A verb's callback may throw std::runtime_error: main prints it
// as one line and exits non-zero.
#include <CLI/CLI.hpp>

namespace sb::cli {

void register_all_commands(CLI::App& app);

void register_sim_commands(CLI::App& app);
void register_run_command(CLI::App& app);
void register_hil_command(CLI::App& app);
void register_train_command(CLI::App& app);
void register_keys_command(CLI::App& app);
void register_pool_command(CLI::App& app);
void register_upload_command(CLI::App& app);
void register_pools_command(CLI::App& app);
void register_signed_commands(CLI::App& app);  // activate, roll-back, clear-faults
void register_replay_command(CLI::App& app);   // tools/replay
void register_estop_command(CLI::App& app);    // a repeating stop source

// A verb that finished but must report failure (e.g. a check that did not pass) sets this.
void set_exit_code(int code);
int exit_code();

}  // namespace sb::cli
