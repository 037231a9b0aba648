#pragma once
// The text pieces every generated DBC shares: quoting, lists and the header (version, the NS_
// symbol list, bit timing, nodes).
#include <sstream>
#include <string>
#include <vector>

namespace sb::protocol {

std::string dbc_quoted(const std::string& s);
std::string dbc_joined(const std::vector<std::string>& items, const char* sep);
void write_dbc_header(std::ostringstream& o, const std::vector<std::string>& nodes);
// The attributes a generated DBC uses (bus type, cycle time, send type) and their defaults.
void write_dbc_attribute_definitions(std::ostringstream& o);
// A cyclic frame's GenMsgCycleTime and send type; nothing for an event frame (cycle_ms 0).
void write_dbc_cycle_time(std::ostringstream& o, unsigned can_id, int cycle_ms);

}  // namespace sb::protocol
