#include "tools/protocol/bus_names.hpp"

#include <algorithm>
#include <cctype>

#include "firmware/topology/geometry.hpp"

namespace sb::protocol {
namespace {

using fw::proto::MessageDesc;
using fw::proto::MsgId;
using fw::proto::Sender;

std::string strut_node(int strut) {
  return "strut" + std::to_string(strut);
}

std::vector<std::string> all_struts(int except = -1) {
  std::vector<std::string> out;
  for (int r = 0; r < topo::kRods; ++r) {
    if (r != except) out.push_back(strut_node(r));
  }
  return out;
}

// Per-strut messages have one instance per rod; the others are named by node id.
bool is_per_strut(const MessageDesc& m) {
  return m.node_count == topo::kRods;
}

std::string transmitter(const MessageDesc& m, int instance) {
  switch (m.sender) {
    case Sender::kStrutBoard:
      return strut_node(instance);
    case Sender::kNavigator:
      return "navigator";
    case Sender::kEndcapSensors:
    case Sender::kMuscleDrives:
      return "virtual_robot";
    case Sender::kHost:
      return "host";
    case Sender::kAnyNode:
      // A multi-instance "any" message is addressed by the sender's own node id (heartbeat).
      return m.node_count > 1 ? node_name(m.node_base + instance) : std::string(kNoNode);
  }
  return kNoNode;
}

// Who acts on each frame. No default case: a new message must say who listens to it.
std::vector<std::string> receivers(const MessageDesc& m, int instance) {
  switch (m.key) {
    case MsgId::kEstop:
    case MsgId::kGoal: {
      std::vector<std::string> r = all_struts();
      r.push_back("virtual_robot");
      return r;
    }
    case MsgId::kStrutStatus: {
      std::vector<std::string> r = all_struts(instance);
      r.push_back("host");
      return r;
    }
    case MsgId::kEndcapContacts:
    case MsgId::kMuscleRestLength:
    case MsgId::kMuscleTension:
      return {strut_node(instance)};
    case MsgId::kMuscleSetpoint:
      return {"virtual_robot"};
    case MsgId::kHeartbeat:
    case MsgId::kUploadAck:
    case MsgId::kUploadAbort:
    case MsgId::kPoolSlot:
    case MsgId::kPoolSlotOrigin:
    case MsgId::kCommandReply:
    case MsgId::kCommandChallenge:
      return {"host"};
    case MsgId::kUploadBegin:
    case MsgId::kUploadData:
    case MsgId::kUploadEnd:
    case MsgId::kUploadCancel:
    case MsgId::kPoolQuery:
    case MsgId::kCommandBegin:
    case MsgId::kCommandArgs:
    case MsgId::kCommandNonce:
    case MsgId::kCommandSignature:
      return all_struts();
  }
  return {kNoNode};
}

}  // namespace

std::vector<std::string> bus_nodes() {
  std::vector<std::string> nodes = all_struts();
  nodes.insert(nodes.end(), {"navigator", "virtual_robot", "host"});
  return nodes;
}

std::string node_comment(const std::string& node) {
  if (node.rfind("strut", 0) == 0) {
    return "Strut board " + node.substr(5) + ": runs the policies of its four muscles";
  }
  if (node == "navigator") return "Sends the goal direction (the host, or the virtual robot)";
  if (node == "virtual_robot") {
    return "Muscle drives and endcap sensors: the Bullet virtual robot in HIL, the real drives "
           "and sensor boards on the robot";
  }
  if (node == "host")
    return "Operator tools: signed commands (activate, clear faults), logging, pool upload";
  return "";
}

std::string node_name(int node_id) {
  if (node_id >= 0 && node_id < topo::kRods) return strut_node(node_id);
  if (node_id == fw::proto::kNavigatorNode) return "navigator";
  if (node_id == fw::proto::kVirtualRobotNode) return "virtual_robot";
  if (node_id == fw::proto::kHostNode) return "host";
  return kNoNode;
}

std::string upper_name(const char* table_name) {
  std::string s(table_name);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

std::vector<FrameInstance> frame_instances() {
  std::vector<FrameInstance> out;
  for (const MessageDesc& m : fw::proto::kMessages) {
    for (int k = 0; k < m.node_count; ++k) {
      FrameInstance f;
      f.desc = &m;
      f.instance = k;
      f.can_id = m.can_id(k);
      f.name = upper_name(m.name);
      if (m.node_count > 1) {
        f.name += is_per_strut(m) ? "_STRUT" + std::to_string(k)
                                  : "_NODE" + std::to_string(m.node_base + k);
      }
      f.transmitter = transmitter(m, k);
      f.receivers = receivers(m, k);
      out.push_back(std::move(f));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const FrameInstance& a, const FrameInstance& b) { return a.can_id < b.can_id; });
  return out;
}

}  // namespace sb::protocol
