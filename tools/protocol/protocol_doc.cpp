#include "tools/protocol/protocol_doc.hpp"

#include <cstdio>
#include <sstream>

#include "firmware/protocol/bus_load.hpp"
#include "firmware/protocol/signal_codec.hpp"
#include "tools/protocol/bus_names.hpp"
#include "tools/protocol/drive_bus_dbc.hpp"
#include "tools/protocol/number_format.hpp"
#include "tools/protocol/value_tables.hpp"

namespace sb::protocol {
namespace {

using fw::proto::MessageDesc;
using fw::proto::MsgClass;
using fw::proto::SignalDesc;

// The design's budget for the periodic traffic.
constexpr double kBusLoadBudget = 0.5;

std::string hex(unsigned v, int digits = 3) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * fraction);
  return buf;
}

std::string id_range(const MessageDesc& m) {
  if (m.node_count == 1) return hex(m.id_base());
  return hex(m.can_id(0)) + "–" + hex(m.can_id(m.node_count - 1));
}

std::string period(const MessageDesc& m) {
  return m.period_ms == 0 ? "event" : std::to_string(m.period_ms) + " ms";
}

std::string class_name(int c) {
  for (const MessageDesc& m : fw::proto::kMessages) {
    if (static_cast<int>(m.msg_class) == c) return "";
  }
  for (MsgClass r : fw::proto::kReservedClasses) {
    if (static_cast<int>(r) == c) return "reserved: policy-pool upload";
  }
  return "free";
}

std::string values_of(const MessageDesc& m, int i) {
  const ValueTable* t = find_value_table(m.key, i);
  if (t == nullptr) return "";
  std::string out;
  for (const ValueName& v : t->values) {
    if (!out.empty()) out += ", ";
    out += std::to_string(v.raw) + " " + v.name;
  }
  return out;
}

void write_id_plan(std::ostringstream& o) {
  o << "## Identifier plan\n\n"
    << "`id = class << " << fw::proto::kNodeBits << " | node` (" << fw::proto::kIdBits
    << "-bit base ids). A lower id wins arbitration, so the class is the priority: e-stop first, "
       "then the strut status frames that carry the contact bits.\n\n"
    << "Node numbers: strut boards 0–5 (the strut id); navigator " << fw::proto::kNavigatorNode
    << ", virtual robot " << fw::proto::kVirtualRobotNode << ", host " << fw::proto::kHostNode
    << " (heartbeats); muscle tensions use node 8 + strut so they share the feedback class with "
       "the rest lengths.\n\n"
    << "| class | ids | messages |\n|---|---|---|\n";
  for (int c = 0; c < fw::proto::kMaxClasses; ++c) {
    const auto cls = static_cast<MsgClass>(c);
    std::string names;
    for (const MessageDesc& m : fw::proto::kMessages) {
      if (m.msg_class != cls) continue;
      if (!names.empty()) names += ", ";
      // Appended piece by piece: GCC 12 -O2 warns (-Wrestrict, a false positive) on the chain of
      // operator+ with a temporary.
      names.append("`").append(m.name).append("` (").append(id_range(m)).append(")");
    }
    if (names.empty()) names = class_name(c);
    const unsigned lo = fw::proto::make_can_id(cls, 0);
    o << "| " << c << " | " << hex(lo) << "–" << hex(lo | fw::proto::kNodeMask) << " | " << names
      << " |\n";
  }
  o << "\n";
}

void write_summary(std::ostringstream& o) {
  o << "## Frames\n\n"
    << "| message | id / range | class | sender | period | dlc | instances |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const MessageDesc& m : fw::proto::kMessages) {
    o << "| [`" << m.name << "`](#" << m.name << ") | " << id_range(m) << " | "
      << int{static_cast<std::uint8_t>(m.msg_class)} << " | " << to_string(m.sender) << " | "
      << period(m) << " | " << int{m.dlc} << " | " << int{m.node_count} << " |\n";
  }
  o << "\n";
}

void write_message(std::ostringstream& o, const MessageDesc& m) {
  o << "### " << m.name << "\n\n" << m.comment << ".\n\n";
  o << "- id: " << id_range(m);
  if (m.node_count > 1) {
    o << " (" << int{m.node_count} << " instances, node " << int{m.node_base} << " + "
      << (m.node_count == 6 ? "strut" : "k") << ")";
  }
  o << "; class " << int{static_cast<std::uint8_t>(m.msg_class)} << "\n";
  o << "- sender: " << to_string(m.sender) << "; period: " << period(m) << "; dlc: " << int{m.dlc}
    << "\n";
  o << "- DBC names:";
  int shown = 0;
  for (const FrameInstance& f : frame_instances()) {
    if (f.desc != &m) continue;
    o << (shown++ == 0 ? " `" : ", `") << f.name << "`";
  }
  o << "\n\n";
  o << "| signal | start bit | length | scale | offset | unit | signed | range | values | comment "
       "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (int i = 0; i < m.signal_count(); ++i) {
    const SignalDesc& s = m.signals[i];
    const double lo = fw::proto::raw_to_physical(s, fw::proto::raw_min(s));
    const double hi = fw::proto::raw_to_physical(s, fw::proto::raw_max(s));
    o << "| `" << s.name << "` | " << int{s.start_bit} << " | " << int{s.bit_length} << " | "
      << shortest(s.scale) << " | " << shortest(s.offset) << " | " << s.unit << " | "
      << (s.is_signed ? "yes" : "no") << " | " << rounded(lo, 6) << " … " << rounded(hi, 6) << " | "
      << values_of(m, i) << " | " << s.comment << " |\n";
  }
  o << "\n";
}

void write_fault_word(std::ostringstream& o) {
  o << "### fault_word bits\n\n| bit | mask | meaning | holds the muscles |\n|---|---|---|---|\n";
  for (const FaultBitName& b : fault_bits()) {
    int bit = 0;
    while ((1u << bit) != b.mask) ++bit;
    o << "| " << bit << " | " << hex(b.mask, 2) << " | " << b.name << " | "
      << (b.inhibiting ? "yes" : "no (report only)") << " |\n";
  }
  o << "\n";
}

void write_bus_load(std::ostringstream& o) {
  o << "## Bus load\n\n"
    << "Periodic traffic at the 100 Hz control rate, at " << rounded(fw::proto::kBitrate_bps / 1e6)
    << " Mbit/s, every frame at its worst-case length "
    << "(47 framing bits incl. 3 intermission + 8·dlc data bits + one stuff bit per 4 of the "
       "34 + 8·dlc stuffable bits). Heartbeats are counted for all 16 node slots. Event frames "
       "(e-stop, host control) and the reserved upload classes are not periodic.\n\n"
    << "| message | frames/s | bits/frame | kbit/s | load |\n|---|---|---|---|---|\n";
  for (const MessageDesc& m : fw::proto::kMessages) {
    if (m.period_ms == 0) continue;
    const double bits = fw::proto::periodic_bits_per_s(m);
    const double fps = m.node_count * 1000.0 / m.period_ms;
    o << "| `" << m.name << "` | " << rounded(fps, 6) << " | "
      << fw::proto::worst_case_frame_bits(m.dlc) << " | " << rounded(bits / 1000.0, 6) << " | "
      << percent(bits / fw::proto::kBitrate_bps) << " |\n";
  }
  double frames_per_s = 0.0;
  for (const MessageDesc& m : fw::proto::kMessages) {
    if (m.period_ms != 0) frames_per_s += m.node_count * 1000.0 / m.period_ms;
  }
  const double load = fw::proto::periodic_bus_load();
  o << "| **total** | | | **" << rounded(load * fw::proto::kBitrate_bps / 1000.0, 6) << "** | **"
    << percent(load) << "** |\n\n"
    << "Worst-case periodic bus load: **" << percent(load) << "** of the "
    << percent(kBusLoadBudget) << " budget" << (load < kBusLoadBudget ? "" : " — OVER BUDGET")
    << ", " << rounded(frames_per_s / 100.0, 4) << " frames per 10 ms cycle on average.\n\n";
}

}  // namespace

std::string make_protocol_doc() {
  std::ostringstream o;
  o << "# SUPERball CAN protocol\n\n"
    << "<!-- Generated from firmware/protocol/message_table.hpp by superball-protocol-gen "
       "(cmake --build <build dir> --target protocol-docs); do not edit. A test fails when this "
       "file is stale. -->\n\n"
    << "Classic CAN, 11-bit base ids, up to 8 data bytes, 1 Mbit/s. The table `kMessages` in "
       "`firmware/protocol/message_table.hpp` is the single source of truth; this page and "
       "`docs/superball.dbc` are generated from it.\n\n"
    << "Signals are little-endian (Intel, DBC `@1`): a signal's start bit is the position of its "
       "least significant bit in the payload read as one little-endian 64-bit word (byte 0 holds "
       "bits 0–7). physical = raw · scale + offset; signed signals are two's complement. Encoders "
       "round to the nearest step and saturate at the range.\n\n";
  write_id_plan(o);
  write_summary(o);
  o << "## Messages\n\n";
  for (const MessageDesc& m : fw::proto::kMessages) {
    write_message(o, m);
    if (m.key == fw::proto::MsgId::kStrutStatus) write_fault_word(o);
  }
  write_bus_load(o);
  o << make_drive_bus_doc();
  o << "## Decoding a capture\n\n"
    << "```sh\n"
    << "candump -L vcan0 > bus.log\n"
    << "superball-protocol-gen decode --dbc docs/superball.dbc bus.log\n"
    << "candump -L vcan1 > drive_bus.log     # a strut's drive bus\n"
    << "superball-protocol-gen decode --dbc docs/drive_bus.dbc drive_bus.log\n"
    << "```\n\n"
    << "The DBC also loads in cantools, SavvyCAN, Wireshark (with a DBC plugin) and canmatrix.\n";
  return o.str();
}

}  // namespace sb::protocol
