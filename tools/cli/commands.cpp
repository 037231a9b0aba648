#include "tools/cli/commands.hpp"

namespace sb::cli {
namespace {
int g_exit_code = 0;
}

void set_exit_code(int code) {
  g_exit_code = code;
}
int exit_code() {
  return g_exit_code;
}

void register_all_commands(CLI::App& app) {
  register_sim_commands(app);
  register_run_command(app);
  register_hil_command(app);
  register_train_command(app);
  register_keys_command(app);
  register_pool_command(app);
  register_upload_command(app);
  register_pools_command(app);
  register_signed_commands(app);
  register_replay_command(app);
  register_estop_command(app);
}

}  // namespace sb::cli
