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

}  // namespace sb::protocol
