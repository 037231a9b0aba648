// superball activate | roll-back | clear-faults: the signed commands over CAN
// (firmware/command/command_server.hpp; tools/cli/command_bus.hpp). Each is signed with the
// robot's secret key (--sign-key DIR, a `keys generate` directory) over the robot's id and each
// board's fresh challenge, so a recorded command cannot be replayed. One line per board; a
// non-zero exit unless every addressed board carried it out.
//
//   activate --bus IFACE POOL     all or none: only when every board holds POOL's version and
//                                 CRC (uploaded before); a board that then fails undoes it
//   roll-back --bus IFACE         back to the slot active before (or the built-in pool);
//                                 --builtin: straight to the built-in pool
//   clear-faults --bus IFACE      releases the e-stop latch and the fault history
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "policies/pool_file.hpp"
#include "policies/pool_signing.hpp"
#include "tools/cli/command_bus.hpp"
#include "tools/cli/commands.hpp"

namespace sb::cli {
namespace {

struct CommandArgs {
  std::string bus;
  std::string sign_key;
  std::string pool;
  std::vector<int> struts{0, 1, 2, 3, 4, 5};
  int session = fw::proto::kHostNode;
  int robot_id = upload::kAnyRobot;
  bool builtin = false;
  bool json = false;
};

upload::CommandClientConfig client_config(const CommandArgs& a) {
  return upload::CommandClientConfig{.session = a.session, .robot_id = a.robot_id};
}

void print_results(const CommandArgs& a, const char* what,
                   const std::vector<upload::CommandBoardResult>& results) {
  bool ok = true;
  for (const upload::CommandBoardResult& r : results) ok = ok && r.done();
  if (a.json) {
    nlohmann::json j;
    j["command"] = what;
    j["ok"] = ok;
    nlohmann::json boards = nlohmann::json::array();
    for (const upload::CommandBoardResult& r : results) {
      boards.push_back({{"strut", r.strut},
                        {"ok", r.done()},
                        {"result", fw::command::to_string(r.result)},
                        {"robot_id", r.robot_id},
                        {"text", upload::describe(r)}});
    }
    j["boards"] = boards;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const upload::CommandBoardResult& r : results) {
      std::printf("strut %d: %s\n", r.strut, upload::describe(r).c_str());
    }
  }
  if (!ok) set_exit_code(1);
}

void run_simple(const CommandArgs& a, fw::command::Command c) {
  const policies::KeyPair key = policies::read_key_pair(a.sign_key);
  hal::SocketCanOpenResult opened = open_command_port(a.bus);
  SocketHostBus bus(*opened.port, a.bus);
  print_results(a, fw::command::to_string(c),
                upload::run_command(bus, c, 0, 0, a.struts, signer_of(key), client_config(a)));
}

}  // namespace

void register_signed_commands(CLI::App& app) {
  const auto common = [](CLI::App* c, CommandArgs& a) {
    c->add_option("--bus", a.bus, "CAN interface (can0, vcan0)")->required();
    c->add_option("--sign-key", a.sign_key,
                  "key directory with the robot's secret key (superball keys generate)")
        ->required()
        ->check(CLI::ExistingDirectory);
    c->add_option("--struts", a.struts, "boards addressed (default: all six)")
        ->delimiter(',')
        ->check(CLI::Range(0, 5));
    c->add_option("--session", a.session, "this host's node id on the bus")
        ->check(CLI::Range(0, fw::proto::kUploadSessions - 1));
    add_robot_id_option(c, a.robot_id);
    c->add_flag("--json", a.json, "print the result as JSON");
  };

  auto act = std::make_shared<CommandArgs>();
  CLI::App* a = app.add_subcommand(
      "activate", "run an uploaded pool on every board, all or none (signed command)");
  a->add_option("POOL", act->pool, "the pool file uploaded before")
      ->required()
      ->check(CLI::ExistingFile);
  common(a, *act);
  a->callback([act] {
    const policies::PoolFile file = policies::read_pool_file(act->pool);
    const policies::KeyPair key = policies::read_key_pair(act->sign_key);
    hal::SocketCanOpenResult opened = open_command_port(act->bus);
    SocketHostBus bus(*opened.port, act->bus);
    const ActivationReport r = upload::activate_all_or_none(
        bus, file.pool.version, file.pool.crc32, act->struts, signer_of(key), client_config(*act));
    print_activation(r, act->json);
    if (!r.ok) set_exit_code(1);
  });

  auto back = std::make_shared<CommandArgs>();
  CLI::App* b = app.add_subcommand("roll-back",
                                   "back to the pool active before, or --builtin (signed command)");
  b->add_flag("--builtin", back->builtin, "to the built-in pool instead");
  common(b, *back);
  b->callback([back] {
    run_simple(*back,
               back->builtin ? fw::command::Command::kBuiltin : fw::command::Command::kRollBack);
  });

  auto clear = std::make_shared<CommandArgs>();
  CLI::App* c = app.add_subcommand(
      "clear-faults", "release the boards' e-stop latch and fault history (signed command)");
  common(c, *clear);
  c->callback([clear] { run_simple(*clear, fw::command::Command::kClearFaults); });
}

}  // namespace sb::cli
