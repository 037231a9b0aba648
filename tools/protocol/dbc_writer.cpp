#include "tools/protocol/dbc_writer.hpp"

#include <sstream>

#include "firmware/protocol/signal_codec.hpp"
#include "tools/protocol/bus_names.hpp"
#include "tools/protocol/number_format.hpp"
#include "tools/protocol/value_tables.hpp"

namespace sb::protocol {
namespace {

using fw::proto::MessageDesc;
using fw::proto::SignalDesc;

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string joined(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const std::string& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

void write_header(std::ostringstream& o) {
  o << "VERSION \"\"\n\n\n";
  o << "NS_ :\n";
  for (const char* ns : {"NS_DESC_",       "CM_",
                         "BA_DEF_",        "BA_",
                         "VAL_",           "CAT_DEF_",
                         "CAT_",           "FILTER",
                         "BA_DEF_DEF_",    "EV_DATA_",
                         "ENVVAR_DATA_",   "SGTYPE_",
                         "SGTYPE_VAL_",    "BA_DEF_SGTYPE_",
                         "BA_SGTYPE_",     "SIG_TYPE_REF_",
                         "VAL_TABLE_",     "SIG_GROUP_",
                         "SIG_VALTYPE_",   "SIGTYPE_VALTYPE_",
                         "BO_TX_BU_",      "BA_DEF_REL_",
                         "BA_REL_",        "BA_DEF_SGTYPE_REL_",
                         "BA_SGTYPE_REL_", "SG_MUL_VAL_"}) {
    o << "\t" << ns << "\n";
  }
  o << "\nBS_:\n\n";
  o << "BU_: " << joined(bus_nodes(), " ") << "\n\n\n";
}

void write_signal(std::ostringstream& o, const SignalDesc& s, const FrameInstance& f) {
  const double lo = fw::proto::raw_to_physical(s, fw::proto::raw_min(s));
  const double hi = fw::proto::raw_to_physical(s, fw::proto::raw_max(s));
  o << " SG_ " << s.name << " : " << int{s.start_bit} << "|" << int{s.bit_length} << "@1"
    << (s.is_signed ? "-" : "+") << " (" << shortest(s.scale) << "," << shortest(s.offset) << ") ["
    << rounded(lo) << "|" << rounded(hi) << "] " << quoted(s.unit) << " "
    << joined(f.receivers, ",") << "\n";
}

}  // namespace

std::string make_dbc() {
  const std::vector<FrameInstance> frames = frame_instances();
  std::ostringstream o;
  write_header(o);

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
      o << "BO_TX_BU_ " << f.can_id << " : " << joined(bus_nodes(), ",") << ";\n";
    }
  }
  o << "\n";

  o << "CM_ "
    << quoted(
           "SUPERball CAN bus, classic CAN 1 Mbit/s, 11-bit ids = class << 7 | node. "
           "Generated from firmware/protocol/message_table.hpp by superball-protocol-gen; "
           "do not edit.")
    << ";\n";
  for (const std::string& n : bus_nodes()) {
    o << "CM_ BU_ " << n << " " << quoted(node_comment(n)) << ";\n";
  }
  for (const FrameInstance& f : frames) {
    const MessageDesc& m = *f.desc;
    o << "CM_ BO_ " << f.can_id << " " << quoted(m.comment) << ";\n";
    for (int i = 0; i < m.signal_count(); ++i) {
      o << "CM_ SG_ " << f.can_id << " " << m.signals[i].name << " " << quoted(m.signals[i].comment)
        << ";\n";
    }
  }

  o << "BA_DEF_  \"BusType\" STRING ;\n";
  o << "BA_DEF_ BO_  \"GenMsgCycleTime\" INT 0 65535;\n";
  o << "BA_DEF_ BO_  \"GenMsgSendType\" ENUM  \"Cyclic\",\"Event\";\n";
  o << "BA_DEF_DEF_  \"BusType\" \"CAN\";\n";
  o << "BA_DEF_DEF_  \"GenMsgCycleTime\" 0;\n";
  o << "BA_DEF_DEF_  \"GenMsgSendType\" \"Event\";\n";
  o << "BA_ \"BusType\" \"CAN\";\n";
  for (const FrameInstance& f : frames) {
    if (f.desc->period_ms == 0) continue;
    o << "BA_ \"GenMsgCycleTime\" BO_ " << f.can_id << " " << f.desc->period_ms << ";\n";
    o << "BA_ \"GenMsgSendType\" BO_ " << f.can_id << " 0;\n";
  }

  for (const FrameInstance& f : frames) {
    const MessageDesc& m = *f.desc;
    for (int i = 0; i < m.signal_count(); ++i) {
      const ValueTable* t = find_value_table(m.key, i);
      if (t == nullptr) continue;
      o << "VAL_ " << f.can_id << " " << m.signals[i].name;
      for (const ValueName& v : t->values) o << " " << v.raw << " " << quoted(v.name);
      o << " ;\n";
    }
  }
  o << "\n";
  return o.str();
}

}  // namespace sb::protocol
