// superball estop --bus IFACE [--duration S] [--node N]: a stop source. It repeats the estop frame
// (stop = 1, its node as source_node) at the message table's period until SIGINT/SIGTERM or the
// duration ends, then stops sending. Stopping does not release the boards: they stay latched
// until `superball clear-faults`, which they refuse while this (or any) source still repeats
// (firmware/safety/estop_latch.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>

#include "firmware/protocol/message_table.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/hil_stop_signal.hpp"

namespace sb::cli {
namespace {

struct EstopArgs {
  std::string bus;
  double duration_s = 0.0;  // 0: until stopped
  int node = fw::proto::kHostNode;
};

void run_estop(const EstopArgs& a) {
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(a.bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  // Sends only: it hears no more than the estop frames (never read; the kernel drops what
  // overflows), not the bus's 30 % load.
  const hal::CanFilter only_estop{fw::proto::message(fw::proto::MsgId::kEstop).can_id(0),
                                  hal::kMaxStandardId};
  if (!opened.port->set_filters(std::span(&only_estop, 1))) {
    throw std::runtime_error(a.bus + ": refused the CAN filters");
  }
  install_hil_stop_handlers();
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::microseconds(fw::kEstopRepeatPeriod_us);
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(a.duration_s));
  std::fprintf(stderr, "estop: asserting on %s as node %d, every %u ms\n", a.bus.c_str(), a.node,
               static_cast<unsigned>(fw::kEstopRepeatPeriod_us / 1000u));
  unsigned long sent = 0;
  unsigned long failed = 0;
  std::uint8_t sequence = 0;
  auto next = start;
  while (!hil_stop_requested().load(std::memory_order_relaxed)) {
    if (a.duration_s > 0.0 && Clock::now() >= end) break;
    hal::CanFrame frame;
    const fw::proto::EstopMsg msg{
        .stop = true, .sequence = sequence, .source_node = static_cast<std::uint8_t>(a.node)};
    if (!fw::proto::encode(msg, frame)) throw std::runtime_error("cannot encode the estop frame");
    const hal::CanStatus st = opened.port->send(frame, 10'000);
    if (st == hal::CanStatus::kDown) throw std::runtime_error(a.bus + ": interface went down");
    if (st == hal::CanStatus::kOk) {
      ++sent;
    } else {
      ++failed;  // the next repeat is due within a period; a source keeps asserting
    }
    sequence = static_cast<std::uint8_t>(sequence + 1u);
    next += period;
    // Short sleeps, so SIGINT ends the assertion within a few ms.
    while (Clock::now() < next && !hil_stop_requested().load(std::memory_order_relaxed)) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(next - Clock::now(), std::chrono::milliseconds(5)));
    }
  }
  const double asserted_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf(
      "estop: sent %lu frames (%lu failed) over %.2f s; stopped asserting. The boards stay "
      "latched until superball clear-faults\n",
      sent, failed, asserted_s);
  if (sent == 0) set_exit_code(1);
}

}  // namespace

void register_estop_command(CLI::App& app) {
  auto a = std::make_shared<EstopArgs>();
  CLI::App* c = app.add_subcommand(
      "estop", "assert an emergency stop: repeat the estop frame until SIGINT or --duration");
  c->add_option("--bus", a->bus, "CAN interface (can0, vcan0)")->required();
  c->add_option("--duration", a->duration_s, "seconds to assert (default: until SIGINT)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--node", a->node, "source_node the frames carry (default: the host, 10)")
      ->check(CLI::Range(0, static_cast<int>(fw::kEstopSourceFirstReserved) - 1));
  c->callback([a] { run_estop(*a); });
}

}  // namespace sb::cli
