#include "tools/cli/command_bus.hpp"

#include <array>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "hal/linux/monotonic_clock.hpp"

namespace sb::cli {

hal::SocketCanOpenResult open_command_port(const std::string& bus) {
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  const std::array<hal::CanFilter, 2> filters{{
      {fw::proto::make_can_id(fw::proto::MsgClass::kUploadReply, 0), fw::proto::kClassMask},
      {fw::proto::message(fw::proto::MsgId::kCommandReply).id_base(),
       static_cast<std::uint16_t>(fw::proto::kClassMask | 0x40u)},
  }};
  if (!opened.port->set_filters(filters)) {
    throw std::runtime_error(bus + ": refused the CAN filters");
  }
  return opened;
}

void SocketHostBus::send(const std::vector<hal::CanFrame>& frames) {
  if (frames.empty()) return;
  const hal::CanBatchResult r = port_.send_batch(frames, 20'000);
  if (r.status == hal::CanStatus::kDown) throw std::runtime_error(bus_ + ": interface went down");
  // Frames that did not fit are not resent here: the client's timeouts repeat the round.
}

bool SocketHostBus::poll(hal::CanFrame& out) {
  const hal::CanStatus st = port_.poll(out);
  if (st == hal::CanStatus::kDown) throw std::runtime_error(bus_ + ": interface went down");
  return st == hal::CanStatus::kOk;
}

std::uint64_t SocketHostBus::now_us() {
  return hal::monotonic_now_us();
}

void SocketHostBus::pause_ms(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

void add_robot_id_option(CLI::App* command, int& robot_id) {
  command
      ->add_option("--robot-id", robot_id,
                   "the robot meant (its boards' command.robot_id; default: the one every "
                   "addressed board names)")
      ->check(CLI::Range(0, 65'535));
}

upload::CommandSigner signer_of(const policies::KeyPair& key) {
  return [key](std::span<const std::uint8_t> m) { return policies::sign_message(m, key); };
}

void print_activation(const ActivationReport& r, bool json) {
  if (json) {
    nlohmann::json j;
    j["ok"] = r.ok;
    j["attempted"] = r.attempted;
    j["rolled_back"] = r.rolled_back;
    j["robot_id"] = r.robot_id;
    nlohmann::json boards = nlohmann::json::array();
    for (const ActivationBoard& b : r.boards) {
      boards.push_back({{"strut", b.strut}, {"ok", b.ok}, {"text", b.text}});
    }
    j["boards"] = boards;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  for (const ActivationBoard& b : r.boards) std::printf("strut %d: %s\n", b.strut, b.text.c_str());
  std::printf("activation: %s\n", r.ok           ? "every board runs the pool"
                                  : !r.attempted ? "not sent: nobody switched"
                                  : r.rolled_back
                                      ? "failed: the boards that switched were rolled back"
                                      : "failed: nobody switched");
}

}  // namespace sb::cli
