// superball pools --bus IFACE [--json]: what every board runs and what its two store slots hold
// (pool_query / pool_slot, firmware/upload/upload_server.hpp; the running pool from the status
// frames), and whether the robot's pools are synchronised: all six boards answer, run the same
// pool (version and CRC as the status frame carries them) and none reports the pool fault. Exits
// non-zero when they are not, so a script can wait for it. Per slot it shows the signer (which of
// the board's trusted keys, and the first 3 bytes of its id) and the first 4 characters of the
// origin kind: what one pool_slot_origin frame carries; the full provenance is in the pool file.
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/safety/fault_word.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "tools/cli/commands.hpp"

namespace sb::cli {
namespace {

constexpr int kBoards = 6;

struct PoolsArgs {
  std::string bus;
  int session = fw::proto::kHostNode;
  int wait_ms = 300;
  bool json = false;
};

struct BoardView {
  std::optional<fw::proto::StrutStatusMsg> status;
  std::array<std::optional<fw::proto::PoolSlotMsg>, 2> slots{};
  std::array<std::optional<fw::proto::PoolSlotOriginMsg>, 2> origins{};
};

const char* signer_name(fw::proto::SlotSigner s) {
  switch (s) {
    case fw::proto::SlotSigner::kNone:
      return "none";
    case fw::proto::SlotSigner::kRobotKey:
      return "robot_key";
    case fw::proto::SlotSigner::kRotatedKey:
      return "rotated_key";
    case fw::proto::SlotSigner::kOther:
      return "other";
  }
  return "?";
}

std::string signer_id_hex(const fw::proto::PoolSlotOriginMsg& o) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x", o.signer_id[0], o.signer_id[1], o.signer_id[2]);
  return buf;
}

std::string origin_text(const fw::proto::PoolSlotOriginMsg& o) {
  std::string t;
  for (char c : o.origin) {
    if (c == '\0') break;
    t += (c >= 0x20 && c <= 0x7E) ? c : '?';
  }
  return t;
}

const char* role_name(fw::proto::SlotRole r) {
  switch (r) {
    case fw::proto::SlotRole::kInactive:
      return "inactive";
    case fw::proto::SlotRole::kActive:
      return "active";
    case fw::proto::SlotRole::kPrevious:
      return "previous";
  }
  return "?";
}

// The slot the board runs: the active one, when it is valid and is what the status frame names.
int running_slot(const BoardView& b) {
  if (!b.status) return -1;
  for (int k = 0; k < 2; ++k) {
    const auto& s = b.slots[k];
    if (s && s->role == fw::proto::SlotRole::kActive &&
        s->state == static_cast<std::uint8_t>(fw::PoolError::kOk) &&
        (s->pool_version & 0xFFFFu) == b.status->pool_version &&
        (s->pool_crc32 & 0xFFu) == b.status->pool_crc8) {
      return k;
    }
  }
  return -1;
}

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*x", digits, v);
  return buf;
}

void run_pools(const PoolsArgs& a) {
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(a.bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  hal::SocketCanPort& port = *opened.port;
  const std::array<hal::CanFilter, 2> filters{{
      {fw::proto::make_can_id(fw::proto::MsgClass::kUploadReply, 0), fw::proto::kClassMask},
      {fw::proto::make_can_id(fw::proto::MsgClass::kStrutStatus, 0), fw::proto::kClassMask},
  }};
  if (!port.set_filters(filters)) throw std::runtime_error(a.bus + ": refused the CAN filters");
  hal::CanFrame query;
  fw::proto::encode(fw::proto::PoolQueryMsg{.session = a.session, .targets = 0x3F}, query);
  if (port.send(query, 20'000) != hal::CanStatus::kOk) {
    throw std::runtime_error(a.bus + ": could not send pool_query");
  }

  std::array<BoardView, kBoards> boards{};
  const std::uint64_t end_us =
      hal::monotonic_now_us() + static_cast<std::uint64_t>(a.wait_ms) * 1000u;
  while (hal::monotonic_now_us() < end_us) {
    hal::CanFrame f;
    while (port.poll(f) == hal::CanStatus::kOk) {
      fw::proto::StrutStatusMsg st;
      fw::proto::PoolSlotMsg slot;
      fw::proto::PoolSlotOriginMsg origin;
      if (fw::proto::decode(f, st) && st.strut >= 0 && st.strut < kBoards) {
        boards[st.strut].status = st;
      } else if (fw::proto::decode(f, slot) && slot.strut >= 0 && slot.strut < kBoards &&
                 slot.slot < 2) {
        boards[slot.strut].slots[slot.slot] = slot;
      } else if (fw::proto::decode(f, origin) && origin.strut >= 0 && origin.strut < kBoards &&
                 origin.slot < 2) {
        boards[origin.strut].origins[origin.slot] = origin;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  // Synchronised: six boards, one pool, no pool fault.
  std::string why;
  const BoardView* first = nullptr;
  for (int r = 0; r < kBoards && why.empty(); ++r) {
    const BoardView& b = boards[r];
    if (!b.status) {
      why = "strut " + std::to_string(r) + " sent no status frame";
    } else if ((b.status->fault_word & fw::kFaultPoolInvalid) != 0) {
      why = "strut " + std::to_string(r) + " reports the pool fault";
    } else if (first == nullptr) {
      first = &b;
    } else if (b.status->pool_version != first->status->pool_version ||
               b.status->pool_crc8 != first->status->pool_crc8) {
      why = "strut " + std::to_string(r) + " runs another pool";
    }
  }
  const bool synchronised = why.empty();

  if (a.json) {
    nlohmann::json j;
    j["bus"] = a.bus;
    j["synchronised"] = synchronised;
    if (!synchronised) j["why"] = why;
    nlohmann::json list = nlohmann::json::array();
    for (int r = 0; r < kBoards; ++r) {
      const BoardView& b = boards[r];
      nlohmann::json jb{{"strut", r}, {"answered", b.status.has_value()}};
      if (b.status) {
        const int k = running_slot(b);
        jb["running"] = {{"version_low16", b.status->pool_version},
                         {"crc8", b.status->pool_crc8},
                         {"source", k >= 0 ? "store" : "builtin"},
                         {"slot", k},
                         {"pool_fault", (b.status->fault_word & fw::kFaultPoolInvalid) != 0}};
      }
      nlohmann::json slots = nlohmann::json::array();
      for (int k = 0; k < 2; ++k) {
        const auto& s = b.slots[k];
        if (!s) {
          slots.push_back(nullptr);
          continue;
        }
        nlohmann::json js{{"slot", k},
                          {"role", role_name(s->role)},
                          {"state", fw::to_string(static_cast<fw::PoolError>(s->state))},
                          {"valid", s->state == static_cast<std::uint8_t>(fw::PoolError::kOk)},
                          {"version_low24", s->pool_version},
                          {"crc32", s->pool_crc32}};
        if (const auto& o = b.origins[k]) {
          js["signer"] = signer_name(o->signer);
          js["signer_id"] = signer_id_hex(*o);
          js["origin"] = origin_text(*o);
        }
        slots.push_back(js);
      }
      jb["slots"] = slots;
      list.push_back(jb);
    }
    j["boards"] = list;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (int r = 0; r < kBoards; ++r) {
      const BoardView& b = boards[r];
      if (!b.status) {
        std::printf("strut %d: silent\n", r);
        continue;
      }
      const int k = running_slot(b);
      std::printf("strut %d: runs version %u (low 16 bits) crc8 %s from %s%s\n", r,
                  b.status->pool_version, hex(b.status->pool_crc8, 2).c_str(),
                  k >= 0 ? ("store slot " + std::to_string(k)).c_str() : "the built-in pool",
                  (b.status->fault_word & fw::kFaultPoolInvalid) != 0 ? ", POOL FAULT" : "");
      for (int s = 0; s < 2; ++s) {
        const auto& slot = b.slots[s];
        if (!slot) {
          std::printf("  slot %d: no answer\n", s);
        } else if (slot->state == static_cast<std::uint8_t>(fw::PoolError::kEmpty)) {
          std::printf("  slot %d: %s, empty\n", s, role_name(slot->role));
        } else {
          std::string origin;
          if (const auto& o = b.origins[s]) {
            origin = std::string(", signed by ") + signer_name(o->signer) + " " +
                     signer_id_hex(*o) + ", origin \"" + origin_text(*o) + "\"";
          }
          std::printf("  slot %d: %s, version %u crc32 %s, %s%s\n", s, role_name(slot->role),
                      slot->pool_version, hex(slot->pool_crc32, 8).c_str(),
                      fw::to_string(static_cast<fw::PoolError>(slot->state)), origin.c_str());
        }
      }
    }
    std::printf("synchronised: %s\n", synchronised ? "yes" : ("no: " + why).c_str());
  }
  if (!synchronised) set_exit_code(1);
}

}  // namespace

void register_pools_command(CLI::App& app) {
  auto args = std::make_shared<PoolsArgs>();
  CLI::App* c = app.add_subcommand(
      "pools", "what every board runs and holds in its store, and whether they agree");
  c->add_option("--bus", args->bus, "CAN interface (can0, vcan0)")->required();
  c->add_option("--session", args->session, "this host's node id on the bus")
      ->check(CLI::Range(0, fw::proto::kUploadSessions - 1));
  c->add_option("--wait-ms", args->wait_ms, "how long to listen for the answers (default 300)")
      ->check(CLI::Range(50, 10'000));
  c->add_flag("--json", args->json, "print the result as JSON");
  c->callback([args] { run_pools(*args); });
}

}  // namespace sb::cli
