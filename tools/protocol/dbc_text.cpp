#include "tools/protocol/dbc_text.hpp"

namespace sb::protocol {

std::string dbc_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string dbc_joined(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const std::string& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

void write_dbc_header(std::ostringstream& o, const std::vector<std::string>& nodes) {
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
  o << "BU_: " << dbc_joined(nodes, " ") << "\n\n\n";
}

void write_dbc_attribute_definitions(std::ostringstream& o) {
  o << "BA_DEF_  \"BusType\" STRING ;\n";
  o << "BA_DEF_ BO_  \"GenMsgCycleTime\" INT 0 65535;\n";
  o << "BA_DEF_ BO_  \"GenMsgSendType\" ENUM  \"Cyclic\",\"Event\";\n";
  o << "BA_DEF_DEF_  \"BusType\" \"CAN\";\n";
  o << "BA_DEF_DEF_  \"GenMsgCycleTime\" 0;\n";
  o << "BA_DEF_DEF_  \"GenMsgSendType\" \"Event\";\n";
  o << "BA_ \"BusType\" \"CAN\";\n";
}

void write_dbc_cycle_time(std::ostringstream& o, unsigned can_id, int cycle_ms) {
  if (cycle_ms == 0) return;
  o << "BA_ \"GenMsgCycleTime\" BO_ " << can_id << " " << cycle_ms << ";\n";
  o << "BA_ \"GenMsgSendType\" BO_ " << can_id << " 0;\n";
}

}  // namespace sb::protocol
