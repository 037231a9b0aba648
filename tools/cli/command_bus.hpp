#pragma once
// The signed commands on a real CAN interface, shared by `superball activate`, `roll-back`,
// `clear-faults` and `upload --activate`: the CommandClient run over a SocketCAN port, the check
// that every addressed board holds a pool (pool_query), and activation all or none.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/command/command_codes.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "policies/pool_signing.hpp"
#include "tools/upload/command_client.hpp"

namespace sb::cli {

// A port that hears the boards' upload replies (class 8: pool_slot, upload_ack/abort) and command
// replies (class 9, nodes 64..); throws on failure.
hal::SocketCanOpenResult open_command_port(const std::string& bus);

// One command to `struts`, to the end (every wait bounded by the client).
std::vector<upload::CommandBoardResult> run_command(
    hal::SocketCanPort& port, const std::string& bus, fw::command::Command command,
    std::uint32_t pool_version, std::uint32_t pool_crc32, const std::vector<int>& struts,
    const policies::KeyPair& key, int session);

struct HeldReport {
  int strut = 0;
  bool holds = false;
  std::string why;  // when not: "silent", "holds version 7 crc32 0x... in slot 0 (active), ..."
};

// Asks `struts` (pool_query) whether a store slot holds a pool the board accepts with that
// version (low 24 bits, what pool_slot carries) and CRC-32.
std::vector<HeldReport> check_held(hal::SocketCanPort& port, const std::string& bus,
                                   std::uint32_t pool_version, std::uint32_t pool_crc32,
                                   const std::vector<int>& struts, int session, int wait_ms = 300);

struct ActivationBoard {
  int strut = 0;
  bool ok = false;
  std::string text;  // "activated", "already active", "does not hold ...", "refused: ..."
};

struct ActivationReport {
  bool ok = false;            // every board runs the pool now
  bool attempted = false;     // the activation was sent (every board held the pool)
  bool rolled_back = false;   // some boards had switched and were switched back
  std::uint32_t counter = 0;  // of the activation
  std::vector<ActivationBoard> boards;
};

// All or none: activates only when every addressed board holds the exact version and CRC; if a
// board then refuses or stays silent, the boards that switched are rolled back, so none runs
// the new pool.
ActivationReport activate_all_or_none(hal::SocketCanPort& port, const std::string& bus,
                                      std::uint32_t pool_version, std::uint32_t pool_crc32,
                                      const std::vector<int>& struts, const policies::KeyPair& key,
                                      int session);

// One line per board and a verdict, or JSON (superball activate, upload --activate).
void print_activation(const ActivationReport& r, bool json);

}  // namespace sb::cli
