#include "policies/pool_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <system_error>

#include "firmware/topology/edges.hpp"

namespace sb::policies {
namespace {

// ordered_json keeps the keys of origin.config in the order the file gave them.
using Json = nlohmann::ordered_json;

// Index = FaceKind, the order of fw::PoolTargets.
constexpr std::array<const char*, sb::pool::kCanonicalStates> kKindNames{"closed", "open"};

const double kUnitsPerMetre = std::round(1.0 / fw::kPoolLengthUnit_m);

[[noreturn]] void fail(std::string_view source, const std::string& problem) {
  std::string line = std::string(source) + ": " + problem;
  // One line, whatever the problem quotes from the file.
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  throw PoolFileError(line);
}

// The shortest text that reads back as the same value: 0.6f prints as "0.6".
template <typename T>
std::string shortest(T v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

// "a string (\"nan\")", "null", "an array", ... for wrong-type messages.
std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::string:
      return "a string (" + j.dump() + ")";
    case Json::value_t::boolean:
      return std::string("a boolean (") + (j.get<bool>() ? "true" : "false") + ")";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      return "a number (" + j.dump() + ")";
  }
}

// nlohmann's what() starts with "[json.exception.<kind>.<id>] ", which says nothing to a user.
std::string without_tag(const std::string& what) {
  const auto end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

// nlohmann reports an overflowing number as "number overflow parsing '1e400'" with no position;
// find the literal in the text for the line and column.
std::string locate_overflow(std::string_view text, const std::string& what) {
  const auto open = what.find('\'');
  const auto close = what.rfind('\'');
  if (open == std::string::npos || close <= open) return what;
  const std::string literal = what.substr(open + 1, close - open - 1);
  const auto at = text.find(literal);
  if (at == std::string_view::npos) return what;
  const auto line = 1 + std::count(text.begin(), text.begin() + at, '\n');
  const auto line_start = text.rfind('\n', at);
  const auto column = at - (line_start == std::string_view::npos ? 0 : line_start + 1) + 1;
  return "number " + literal + " at line " + std::to_string(line) + ", column " +
         std::to_string(column) + " is too large (not a finite length)";
}

class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& problem) const { policies::fail(source_, problem); }

  const Json& field(const Json& object, const char* key, const std::string& path) const {
    const auto it = object.find(key);
    if (it == object.end()) fail("missing field " + path);
    return *it;
  }

  void only_fields(const Json& object, std::initializer_list<std::string_view> known,
                   const std::string& prefix) const {
    for (const auto& [key, value] : object.items()) {
      bool ok = false;
      for (const auto k : known) ok = ok || key == k;
      if (!ok) fail(std::string("unknown field ").append(prefix).append(key));
    }
  }

  void expect_object(const Json& j, const std::string& path) const {
    if (!j.is_object()) fail(path + " is " + describe(j) + ", expected an object");
  }

  std::string string_field(const Json& object, const char* key, const std::string& path) const {
    const Json& j = field(object, key, path);
    if (!j.is_string()) fail(path + " is " + describe(j) + ", expected a string");
    return j.get<std::string>();
  }

  std::uint64_t unsigned_field(const Json& object, const char* key, const std::string& path,
                               std::uint64_t max) const {
    const Json& j = field(object, key, path);
    if (!j.is_number_unsigned() || j.get<std::uint64_t>() > max) {
      fail(path + " is " + describe(j) + ", expected an integer from 0 to " + std::to_string(max));
    }
    return j.get<std::uint64_t>();
  }

  std::array<float, topo::kCables> targets(const Json& array, const std::string& path) const {
    if (!array.is_array()) fail(path + " is " + describe(array) + ", expected an array");
    if (array.size() != topo::kCables) {
      fail(path + " has " + std::to_string(array.size()) + " values, expected " +
           std::to_string(topo::kCables) + " (one per role)");
    }
    const fw::RestLengthLimits limits{};
    std::array<float, topo::kCables> out{};
    for (int r = 0; r < topo::kCables; ++r) {
      const Json& j = array[static_cast<std::size_t>(r)];
      const std::string at = path + "[" + std::to_string(r) + "]";
      const topo::Edge cable = topo::kCableEdges[r];
      const std::string role = " (role " + std::to_string(r) + ", cable " +
                               std::to_string(cable.a) + "-" + std::to_string(cable.b) + ")";
      if (!j.is_number()) {
        fail(at + role + " is " + describe(j) + ", expected a length in metres" +
             (j.is_null() || j.is_string() ? " (NaN and infinity are not lengths)" : ""));
      }
      const double v = j.get<double>();
      // The parser already refuses overflowing literals; this keeps any non-finite value out
      // whatever the parser does.
      if (!std::isfinite(v)) fail(at + role + " is not finite (" + shortest(v) + ")");
      // Range-check the double first: casting a huge value to float is undefined.
      bool in_range = v >= 0.0 && v <= 2.0 * limits.max_m;
      if (in_range) {
        // Judge the length the firmware would store, exactly as fw::parse_pool judges it.
        const float stored = fw::decode_pool_length(fw::encode_pool_length(static_cast<float>(v)));
        in_range = stored >= limits.min_m && stored <= limits.max_m;
        out[r] = stored;
      }
      if (!in_range) {
        fail(at + role + " = " + shortest(v) + " m is outside the rest-length limits " +
             shortest(limits.min_m) + "-" + shortest(limits.max_m) + " m");
      }
    }
    return out;
  }

  // Exactly 2 * N lowercase or uppercase hex digits.
  template <std::size_t N>
  void hex_field(const Json& object, const char* key, const std::string& path,
                 std::array<std::uint8_t, N>& out) const {
    const std::string text = string_field(object, key, path);
    bool ok = text.size() == 2 * N;
    for (std::size_t i = 0; ok && i < N; ++i) {
      const auto r = std::from_chars(text.data() + 2 * i, text.data() + 2 * i + 2, out[i], 16);
      ok = r.ec == std::errc{} && r.ptr == text.data() + 2 * i + 2;
    }
    if (!ok) fail(path + " must be " + std::to_string(2 * N) + " hex digits");
  }

  std::uint32_t crc(const Json& object) const {
    const Json& j = field(object, "crc32", "crc32");
    const std::string text = j.is_string() ? j.get<std::string>() : std::string();
    bool ok = text.size() == 10 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
    std::uint32_t v = 0;
    if (ok) {
      const auto r = std::from_chars(text.data() + 2, text.data() + text.size(), v, 16);
      ok = r.ec == std::errc{} && r.ptr == text.data() + text.size();
    }
    if (!ok) fail("crc32 is " + describe(j) + ", expected a string \"0x\" and 8 hex digits");
    return v;
  }

 private:
  std::string_view source_;
};

PoolOrigin read_origin(const Reader& in, const Json& doc) {
  const Json& o = in.field(doc, "origin", "origin");
  in.expect_object(o, "origin");
  in.only_fields(o, {"kind", "command", "seed", "config", "fitness"}, "origin.");
  PoolOrigin origin;
  origin.kind = in.string_field(o, "kind", "origin.kind");
  if (origin.kind.empty()) in.fail("origin.kind is empty");
  origin.command = in.string_field(o, "command", "origin.command");
  origin.seed =
      in.unsigned_field(o, "seed", "origin.seed", std::numeric_limits<std::uint64_t>::max());
  const Json& config = in.field(o, "config", "origin.config");
  in.expect_object(config, "origin.config");
  origin.config_json = config.dump();
  if (const auto it = o.find("fitness"); it != o.end()) {
    in.expect_object(*it, "origin.fitness");
    origin.fitness_json = it->dump();
  }
  return origin;
}

// Parses text that is meant to hold one JSON object (origin.config / origin.fitness on save).
Json object_from_text(std::string_view text, const char* what) {
  Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) fail("pool metadata", std::string(what) + " is not a JSON object");
  return j;
}

// Indents every line after the first, to nest a dump(2) inside the hand-laid-out file.
std::string indent(const std::string& text, const std::string& pad) {
  std::string out;
  for (const char c : text) {
    out += c;
    if (c == '\n') out += pad;
  }
  return out;
}

}  // namespace

std::string crc32_text(std::uint32_t crc32) {
  std::array<char, 11> buf{};
  std::snprintf(buf.data(), buf.size(), "0x%08x", crc32);
  return buf.data();
}

PoolFile parse_pool_file(std::string_view json_text, std::string_view source) {
  const Reader in(source);
  Json doc;
  try {
    doc = Json::parse(json_text);
  } catch (const Json::parse_error& e) {
    // "parse error at line L, column C: syntax error while parsing ..."
    in.fail("not JSON: " + without_tag(e.what()));
  } catch (const Json::out_of_range& e) {
    // A number literal beyond double (1e400): the only non-finite value JSON text can spell.
    in.fail("not JSON: " + locate_overflow(json_text, without_tag(e.what())));
  }
  in.expect_object(doc, "the top level");

  // The format first: a file of another format is reported as that, not as its first oddity.
  const std::string format = in.string_field(doc, "format", "format");
  if (format != kPoolFileFormat) {
    in.fail("unknown format \"" + format + "\", expected \"" + std::string(kPoolFileFormat) + "\"");
  }
  in.only_fields(
      doc, {"format", "version", "description", "origin", "targets_m", "crc32", "signature"}, "");

  PoolFile file;
  const auto version = static_cast<std::uint32_t>(
      in.unsigned_field(doc, "version", "version", std::numeric_limits<std::uint32_t>::max()));
  file.metadata.description = in.string_field(doc, "description", "description");
  file.metadata.origin = read_origin(in, doc);

  const Json& targets = in.field(doc, "targets_m", "targets_m");
  in.expect_object(targets, "targets_m");
  in.only_fields(targets, {kKindNames[0], kKindNames[1]}, "targets_m.");
  fw::PoolTargets targets_m{};
  for (int k = 0; k < sb::pool::kCanonicalStates; ++k) {
    const std::string path = std::string("targets_m.") + kKindNames[k];
    targets_m[k] = in.targets(in.field(targets, kKindNames[k], path), path);
  }

  file.pool = fw::make_pool(version, targets_m);
  const std::uint32_t written = in.crc(doc);
  if (written != file.pool.crc32) {
    in.fail("crc32 " + crc32_text(written) + " does not match the targets (" +
            crc32_text(file.pool.crc32) + ")");
  }
  if (const auto it = doc.find("signature"); it != doc.end()) {
    in.expect_object(*it, "signature");
    in.only_fields(*it, {"key_id", "ed25519"}, "signature.");
    PoolFileSignature sig;
    in.hex_field(*it, "key_id", "signature.key_id", sig.key_id);
    in.hex_field(*it, "ed25519", "signature.ed25519", sig.ed25519);
    file.signature = sig;
  }
  return file;
}

PoolFile read_pool_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path.string(), "cannot open: " + std::generic_category().message(errno));
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) fail(path.string(), "read failed");
  return parse_pool_file(text.str(), path.string());
}

fw::Pool load_pool_file(const std::filesystem::path& path) {
  return read_pool_file(path).pool;
}

namespace {

Json origin_json(const PoolMetadata& metadata) {
  Json origin;
  origin["kind"] = metadata.origin.kind;
  origin["command"] = metadata.origin.command;
  origin["seed"] = metadata.origin.seed;
  origin["config"] = object_from_text(metadata.origin.config_json, "origin.config_json");
  if (!metadata.origin.fitness_json.empty()) {
    origin["fitness"] = object_from_text(metadata.origin.fitness_json, "origin.fitness_json");
  }
  return origin;
}

std::string hex_bytes(std::span<const std::uint8_t> bytes) {
  std::string out;
  for (const std::uint8_t b : bytes) {
    std::array<char, 3> buf{};
    std::snprintf(buf.data(), buf.size(), "%02x", b);
    out += buf.data();
  }
  return out;
}

std::string format_checked(const fw::Pool& pool, const PoolMetadata& metadata,
                           const std::optional<PoolFileSignature>& signature) {
  const fw::Pool q = fw::make_pool(pool.version, pool.targets_m);
  const Json origin = origin_json(metadata);

  std::string out = "{\n";
  out += "  \"format\": " + Json(std::string(kPoolFileFormat)).dump() + ",\n";
  out += "  \"version\": " + std::to_string(q.version) + ",\n";
  out += "  \"description\": " + Json(metadata.description).dump() + ",\n";
  out += "  \"origin\": " + indent(origin.dump(2), "  ") + ",\n";
  out += "  \"targets_m\": {\n";
  for (int k = 0; k < sb::pool::kCanonicalStates; ++k) {
    out += std::string("    \"") + kKindNames[k] + "\": [";
    for (int r = 0; r < topo::kCables; ++r) {
      // Six roles a line, in role order; the exact 0.1 mm value, not the float's long expansion.
      out += (r % 6 == 0) ? "\n      " : " ";
      // Integer units over an exact integer divisor: the nearest double to the 0.1 mm value.
      const double units = fw::encode_pool_length(q.targets_m[k][r]);
      out += shortest(units / kUnitsPerMetre);
      if (r + 1 < topo::kCables) out += ",";
    }
    out += std::string("\n    ]") + (k + 1 < sb::pool::kCanonicalStates ? "," : "") + "\n";
  }
  out += "  },\n";
  out += "  \"crc32\": \"" + crc32_text(q.crc32) + "\"";
  if (signature) {
    out += ",\n  \"signature\": {\n";
    out += "    \"key_id\": \"" + hex_bytes(signature->key_id) + "\",\n";
    out += "    \"ed25519\": \"" + hex_bytes(signature->ed25519) + "\"\n";
    out += "  }";
  }
  out += "\n}\n";

  // Refuse to write what would not load back (a target out of range, say).
  parse_pool_file(out, "pool to save");
  return out;
}

}  // namespace

std::string format_pool_file(const fw::Pool& pool, const PoolMetadata& metadata) {
  return format_pool_file(PoolFile{pool, metadata, std::nullopt});
}

std::string format_pool_file(const PoolFile& file) {
  try {
    return format_checked(file.pool, file.metadata, file.signature);
  } catch (const Json::exception& e) {
    // Invalid UTF-8 in a string, say: dump() refuses it.
    fail("pool to save", without_tag(e.what()));
  }
}

std::string provenance_text(const PoolMetadata& metadata) {
  try {
    Json j;
    j["description"] = metadata.description;
    j["origin"] = origin_json(metadata);
    return j.dump();
  } catch (const Json::exception& e) {
    fail("pool provenance", without_tag(e.what()));
  }
}

void save_pool_file(const std::filesystem::path& path, const fw::Pool& pool,
                    const PoolMetadata& metadata) {
  const std::string text = format_pool_file(pool, metadata);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) fail(tmp.string(), "cannot create: " + std::generic_category().message(errno));
    f << text;
    f.flush();
    if (!f) fail(tmp.string(), "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail(path.string(), "cannot replace: " + ec.message());
  }
}

}  // namespace sb::policies
