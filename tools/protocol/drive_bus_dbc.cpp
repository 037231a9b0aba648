#include "tools/protocol/drive_bus_dbc.hpp"

#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/config.hpp"
#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "tools/protocol/dbc_text.hpp"

namespace sb::protocol {
namespace {

namespace co = fw::canopen;
namespace ds = fw::cia402;

constexpr const char* kBoard = "strut_board";

using Sig = DriveBusSignal;
using Msg = DriveBusFrame;

std::string drive_name(int k) {
  return "drive" + std::to_string(ds::drive_node_id(k));
}

std::vector<std::string> nodes() {
  std::vector<std::string> n{kBoard};
  for (int k = 0; k < ds::kDrivesPerBus; ++k) n.push_back(drive_name(k));
  return n;
}

template <std::size_t N>
std::vector<Sig> pdo_signals(const std::array<ds::PdoEntry, N>& map) {
  std::vector<Sig> out;
  int bit = 0;
  for (const ds::PdoEntry& e : map) {
    char comment[64];
    std::snprintf(comment, sizeof comment, "object 0x%04X:%02X", e.index, e.sub);
    out.push_back({e.name, bit, e.bits, e.is_signed, "", comment});
    bit += e.bits;
  }
  return out;
}

std::vector<Sig> sdo_signals() {
  return {{"command", 0, 8, false, "", "command specifier (bits 7-5) and flags"},
          {"index", 8, 16, false, "", "object index"},
          {"subindex", 24, 8, false, "", "object sub-index"},
          {"data", 32, 32, false, "", "expedited data, size, or abort code"}};
}

std::string all_drives() {
  std::vector<std::string> d;
  for (int k = 0; k < ds::kDrivesPerBus; ++k) d.push_back(drive_name(k));
  return dbc_joined(d, ",");
}

}  // namespace

std::vector<Msg> drive_bus_frames() {
  const int cycle_ms = static_cast<int>(fw::FirmwareConfig{}.cycle_period_us / 1000);
  const int heartbeat_ms = static_cast<int>(fw::DriveConfig{}.heartbeat_producer_ms);
  std::vector<Msg> m;
  m.push_back({co::kCobNmt,
               "NMT",
               2,
               kBoard,
               all_drives(),
               {{"command", 0, 8, false, "", "NMT command specifier"},
                {"node_id", 8, 8, false, "", "addressed node, 0 = all"}},
               "NMT module control from the board (the drive bus's NMT master)",
               0});
  m.push_back({co::kCobSync,
               "SYNC",
               0,
               kBoard,
               all_drives(),
               {},
               "One SYNC per control cycle: drives take the RPDO data and answer with TPDO1",
               cycle_ms});
  m.push_back({static_cast<std::uint16_t>(co::kCobHeartbeatBase + ds::kMasterNodeId),
               "HEARTBEAT_BOARD",
               1,
               kBoard,
               all_drives(),
               {{"nmt_state", 0, 8, false, "", "NMT state of the board (0x05 = operational)"}},
               "Heartbeat of the board (node " + std::to_string(ds::kMasterNodeId) +
                   "): each drive's 0x1016:1 watches it, 0x6007 says what a drive does when it "
                   "stops",
               static_cast<int>(fw::DriveConfig{}.master_heartbeat_ms)});
  for (int k = 0; k < ds::kDrivesPerBus; ++k) {
    const std::uint8_t n = ds::drive_node_id(k);
    const std::string d = drive_name(k);
    const std::string up = "DRIVE" + std::to_string(n);
    m.push_back({static_cast<std::uint16_t>(co::kCobEmcyBase + n),
                 "EMCY_" + up,
                 8,
                 d,
                 kBoard,
                 {{"error_code", 0, 16, false, "", "CiA 301 emergency error code"},
                  {"error_register", 16, 8, false, "", "object 0x1001"},
                  {"manufacturer", 24, 40, false, "", "manufacturer-specific"}},
                 "Emergency of drive node " + std::to_string(n),
                 0});
    m.push_back({static_cast<std::uint16_t>(co::kCobTpdo1Base + n), "TPDO1_" + up, 8, d, kBoard,
                 pdo_signals(ds::kTpdo1Map),
                 "Drive feedback, sent on every SYNC (transmission type 1)", cycle_ms});
    m.push_back({static_cast<std::uint16_t>(co::kCobRpdo1Base + n), "RPDO1_" + up, 6, kBoard, d,
                 pdo_signals(ds::kRpdo1Map),
                 "The board's command, taken at the next SYNC (transmission type 1)", cycle_ms});
    m.push_back({static_cast<std::uint16_t>(co::kCobSdoTxBase + n), "SDO_TX_" + up, 8, d, kBoard,
                 sdo_signals(), "SDO answers of the drive (server to client)", 0});
    m.push_back({static_cast<std::uint16_t>(co::kCobSdoRxBase + n), "SDO_RX_" + up, 8, kBoard, d,
                 sdo_signals(), "SDO requests of the board (client to server)", 0});
    m.push_back({static_cast<std::uint16_t>(co::kCobHeartbeatBase + n),
                 "HEARTBEAT_" + up,
                 1,
                 d,
                 kBoard,
                 {{"nmt_state", 0, 8, false, "", "NMT state (0x00 = boot-up)"}},
                 "Heartbeat of the drive (producer time 0x1017)",
                 heartbeat_ms});
  }
  return m;
}

namespace {

void write_value_table(std::ostringstream& o, const Msg& msg, const Sig& s) {
  if (msg.name == "NMT" && s.name == "command") {
    o << "VAL_ " << msg.id << " command 1 \"start\" 2 \"stop\" 128 \"enter_pre_operational\" "
      << "129 \"reset_node\" 130 \"reset_communication\" ;\n";
  } else if (s.name == "nmt_state") {
    o << "VAL_ " << msg.id << " nmt_state 0 \"boot_up\" 4 \"stopped\" 5 \"operational\" "
      << "127 \"pre_operational\" ;\n";
  }
}

}  // namespace

std::string make_drive_bus_dbc() {
  const std::vector<Msg> msgs = drive_bus_frames();
  std::ostringstream o;
  write_dbc_header(o, nodes());
  for (const Msg& msg : msgs) {
    o << "BO_ " << msg.id << " " << msg.name << ": " << msg.dlc << " " << msg.transmitter << "\n";
    for (const Sig& s : msg.signals) {
      const double lo = s.is_signed ? -static_cast<double>(1ull << (s.bits - 1)) : 0.0;
      const double hi = s.is_signed ? static_cast<double>((1ull << (s.bits - 1)) - 1)
                                    : static_cast<double>((1ull << s.bits) - 1);
      o << " SG_ " << s.name << " : " << s.start_bit << "|" << s.bits << "@1"
        << (s.is_signed ? "-" : "+") << " (1,0) [" << static_cast<long long>(lo) << "|"
        << static_cast<long long>(hi) << "] " << dbc_quoted(s.unit) << " " << msg.receiver << "\n";
    }
    o << "\n";
  }
  o << "\n";
  o << "CM_ "
    << dbc_quoted(
           "SUPERball strut drive bus: CANopen (CiA 301) with four CiA 402 drives, nodes 1-4, "
           "classic CAN 1 Mbit/s. Generated from firmware/drives/cia402/drive_bus_map.hpp by "
           "superball-protocol-gen; do not edit.")
    << ";\n";
  o << "CM_ BU_ " << kBoard << " "
    << dbc_quoted("the strut board: NMT master, SDO client, SYNC and heartbeat producer") << ";\n";
  for (int k = 0; k < ds::kDrivesPerBus; ++k) {
    o << "CM_ BU_ " << drive_name(k) << " "
      << dbc_quoted("CiA 402 drive of the strut's muscle " + std::to_string(k)) << ";\n";
  }
  for (const Msg& msg : msgs) {
    o << "CM_ BO_ " << msg.id << " " << dbc_quoted(msg.comment) << ";\n";
    for (const Sig& s : msg.signals) {
      o << "CM_ SG_ " << msg.id << " " << s.name << " " << dbc_quoted(s.comment) << ";\n";
    }
  }
  write_dbc_attribute_definitions(o);
  for (const Msg& msg : msgs) write_dbc_cycle_time(o, msg.id, msg.cycle_ms);
  for (const Msg& msg : msgs) {
    for (const Sig& s : msg.signals) write_value_table(o, msg, s);
  }
  o << "\n";
  return o.str();
}

}  // namespace sb::protocol
