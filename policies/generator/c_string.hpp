#pragma once
// C++ string literals for generated sources (the pool table, the robot key table).
#include <string>
#include <string_view>

namespace sb::policies {

// A C++ string literal that reads back as `text`, plain ASCII.
std::string c_string(std::string_view text);

}  // namespace sb::policies
