#include "policies/generator/c_string.hpp"

#include <array>
#include <cstdio>

namespace sb::policies {

// Octal escapes have at most three digits, so,
// unlike \x, they cannot swallow a following character; bytes >= 0x80 are escaped too, which
// keeps the generated file plain ASCII.
std::string c_string(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (byte < 0x20 || byte >= 0x7F || ch == '?') {
      // '?' too: no chance of a trigraph-looking sequence confusing an older tool.
      std::array<char, 5> esc{};
      std::snprintf(esc.data(), esc.size(), "\\%03o", byte);
      out += esc.data();
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace sb::policies
