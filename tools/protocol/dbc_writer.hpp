#pragma once
// docs/superball.dbc from kMessages: one BO_ per concrete frame, little-endian SG_ lines, comments,
// cycle times and value names, so candump/Wireshark/SavvyCAN/cantools users can decode the bus.
#include <string>

namespace sb::protocol {

std::string make_dbc();

}  // namespace sb::protocol
