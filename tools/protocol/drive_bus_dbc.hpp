#pragma once
// docs/drive_bus.dbc: a strut's own drive bus (CANopen, four CiA 402 drives, nodes 1-4) as the
// board configures it: NMT, SYNC, EMCY, the PDOs of firmware/drives/cia402/drive_bus_map.hpp,
// SDO requests and answers, heartbeats. Raw units on the wire (encoder counts, per mille of rated
// current); docs/protocol.md says how the board turns them into metres and newtons.
#include <cstdint>
#include <string>
#include <vector>

namespace sb::protocol {

struct DriveBusSignal {
  std::string name;
  int start_bit;
  int bits;
  bool is_signed;
  std::string unit;
  std::string comment;
};

// One concrete frame of a drive bus (per node where it is a node's).
struct DriveBusFrame {
  std::uint16_t id;
  std::string name;
  int dlc;
  std::string transmitter;
  std::string receiver;
  std::vector<DriveBusSignal> signals;
  std::string comment;
  int cycle_ms;  // 0: event
};

// Every frame the board and its four drives exchange, in id order per service.
std::vector<DriveBusFrame> drive_bus_frames();

std::string make_drive_bus_dbc();
// The drive bus's section of docs/protocol.md.
std::string make_drive_bus_doc();

}  // namespace sb::protocol
