#include "tools/protocol/dbc_writer.hpp"

#include <sstream>

#include "firmware/protocol/signal_codec.hpp"
#include "tools/protocol/bus_names.hpp"
#include "tools/protocol/dbc_text.hpp"
#include "tools/protocol/number_format.hpp"
#include "tools/protocol/value_tables.hpp"

namespace sb::protocol {
namespace {

using fw::proto::MessageDesc;
using fw::proto::SignalDesc;

void write_signal(std::ostringstream& o, const SignalDesc& s, const FrameInstance& f) {
  const double lo = fw::proto::raw_to_physical(s, fw::proto::raw_min(s));
  const double hi = fw::proto::raw_to_physical(s, fw::proto::raw_max(s));
  o << " SG_ " << s.name << " : " << int{s.start_bit} << "|" << int{s.bit_length} << "@1"
    << (s.is_signed ? "-" : "+") << " (" << shortest(s.scale) << "," << shortest(s.offset) << ") ["
    << rounded(lo) << "|" << rounded(hi) << "] " << dbc_quoted(s.unit) << " "
    << dbc_joined(f.receivers, ",") << "\n";
}

}  // namespace

std::string make_dbc() {
  const std::vector<FrameInstance> frames = frame_instances();
  std::ostringstream o;
  write_dbc_header(o, bus_nodes());

  for (const FrameInstance& f : frames) {
    const MessageDesc& m = *f.desc;
    o << "BO_ " << f.can_id << " " << f.name << ": " << int{m.dlc} << " " << f.transmitter << "\n";
    for (int i = 0; i < m.signal_count(); ++i) write_signal(o, m.signals[i], f);
    o << "\n";
  }
  o << "\n";
  // A frame any node may send (e-stop) lists them all as possible transmitters.
  for (const FrameInstance& f : frames) {
    if (f.transmitter == kNoNode && f.desc->node_count == 1) {
      o << "BO_TX_BU_ " << f.can_id << " : " << dbc_joined(bus_nodes(), ",") << ";\n";
    }
  }
  o << "\n";

  o << "CM_ "
    << dbc_quoted(
           "SUPERball CAN bus, classic CAN 1 Mbit/s, 11-bit ids = class << 7 | node. "
           "Generated from firmware/protocol/message_table.hpp by superball-protocol-gen; "
           "do not edit.")
    << ";\n";
  for (const std::string& n : bus_nodes()) {
    o << "CM_ BU_ " << n << " " << dbc_quoted(node_comment(n)) << ";\n";
  }
  for (const FrameInstance& f : frames) {
    const MessageDesc& m = *f.desc;
    o << "CM_ BO_ " << f.can_id << " " << dbc_quoted(m.comment) << ";\n";
    for (int i = 0; i < m.signal_count(); ++i) {
      o << "CM_ SG_ " << f.can_id << " " << m.signals[i].name << " "
        << dbc_quoted(m.signals[i].comment) << ";\n";
    }
  }

  write_dbc_attribute_definitions(o);
  for (const FrameInstance& f : frames) write_dbc_cycle_time(o, f.can_id, f.desc->period_ms);

  for (const FrameInstance& f : frames) {
    const MessageDesc& m = *f.desc;
    for (int i = 0; i < m.signal_count(); ++i) {
      const ValueTable* t = find_value_table(m.key, i);
      if (t == nullptr) continue;
      o << "VAL_ " << f.can_id << " " << m.signals[i].name;
      for (const ValueName& v : t->values) o << " " << v.raw << " " << dbc_quoted(v.name);
      o << " ;\n";
    }
  }
  o << "\n";
  return o.str();
}

}  // namespace sb::protocol
