#pragma once
// docs/protocol.md from kMessages: the id plan, every frame with its signal table, and the
// worst-case bus load of the periodic traffic.
#include <string>

namespace sb::protocol {

std::string make_protocol_doc();

}  // namespace sb::protocol
