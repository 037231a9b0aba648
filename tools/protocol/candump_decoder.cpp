#include "tools/protocol/candump_decoder.hpp"

#include <cstdio>

#include "tools/protocol/number_format.hpp"

namespace sb::protocol {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) {
    s.remove_suffix(1);
  }
  return s;
}

CandumpParseResult fail(const std::string& why) {
  return {std::nullopt, why};
}

}  // namespace

CandumpParseResult parse_candump_line(std::string_view line) {
  line = trim(line);
  if (line.empty() || line.front() != '(') return fail("not a candump -L line (no timestamp)");
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return fail("unterminated timestamp");
  CandumpFrame f;
  f.timestamp = std::string(line.substr(1, close - 1));
  std::string_view rest = trim(line.substr(close + 1));
  const std::size_t space = rest.find_first_of(" \t");
  if (space == std::string_view::npos) return fail("no interface");
  f.interface = std::string(rest.substr(0, space));
  rest = trim(rest.substr(space));
  const std::size_t hash = rest.find('#');
  if (hash == std::string_view::npos) return fail("no '#' between id and data");
  const std::string_view id = rest.substr(0, hash);
  if (id.size() != 3 && id.size() != 8) return fail("id must have 3 or 8 hex digits");
  for (char c : id) {
    const int d = hex_digit(c);
    if (d < 0) return fail("bad hex digit in id");
    f.id = (f.id << 4) | static_cast<std::uint32_t>(d);
  }
  f.extended = id.size() == 8;
  if (!f.extended && f.id > 0x7FF) return fail("standard id above 7FF");
  std::string_view data = rest.substr(hash + 1);
  if (!data.empty() && data.front() == '#') {
    f.fd = true;
    data.remove_prefix(data.size() >= 2 ? 2 : 1);  // "##<flags>"
  } else if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    f.remote = true;
    return {std::move(f), ""};
  }
  if (data.size() % 2 != 0) return fail("odd number of data digits");
  const std::size_t max_bytes = f.fd ? 64 : 8;
  if (data.size() / 2 > max_bytes) return fail("too many data bytes");
  for (std::size_t i = 0; i < data.size(); i += 2) {
    const int hi = hex_digit(data[i]);
    const int lo = hex_digit(data[i + 1]);
    if (hi < 0 || lo < 0) return fail("bad hex digit in data");
    f.data.push_back(static_cast<std::uint8_t>(hi << 4 | lo));
  }
  return {std::move(f), ""};
}

std::string format_candump_line(const std::string& timestamp, const std::string& interface,
                                std::uint32_t id, const std::vector<std::uint8_t>& data) {
  char buf[16];
  std::snprintf(buf, sizeof buf, id > 0x7FF ? "%08X" : "%03X", id);
  std::string out = "(" + timestamp + ") " + interface + " " + buf + "#";
  for (std::uint8_t b : data) {
    std::snprintf(buf, sizeof buf, "%02X", b);
    out += buf;
  }
  return out;
}

const DecodedSignal* DecodedFrame::find(std::string_view name) const {
  for (const DecodedSignal& s : signals) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

DecodedFrame CandumpDecoder::decode(const CandumpFrame& frame) const {
  DecodedFrame out;
  out.frame = frame;
  out.message = dbc_.find(frame.id, frame.extended);
  if (out.message == nullptr) {
    out.problem = "id not in the DBC";
    return out;
  }
  if (frame.remote) {
    out.problem = "remote request";
    return out;
  }
  if (static_cast<int>(frame.data.size()) < out.message->dlc) out.problem = "short frame";
  for (const DbcSignal& s : out.message->signals) {
    DecodedSignal d;
    if (!extract_raw(s, frame.data, d.raw)) continue;  // beyond a short frame's data
    d.name = s.name;
    d.value = static_cast<double>(d.raw) * s.scale + s.offset;
    d.unit = s.unit;
    const auto v = s.value_names.find(d.raw);
    if (v != s.value_names.end()) d.value_name = v->second;
    out.signals.push_back(std::move(d));
  }
  return out;
}

DecodedFrame CandumpDecoder::decode_line(std::string_view line) const {
  CandumpParseResult p = parse_candump_line(line);
  if (!p.frame) {
    DecodedFrame out;
    out.problem = p.error;
    return out;
  }
  return decode(*p.frame);
}

std::string format_decoded(const DecodedFrame& f) {
  char id[16];
  std::snprintf(id, sizeof id, f.frame.extended ? "%08X" : "%03X", f.frame.id);
  std::string out = "(" + f.frame.timestamp + ") " + f.frame.interface + " " + id + " ";
  out += f.message != nullptr ? f.message->name : "?";
  for (const DecodedSignal& s : f.signals) {
    out += " " + s.name + "=" + rounded(s.value, 10);
    if (!s.unit.empty()) out += " " + s.unit;
    if (!s.value_name.empty()) out += " (" + s.value_name + ")";
  }
  if (!f.problem.empty()) out += " [" + f.problem + "]";
  return out;
}

}  // namespace sb::protocol
