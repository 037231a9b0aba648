#include "tools/protocol/dbc.hpp"

#include <charconv>
#include <fstream>
#include <regex>
#include <sstream>

namespace sb::protocol {
namespace {

constexpr std::uint32_t kExtendedFlag = 0x80000000u;

std::string unescape(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) ++i;
    out += s[i];
  }
  return out;
}

bool to_double(const std::string& s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  if (b < e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc{} && r.ptr == e;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',' || c == ' ' || c == '\t' || c == ';') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// One DBC statement, possibly spanning lines (a comment string with newlines).
struct Statement {
  std::string text;
  int line = 0;
};

// BO_ and SG_ end at the end of their line; every other keyword ends at a ';' outside quotes.
std::vector<Statement> split_statements(std::string_view text) {
  std::vector<Statement> out;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  Statement pending;
  bool open = false;
  bool in_quotes = false;
  bool in_symbol_list = false;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!open) {
      const std::size_t first = line.find_first_not_of(" \t");
      if (first == std::string::npos) continue;
      const std::string_view body = std::string_view(line).substr(first);
      // The symbol list after NS_ is one indented keyword per line: names, not statements.
      const bool indented = first > 0;
      if (body.rfind("NS_", 0) == 0) {
        in_symbol_list = true;
        continue;
      }
      if (in_symbol_list && indented && body.find_first_of(" \t") == std::string_view::npos) {
        continue;
      }
      in_symbol_list = false;
      const bool single_line = body.rfind("BO_ ", 0) == 0 || body.rfind("SG_ ", 0) == 0 ||
                               body.rfind("BU_", 0) == 0 || body.rfind("VERSION", 0) == 0 ||
                               body.rfind("BS_", 0) == 0;
      if (single_line) {
        out.push_back({std::string(body), n});
        continue;
      }
      pending = {"", n};
      open = true;
      in_quotes = false;
    } else {
      pending.text += '\n';
    }
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      pending.text += c;
      if (c == '\\' && in_quotes && i + 1 < line.size()) {
        pending.text += line[++i];
      } else if (c == '"') {
        in_quotes = !in_quotes;
      } else if (c == ';' && !in_quotes) {
        out.push_back(pending);
        open = false;
        // Anything after the ';' on the same line starts a new statement; DBC writers do not do
        // that, so it is ignored rather than parsed.
        break;
      }
    }
  }
  if (open) out.push_back(pending);
  return out;
}

const std::regex kBo(R"re(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)re");
const std::regex kSg(
    R"re(^SG_\s+(\w+)\s*(\w*)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]\s*"((?:[^"\\]|\\.)*)"\s*(.*)$)re");
const std::regex kCmBo(R"re(^CM_\s+BO_\s+(\d+)\s+"((?:[^"\\]|\\.)*)"\s*;$)re");
const std::regex kCmSg(R"re(^CM_\s+SG_\s+(\d+)\s+(\w+)\s+"((?:[^"\\]|\\.)*)"\s*;$)re");
const std::regex kBaCycle(R"re(^BA_\s+"GenMsgCycleTime"\s+BO_\s+(\d+)\s+(\d+)\s*;$)re");
const std::regex kVal(R"re(^VAL_\s+(\d+)\s+(\w+)\s+((?:-?\d+\s+"(?:[^"\\]|\\.)*"\s*)*);$)re");
const std::regex kValPair(R"re((-?\d+)\s+"((?:[^"\\]|\\.)*)")re");
const std::regex kTx(R"re(^BO_TX_BU_\s+(\d+)\s*:\s*([^;]*);$)re");
const std::regex kVersion(R"re(^VERSION\s+"((?:[^"\\]|\\.)*)"\s*$)re");

struct Parser {
  Dbc dbc;
  std::string error;

  bool fail(int line, const std::string& what) {
    error = "line " + std::to_string(line) + ": " + what;
    return false;
  }

  DbcMessage* by_raw_id(const std::string& s) {
    const std::uint64_t raw = std::stoull(s);
    const bool ext = (raw & kExtendedFlag) != 0;
    for (DbcMessage& m : dbc.messages) {
      if (m.id == (raw & ~std::uint64_t{kExtendedFlag}) && m.extended == ext) return &m;
    }
    return nullptr;
  }

  bool message(const std::smatch& m, int line) {
    DbcMessage msg;
    const std::uint64_t raw = std::stoull(m[1].str());
    msg.extended = (raw & kExtendedFlag) != 0;
    msg.id = static_cast<std::uint32_t>(raw & ~std::uint64_t{kExtendedFlag});
    msg.name = m[2].str();
    msg.dlc = std::stoi(m[3].str());
    msg.transmitter = m[4].str();
    if (!msg.extended && msg.id > 0x7FF) return fail(line, "standard id above 0x7FF");
    if (msg.dlc > 64) return fail(line, "dlc above 64");
    if (dbc.find(msg.id, msg.extended) != nullptr) return fail(line, "duplicate message id");
    dbc.messages.push_back(std::move(msg));
    return true;
  }

  bool signal(const std::smatch& m, int line) {
    if (dbc.messages.empty()) return fail(line, "SG_ before any BO_");
    if (!m[2].str().empty()) return fail(line, "multiplexed signals are not supported");
    DbcSignal s;
    s.name = m[1].str();
    s.start_bit = std::stoi(m[3].str());
    s.bit_length = std::stoi(m[4].str());
    s.little_endian = m[5].str() == "1";
    s.is_signed = m[6].str() == "-";
    if (!to_double(m[7].str(), s.scale) || !to_double(m[8].str(), s.offset) ||
        !to_double(m[9].str(), s.minimum) || !to_double(m[10].str(), s.maximum)) {
      return fail(line, "bad number in signal " + s.name);
    }
    if (s.bit_length < 1 || s.bit_length > 64) return fail(line, "bad signal length");
    s.unit = unescape(m[11].str());
    s.receivers = split_list(m[12].str());
    DbcMessage& msg = dbc.messages.back();
    if (msg.find_signal(s.name) != nullptr) return fail(line, "duplicate signal " + s.name);
    msg.signals.push_back(std::move(s));
    return true;
  }

  bool statement(const Statement& st) {
    const std::string& t = st.text;
    std::smatch m;
    if (t.rfind("BO_TX_BU_", 0) == 0) {
      if (!std::regex_match(t, m, kTx)) return fail(st.line, "malformed BO_TX_BU_");
      DbcMessage* msg = by_raw_id(m[1].str());
      if (msg == nullptr) return fail(st.line, "BO_TX_BU_ for an unknown message");
      msg->extra_transmitters = split_list(m[2].str());
      return true;
    }
    if (t.rfind("BO_ ", 0) == 0) {
      if (!std::regex_match(t, m, kBo)) return fail(st.line, "malformed BO_");
      return message(m, st.line);
    }
    if (t.rfind("SG_ ", 0) == 0) {
      if (!std::regex_match(t, m, kSg)) return fail(st.line, "malformed SG_");
      return signal(m, st.line);
    }
    if (t.rfind("VERSION", 0) == 0) {
      if (!std::regex_match(t, m, kVersion)) return fail(st.line, "malformed VERSION");
      dbc.version = unescape(m[1].str());
      return true;
    }
    if (t.rfind("BU_", 0) == 0) {
      const std::size_t colon = t.find(':');
      if (colon == std::string::npos) return fail(st.line, "malformed BU_");
      dbc.nodes = split_list(t.substr(colon + 1));
      return true;
    }
    if (t.rfind("CM_ BO_", 0) == 0) {
      if (!std::regex_match(t, m, kCmBo)) return fail(st.line, "malformed CM_ BO_");
      DbcMessage* msg = by_raw_id(m[1].str());
      if (msg == nullptr) return fail(st.line, "comment for an unknown message");
      msg->comment = unescape(m[2].str());
      return true;
    }
    if (t.rfind("CM_ SG_", 0) == 0) {
      if (!std::regex_match(t, m, kCmSg)) return fail(st.line, "malformed CM_ SG_");
      DbcMessage* msg = by_raw_id(m[1].str());
      if (msg == nullptr) return fail(st.line, "comment for an unknown message");
      for (DbcSignal& s : msg->signals) {
        if (s.name == m[2].str()) {
          s.comment = unescape(m[3].str());
          return true;
        }
      }
      return fail(st.line, "comment for an unknown signal");
    }
    if (t.rfind("BA_ \"GenMsgCycleTime\"", 0) == 0) {
      if (!std::regex_match(t, m, kBaCycle)) return fail(st.line, "malformed GenMsgCycleTime");
      DbcMessage* msg = by_raw_id(m[1].str());
      if (msg == nullptr) return fail(st.line, "attribute for an unknown message");
      msg->cycle_time_ms = std::stoi(m[2].str());
      return true;
    }
    if (t.rfind("VAL_ ", 0) == 0) {
      if (!std::regex_match(t, m, kVal)) return fail(st.line, "malformed VAL_");
      DbcMessage* msg = by_raw_id(m[1].str());
      if (msg == nullptr) return fail(st.line, "VAL_ for an unknown message");
      for (DbcSignal& s : msg->signals) {
        if (s.name != m[2].str()) continue;
        const std::string pairs = m[3].str();
        for (std::sregex_iterator it(pairs.begin(), pairs.end(), kValPair), end; it != end; ++it) {
          s.value_names[std::stoll((*it)[1].str())] = unescape((*it)[2].str());
        }
        return true;
      }
      return fail(st.line, "VAL_ for an unknown signal");
    }
    // NS_ entries, BS_, CM_ of the network or nodes, attribute definitions, ...: not needed.
    return true;
  }
};

}  // namespace

const DbcSignal* DbcMessage::find_signal(std::string_view n) const {
  for (const DbcSignal& s : signals) {
    if (s.name == n) return &s;
  }
  return nullptr;
}

const DbcMessage* Dbc::find(std::uint32_t id, bool extended) const {
  for (const DbcMessage& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const DbcMessage* Dbc::find(std::string_view n) const {
  for (const DbcMessage& m : messages) {
    if (m.name == n) return &m;
  }
  return nullptr;
}

DbcParseResult parse_dbc(std::string_view text) {
  Parser p;
  for (const Statement& st : split_statements(text)) {
    if (!p.statement(st)) return {std::nullopt, p.error};
  }
  if (p.dbc.messages.empty()) return {std::nullopt, "no BO_ message in the file"};
  return {std::move(p.dbc), ""};
}

DbcParseResult load_dbc_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {std::nullopt, "cannot open " + path};
  std::ostringstream s;
  s << in.rdbuf();
  DbcParseResult r = parse_dbc(s.str());
  if (!r.dbc) r.error = path + ": " + r.error;
  return r;
}

bool extract_raw(const DbcSignal& s, const std::vector<std::uint8_t>& data, std::int64_t& raw) {
  const auto bit = [&](int pos) { return (data[pos / 8] >> (pos % 8)) & 1u; };
  std::uint64_t v = 0;
  if (s.little_endian) {
    if (s.start_bit + s.bit_length > 8 * static_cast<int>(data.size())) return false;
    for (int i = s.bit_length - 1; i >= 0; --i) v = (v << 1) | bit(s.start_bit + i);
  } else {
    // Motorola: start_bit is the most significant bit; walk down a byte, then to the next byte's
    // top bit.
    int pos = s.start_bit;
    for (int i = 0; i < s.bit_length; ++i) {
      if (pos < 0 || pos >= 8 * static_cast<int>(data.size())) return false;
      v = (v << 1) | bit(pos);
      pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    }
  }
  if (s.is_signed && s.bit_length < 64 && ((v >> (s.bit_length - 1)) & 1u) != 0) {
    v |= ~((std::uint64_t{1} << s.bit_length) - 1u);
  }
  raw = static_cast<std::int64_t>(v);
  return true;
}

}  // namespace sb::protocol
