#pragma once
// The signed commands on a real CAN interface, shared by `superball activate`, `roll-back`,
// `clear-faults` and `upload --activate`: tools/upload/activation.hpp over a SocketCAN port,
// signed with the robot's secret key, and the per-board report.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/command/command_codes.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "policies/pool_signing.hpp"
#include "tools/upload/activation.hpp"

namespace CLI {
class App;
}

namespace sb::cli {

using upload::ActivationBoard;
using upload::ActivationReport;

// A port that hears the boards' upload replies (class 8: pool_slot, upload_ack/abort) and command
// replies (class 9, nodes 64..); throws on failure.
hal::SocketCanOpenResult open_command_port(const std::string& bus);

// upload::HostBus on a SocketCAN port; a bus that goes down throws.
class SocketHostBus final : public upload::HostBus {
 public:
  SocketHostBus(hal::SocketCanPort& port, std::string bus) : port_(port), bus_(std::move(bus)) {}
  void send(const std::vector<hal::CanFrame>& frames) override;
  bool poll(hal::CanFrame& out) override;
  std::uint64_t now_us() override;
  void pause_ms(int ms) override;

 private:
  hal::SocketCanPort& port_;
  std::string bus_;
};

upload::CommandSigner signer_of(const policies::KeyPair& key);

// --robot-id N: the robot meant (its boards' command.robot_id); a board of another is not asked.
void add_robot_id_option(CLI::App* command, int& robot_id);

// One line per board and a verdict, or JSON (superball activate, upload --activate).
void print_activation(const ActivationReport& r, bool json);

}  // namespace sb::cli
