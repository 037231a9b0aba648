#pragma once
// Signed commands and all-or-none activation over any host transport (tools/cli/command_bus.hpp
// puts SocketCAN under it; tests an in-process bus with the boards stepping behind it).
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/command/command_codes.hpp"
#include "hal/can_frame.hpp"
#include "tools/upload/command_client.hpp"

namespace sb::upload {

// The host's side of a bus: frames out, frames in, a clock, and a pause in which the boards run.
class HostBus {
 public:
  virtual ~HostBus() = default;
  virtual void send(const std::vector<hal::CanFrame>& frames) = 0;
  virtual bool poll(hal::CanFrame& out) = 0;
  virtual std::uint64_t now_us() = 0;
  virtual void pause_ms(int ms) = 0;
};

// One command to `struts`, to the end (every wait bounded by the client).
std::vector<CommandBoardResult> run_command(HostBus& bus, fw::command::Command command,
                                            std::uint32_t pool_version, std::uint32_t pool_crc32,
                                            const std::vector<int>& struts,
                                            const CommandSigner& signer,
                                            const CommandClientConfig& config);

struct HeldReport {
  int strut = 0;
  bool holds = false;
  std::string why;  // when not: "silent to pool_query", "does not hold version ... (slot 0: ...)"
};

// Asks `struts` (pool_query) whether a store slot holds a pool the board accepts with that
// version (low 24 bits, what pool_slot carries) and CRC-32; listens for wait_ms.
std::vector<HeldReport> check_held(HostBus& bus, std::uint32_t pool_version,
                                   std::uint32_t pool_crc32, const std::vector<int>& struts,
                                   int session, int wait_ms = 300);

struct ActivationBoard {
  int strut = 0;
  bool ok = false;
  std::string text;  // "activated", "already active", "does not hold ...", "refused: ..."
};

struct ActivationReport {
  bool ok = false;           // every board runs the pool now
  bool attempted = false;    // the activation was sent (every board held the pool)
  bool rolled_back = false;  // some boards had switched and were switched back
  int robot_id = kAnyRobot;  // the robot the activation was signed for
  std::vector<ActivationBoard> boards;
};

// All or none: activates only when every addressed board holds the exact version and CRC; if a
// board then refuses or stays silent, the boards that switched are rolled back, so none runs
// the new pool.
ActivationReport activate_all_or_none(HostBus& bus, std::uint32_t pool_version,
                                      std::uint32_t pool_crc32, const std::vector<int>& struts,
                                      const CommandSigner& signer,
                                      const CommandClientConfig& config);

}  // namespace sb::upload
