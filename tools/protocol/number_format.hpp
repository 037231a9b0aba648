#pragma once
// Numbers in generated text. Scales and offsets must read back as the same double (a decoder
// multiplies by them), so they use the shortest round-trip form; ranges are only informative and
// are rounded so that 65535 * 0.0001 prints as 6.5535.
#include <charconv>
#include <string>

namespace sb::protocol {

inline std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline std::string rounded(double v, int significant_digits = 12) {
  char buf[64];
  const auto r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, significant_digits);
  std::string s(buf, r.ptr);
  return s == "-0" ? "0" : s;
}

}  // namespace sb::protocol
