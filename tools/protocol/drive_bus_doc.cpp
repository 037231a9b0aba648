#include <cstdio>
#include <sstream>

#include "firmware/config.hpp"
#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "firmware/drives/cia402/drive_units.hpp"
#include "firmware/protocol/bus_load.hpp"
#include "tools/protocol/drive_bus_dbc.hpp"
#include "tools/protocol/number_format.hpp"

namespace sb::protocol {
namespace {

std::string hex(unsigned v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

template <std::size_t N>
void write_pdo(std::ostringstream& o, const char* title,
               const std::array<fw::cia402::PdoEntry, N>& map) {
  o << "**" << title << "**\n\n| signal | object | start bit | length | signed |\n"
    << "|---|---|---|---|---|\n";
  int bit = 0;
  for (const fw::cia402::PdoEntry& e : map) {
    o << "| `" << e.name << "` | " << hex(e.index, 4) << ":" << static_cast<int>(e.sub) << " | "
      << bit << " | " << static_cast<int>(e.bits) << " | " << (e.is_signed ? "yes" : "no")
      << " |\n";
    bit += e.bits;
  }
  o << "\n";
}

}  // namespace

std::string make_drive_bus_doc() {
  const fw::FirmwareConfig config{};
  const fw::cia402::DriveUnits units = fw::cia402::drive_units(config.drive);
  std::ostringstream o;
  o << "## The drive bus\n\n"
    << "Each strut board has a second CAN port, its own drive bus (1 Mbit/s), with the strut's "
       "four CiA 402 drives as CANopen nodes 1–4 (drive k of the strut, muscle "
       "`topo::kStrutMuscles[strut][k]`, is node k + 1). The board is the bus's NMT master, SDO "
       "client and SYNC producer (`strut-fw --drives cia402 --drive-bus IFACE`; in HIL "
       "vcan1–vcan6). "
       "CANopen's predefined connection set applies; `docs/drive_bus.dbc` is generated from "
       "`firmware/drives/cia402/drive_bus_map.hpp` like this section.\n\n"
    << "| id | frame | dlc | sender | period |\n|---|---|---|---|---|\n";
  for (const DriveBusFrame& f : drive_bus_frames()) {
    o << "| " << hex(f.id, 3) << " | `" << f.name << "` | " << f.dlc << " | " << f.transmitter
      << " | " << (f.cycle_ms == 0 ? std::string("event") : std::to_string(f.cycle_ms) + " ms")
      << " |\n";
  }
  o << "\n"
    << "Process data as the board maps it at bring-up (both synchronous, transmission type 1: "
       "the drive takes the RPDO at the next SYNC and answers every SYNC with its TPDO):\n\n";
  write_pdo(o, "RPDO1 (0x200 + node), board to drive", fw::cia402::kRpdo1Map);
  write_pdo(o, "TPDO1 (0x180 + node), drive to board", fw::cia402::kTpdo1Map);
  o << "Units on the wire are the drive's: positions in encoder counts, absolute (0 counts = a "
       "rest length of 0 m), current in per mille of the motor's rated current (0x6075). With "
       "the default `FirmwareConfig::drive` (spool radius "
    << rounded(config.drive.spool_radius_m, 6) << " m, gear " << rounded(config.drive.gear_ratio, 6)
    << ":1, " << rounded(config.drive.encoder_counts_per_motor_rev, 6) << " counts per motor turn, "
    << rounded(config.drive.torque_constant_Nm_per_A, 6) << " N·m/A, rated current "
    << rounded(config.drive.motor_rated_current_A, 6) << " A): rest length m = counts / "
    << rounded(units.counts_per_m, 8) << "; tension N = current ‰ · "
    << rounded(units.tension_N_per_permille, 6) << ".\n\n";
  // Worst-case load of the cyclic traffic, as the robot bus's table computes it.
  const double cycle_s = config.cycle_period_us * 1e-6;
  const double heartbeat_s = config.drive.heartbeat_producer_ms * 1e-3;
  const int drives = fw::cia402::kDrivesPerBus;
  const double bits_per_s =
      (fw::proto::worst_case_frame_bits(0) +
       drives *
           (fw::proto::worst_case_frame_bits(fw::cia402::pdo_bits(fw::cia402::kRpdo1Map) / 8) +
            fw::proto::worst_case_frame_bits(fw::cia402::pdo_bits(fw::cia402::kTpdo1Map) / 8))) /
          cycle_s +
      drives * fw::proto::worst_case_frame_bits(1) / heartbeat_s +
      fw::proto::worst_case_frame_bits(1) / (config.drive.master_heartbeat_ms * 1e-3);
  char load[32];
  std::snprintf(load, sizeof load, "%.1f %%", 100.0 * bits_per_s / fw::proto::kBitrate_bps);
  o << "Worst-case cyclic load of one drive bus (SYNC, four RPDOs and four TPDOs per "
    << config.cycle_period_us / 1000 << " ms cycle, four drive heartbeats per "
    << config.drive.heartbeat_producer_ms << " ms, the board's per "
    << config.drive.master_heartbeat_ms << " ms): **" << load
    << "**; bring-up (NMT, SDO) is a few dozen frames once.\n\n";
  return o.str();
}

}  // namespace sb::protocol
