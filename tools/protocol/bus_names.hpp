#pragma once
// How the frames of kMessages are named and addressed on the bus, for the DBC and the protocol doc:
// one concrete frame per instance (e.g. STRUT_STATUS_STRUT0..5), its transmitting node and its
// receivers. The table says who may send a message (Sender); this file maps that onto DBC nodes.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/protocol/message_table.hpp"

namespace sb::protocol {

inline constexpr const char* kNoNode = "Vector__XXX";  // DBC's "no particular node"

struct FrameInstance {
  const fw::proto::MessageDesc* desc = nullptr;
  int instance = 0;
  std::uint16_t can_id = 0;
  std::string name;         // DBC message name, e.g. MUSCLE_SETPOINT_STRUT3
  std::string transmitter;  // DBC node, or kNoNode when any node may send it
  std::vector<std::string> receivers;
};

// The DBC nodes: strut0..strut5, navigator, virtual_robot, host.
std::vector<std::string> bus_nodes();
// A short description of each node in bus_nodes() order, for CM_ BU_ and the doc.
std::string node_comment(const std::string& node);
// The DBC node of a heartbeat node id (0..5 boards, 8 navigator, 9 virtual robot, 10 host), or
// kNoNode for an unassigned id.
std::string node_name(int node_id);

// Every concrete frame of kMessages, in id order.
std::vector<FrameInstance> frame_instances();

// Upper-case DBC name of a table message, e.g. "muscle_setpoint" -> "MUSCLE_SETPOINT".
std::string upper_name(const char* table_name);

}  // namespace sb::protocol
