// Pool files and the built-in table: the compiled table is bit-identical to its file; the generator
// emits exact literals; every malformed file is one clear line, from the library and from
// superball-poolgen (exit 1, nothing written); save/load round-trips; the committed seed pool is
// what superball-seedpool derives.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <bit>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "policies/generated_pool.hpp"
#include "policies/pool_file.hpp"
#include "tests/hal/temp_dir.hpp"

namespace sb::policies {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

using sb::test::TempDir;

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

struct RunResult {
  int exit_code = -1;
  std::string stderr_text;
};

// Runs a built tool with stderr captured; arguments are paths under our own temp dir.
RunResult run(const std::string& tool, const std::string& args, const TempDir& dir) {
  const fs::path err = dir.file("stderr.txt");
  const std::string cmd = "'" + tool + "' " + args + " 2>'" + err.string() + "' >/dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(err)};
}

bool same_bits(const fw::Pool& a, const fw::Pool& b) {
  if (a.version != b.version || a.crc32 != b.crc32) return false;
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < topo::kCables; ++r) {
      if (std::bit_cast<std::uint32_t>(a.targets_m[k][r]) !=
          std::bit_cast<std::uint32_t>(b.targets_m[k][r])) {
        return false;
      }
    }
  }
  return true;
}

// 48 distinct in-range lengths that are not on the 0.1 mm grid, so quantisation is exercised.
fw::Pool sample_pool() {
  fw::PoolTargets t{};
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < topo::kCables; ++r) {
      t[k][r] = 0.61234f + 0.0101f * static_cast<float>(k * topo::kCables + r);
    }
  }
  return fw::make_pool(7, t);
}

PoolMetadata sample_metadata() {
  PoolMetadata m;
  m.description = "test pool: \"quoted\", a back\\slash, a newline\nand UTF-8 (\xc3\xa9)";
  m.origin.kind = "evolved";
  m.origin.command = "superball train --seed 42";
  m.origin.seed = 42;
  m.origin.config_json = R"({"zeta":1,"alpha":{"episode_s":60,"teams":50}})";
  m.origin.fitness_json = R"({"mean_m":3.5,"best_m":7.25})";
  return m;
}

// "(role 3, cable 0-11)": how the messages name a role.
std::string role_text(int r) {
  const topo::Edge e = topo::kCableEdges[r];
  return "(role " + std::to_string(r) + ", cable " + std::to_string(e.a) + "-" +
         std::to_string(e.b) + ")";
}

// The text with the first closed target's number replaced: for what JSON values cannot hold.
std::string replace_first_target(std::string text, const std::string& token) {
  const auto list = text.find("\"closed\": [");
  const auto start = text.find_first_of("0123456789", list);
  const auto end = text.find_first_of(",\n ", start);
  return text.replace(start, end - start, token);
}

// A valid pool file as JSON, for the malformed cases to break one thing at a time.
Json valid_doc() {
  return Json::parse(format_pool_file(sample_pool(), sample_metadata()));
}

TEST(BuiltinPool, IsBitIdenticalToItsPoolFile) {
  const fw::Pool from_file = load_pool_file(SB_BUILTIN_POOL_FILE);
  EXPECT_TRUE(same_bits(kBuiltinPool, from_file));
  EXPECT_EQ(kBuiltinPool.crc32, fw::pool_targets_crc32(kBuiltinPool.targets_m));
  EXPECT_TRUE(fs::path(SB_BUILTIN_POOL_FILE).string().ends_with(kBuiltinPoolSource))
      << kBuiltinPoolSource;
  EXPECT_EQ(read_pool_file(SB_BUILTIN_POOL_FILE).metadata.description, kBuiltinPoolDescription);
}

TEST(BuiltinPool, PassesTheFirmwaresOwnRecordValidation) {
  std::array<std::uint8_t, fw::kPoolRecordBytes> record{};
  ASSERT_EQ(fw::serialize_pool(kBuiltinPool, record), fw::kPoolRecordBytes);
  fw::Pool parsed;
  ASSERT_EQ(fw::parse_pool(record, fw::RestLengthLimits{}, parsed), fw::PoolError::kOk);
  EXPECT_TRUE(same_bits(parsed, kBuiltinPool));
}

TEST(Generator, EmitsExactLiteralsForAnyPoolFile) {
  TempDir dir;
  const fw::Pool pool = sample_pool();
  save_pool_file(dir.file("p.json"), pool, sample_metadata());
  const fs::path out = dir.path() / "gen";
  const RunResult gen = run(
      SB_POOLGEN,
      "--pool '" + dir.file("p.json").string() + "' --out '" + out.string() + "' --name test", dir);
  ASSERT_EQ(gen.exit_code, 0) << gen.stderr_text;
  const std::string code = read_text(out / "test_pool.cpp");
  ASSERT_FALSE(code.empty());

  // The 48 hex-float literals, in table order, read back to the very same floats.
  std::vector<float> literals;
  std::istringstream lines(code);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find_first_not_of(' ');
    if (at != std::string::npos && line.compare(at, 2, "0x") == 0 && line.find("f,") != line.npos) {
      literals.push_back(std::strtof(line.c_str() + at, nullptr));
    }
  }
  ASSERT_EQ(literals.size(), 48u);
  for (int k = 0; k < pool::kCanonicalStates; ++k) {
    for (int r = 0; r < topo::kCables; ++r) {
      EXPECT_EQ(std::bit_cast<std::uint32_t>(literals[k * topo::kCables + r]),
                std::bit_cast<std::uint32_t>(pool.targets_m[k][r]))
          << "kind " << k << " role " << r;
    }
  }
  char crc[16];
  std::snprintf(crc, sizeof crc, "0x%08xu", pool.crc32);
  EXPECT_NE(code.find(std::string(".crc32 = ") + crc), std::string::npos);
  EXPECT_NE(code.find(".version = 7u"), std::string::npos);
  // Multi-line, quoted metadata cannot break out of the comment or the string literal.
  const std::string description_literal =
      R"~(const char kBuiltinPoolDescription[] = "test pool: \"quoted\", a back\\slash, )~"
      R"~(a newline\012and UTF-8 (\303\251)";)~";
  EXPECT_NE(code.find(description_literal), std::string::npos) << code;
}

struct Malformed {
  const char* name;
  std::function<std::string()> text;  // the file's content
  std::string expected;               // a part of the one-line message
};

std::string with(const std::function<void(Json&)>& edit) {
  Json doc = valid_doc();
  edit(doc);
  return doc.dump(2);
}

std::string crc_hex(const Json& doc) {
  return doc["crc32"].get<std::string>();
}

std::vector<Malformed> malformed_cases() {
  const std::string real_crc = crc_hex(valid_doc());
  return {
      {"not_json", [] { return std::string("{\n  \"format\": \"superball-pool/1\",\n  oops\n}"); },
       "not JSON: parse error at line 3, column 3"},
      {"empty", [] { return std::string(); }, "not JSON: parse error at line 1, column 1"},
      {"nan_literal", [] { return replace_first_target(valid_doc().dump(2), "NaN"); },
       "not JSON: parse error at line"},
      {"top_level_array", [] { return std::string("[1, 2]"); },
       "the top level is an array, expected an object"},
      {"missing_format", [] { return with([](Json& d) { d.erase("format"); }); },
       "missing field format"},
      {"unknown_format", [] { return with([](Json& d) { d["format"] = "superball-pool/2"; }); },
       "unknown format \"superball-pool/2\", expected \"superball-pool/1\""},
      {"format_not_string", [] { return with([](Json& d) { d["format"] = 1; }); },
       "format is a number (1), expected a string"},
      {"unknown_field", [] { return with([](Json& d) { d["target_m"] = Json::object(); }); },
       "unknown field target_m"},
      {"missing_version", [] { return with([](Json& d) { d.erase("version"); }); },
       "missing field version"},
      {"version_string", [] { return with([](Json& d) { d["version"] = "1"; }); },
       "version is a string (\"1\"), expected an integer from 0 to 4294967295"},
      {"version_negative", [] { return with([](Json& d) { d["version"] = -1; }); },
       "version is a number (-1), expected an integer"},
      {"version_too_big", [] { return with([](Json& d) { d["version"] = 4294967296ull; }); },
       "version is a number (4294967296), expected an integer"},
      {"version_fraction", [] { return with([](Json& d) { d["version"] = 1.5; }); },
       "version is a number (1.5), expected an integer"},
      {"missing_description", [] { return with([](Json& d) { d.erase("description"); }); },
       "missing field description"},
      {"missing_origin", [] { return with([](Json& d) { d.erase("origin"); }); },
       "missing field origin"},
      {"missing_origin_kind", [] { return with([](Json& d) { d["origin"].erase("kind"); }); },
       "missing field origin.kind"},
      {"origin_seed_string", [] { return with([](Json& d) { d["origin"]["seed"] = "42"; }); },
       "origin.seed is a string (\"42\"), expected an integer"},
      {"origin_config_array",
       [] { return with([](Json& d) { d["origin"]["config"] = Json::array(); }); },
       "origin.config is an array, expected an object"},
      {"origin_fitness_number", [] { return with([](Json& d) { d["origin"]["fitness"] = 3; }); },
       "origin.fitness is a number (3), expected an object"},
      {"missing_targets", [] { return with([](Json& d) { d.erase("targets_m"); }); },
       "missing field targets_m"},
      {"missing_open", [] { return with([](Json& d) { d["targets_m"].erase("open"); }); },
       "missing field targets_m.open"},
      {"unknown_kind", [] { return with([](Json& d) { d["targets_m"]["ajar"] = Json::array(); }); },
       "unknown field targets_m.ajar"},
      {"open_not_array", [] { return with([](Json& d) { d["targets_m"]["open"] = 0.9; }); },
       "targets_m.open is a number (0.9), expected an array"},
      {"open_23_values", [] { return with([](Json& d) { d["targets_m"]["open"].erase(23); }); },
       "targets_m.open has 23 values, expected 24 (one per role)"},
      {"closed_25_values",
       [] { return with([](Json& d) { d["targets_m"]["closed"].push_back(0.9); }); },
       "targets_m.closed has 25 values, expected 24"},
      {"nan_string", [] { return with([](Json& d) { d["targets_m"]["closed"][3] = "nan"; }); },
       "targets_m.closed[3] " + role_text(3) +
           " is a string (\"nan\"), expected a length in "
           "metres (NaN and infinity are not lengths)"},
      {"null_target", [] { return with([](Json& d) { d["targets_m"]["open"][0] = nullptr; }); },
       "targets_m.open[0] " + role_text(0) + " is null, expected a length in metres"},
      {"boolean_target", [] { return with([](Json& d) { d["targets_m"]["open"][1] = true; }); },
       "targets_m.open[1] " + role_text(1) + " is a boolean (true), expected a length"},
      {"infinite_target", [] { return replace_first_target(valid_doc().dump(2), "1e400"); },
       "not JSON: number 1e400 at line "},
      {"too_long", [] { return with([](Json& d) { d["targets_m"]["open"][7] = 1.25; }); },
       "targets_m.open[7] " + role_text(7) +
           " = 1.25 m is outside the rest-length limits "
           "0.6-1.1 m"},
      {"too_short", [] { return with([](Json& d) { d["targets_m"]["closed"][23] = 0.5999; }); },
       "targets_m.closed[23] " + role_text(23) + " = 0.5999 m is outside the rest-length limits"},
      {"negative", [] { return with([](Json& d) { d["targets_m"]["closed"][10] = -0.9; }); },
       "targets_m.closed[10] " + role_text(10) + " = -0.9 m is outside"},
      {"huge", [] { return with([](Json& d) { d["targets_m"]["closed"][11] = 1e30; }); },
       "targets_m.closed[11] " + role_text(11) + " = 1e+30 m is outside"},
      {"missing_crc", [] { return with([](Json& d) { d.erase("crc32"); }); },
       "missing field crc32"},
      {"crc_number", [] { return with([](Json& d) { d["crc32"] = 12345; }); },
       "crc32 is a number (12345), expected a string \"0x\" and 8 hex digits"},
      {"crc_no_prefix",
       [] { return with([](Json& d) { d["crc32"] = crc_hex(d).substr(2) + "00"; }); },
       "expected a string \"0x\" and 8 hex digits"},
      {"crc_wrong", [] { return with([](Json& d) { d["crc32"] = "0x00000000"; }); },
       "crc32 0x00000000 does not match the targets (" + real_crc + ")"},
      {"edited_without_crc",
       [] { return with([](Json& d) { d["targets_m"]["open"][5] = 0.9001; }); },
       "crc32 " + real_crc + " does not match the targets (0x"},
  };
}

TEST(PoolFileErrors, EveryMalformedFileIsOneClearLineFromLibraryAndGenerator) {
  TempDir dir;
  for (const Malformed& c : malformed_cases()) {
    SCOPED_TRACE(c.name);
    const fs::path file = dir.file(std::string(c.name) + ".json");
    write_text(file, c.text());

    std::string message;
    try {
      load_pool_file(file);
      ADD_FAILURE() << "accepted";
      continue;
    } catch (const PoolFileError& e) {
      message = e.what();
    }
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;  // names the file first
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;

    const fs::path out = dir.path() / (std::string(c.name) + "_out");
    const RunResult r =
        run(SB_POOLGEN, "--pool '" + file.string() + "' --out '" + out.string() + "'", dir);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.stderr_text, "superball-poolgen: " + message + "\n");
    EXPECT_FALSE(fs::exists(out / "builtin_pool.cpp"));
  }
}

TEST(PoolFileErrors, MissingFileIsNamed) {
  TempDir dir;
  try {
    load_pool_file(dir.file("absent.json"));
    FAIL() << "accepted";
  } catch (const PoolFileError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.file("absent.json").string() + ": cannot open: No such file or directory");
  }
}

TEST(PoolFile, SaveThenLoadRoundTrips) {
  TempDir dir;
  const fw::Pool pool = sample_pool();
  const PoolMetadata meta = sample_metadata();
  save_pool_file(dir.file("p.json"), pool, meta);
  const PoolFile back = read_pool_file(dir.file("p.json"));
  EXPECT_TRUE(same_bits(back.pool, pool));
  EXPECT_EQ(back.metadata.description, meta.description);
  EXPECT_EQ(back.metadata.origin.kind, meta.origin.kind);
  EXPECT_EQ(back.metadata.origin.command, meta.origin.command);
  EXPECT_EQ(back.metadata.origin.seed, meta.origin.seed);
  EXPECT_EQ(back.metadata.origin.config_json, meta.origin.config_json);  // key order kept
  EXPECT_EQ(back.metadata.origin.fitness_json, meta.origin.fitness_json);
  // Saving what was loaded gives the same text: files diff cleanly after a load/save cycle.
  EXPECT_EQ(format_pool_file(back.pool, back.metadata), read_text(dir.file("p.json")));
  EXPECT_FALSE(fs::exists(dir.file("p.json.tmp")));
}

TEST(PoolFile, TargetsAreQuantisedAndTheCrcIsTheFirmwares) {
  Json doc = valid_doc();
  doc["targets_m"]["closed"][0] = 0.90234;
  fw::PoolTargets t = sample_pool().targets_m;
  t[0][0] = 0.90234f;
  const fw::Pool expected = fw::make_pool(7, t);
  char crc[11];
  std::snprintf(crc, sizeof crc, "0x%08x", expected.crc32);
  doc["crc32"] = crc;
  const fw::Pool got = parse_pool_file(doc.dump(), "mem").pool;
  EXPECT_TRUE(same_bits(got, expected));
  EXPECT_EQ(fw::encode_pool_length(got.targets_m[0][0]), 9023);
}

TEST(PoolFile, LimitsThemselvesAreAccepted) {
  fw::Pool pool = sample_pool();
  pool.targets_m[0][0] = 0.6f;
  pool.targets_m[1][23] = 1.1f;
  const PoolFile back = parse_pool_file(format_pool_file(pool, sample_metadata()), "mem");
  EXPECT_EQ(back.pool.targets_m[0][0], 0.6f);
  EXPECT_EQ(back.pool.targets_m[1][23], 1.1f);
}

TEST(PoolFile, SaveRefusesWhatWouldNotLoadAndKeepsTheOldFile) {
  TempDir dir;
  save_pool_file(dir.file("p.json"), sample_pool(), sample_metadata());
  const std::string before = read_text(dir.file("p.json"));
  fw::Pool bad = sample_pool();
  bad.targets_m[1][4] = 1.3f;
  EXPECT_THROW(save_pool_file(dir.file("p.json"), bad, sample_metadata()), PoolFileError);
  PoolMetadata bad_meta = sample_metadata();
  bad_meta.origin.config_json = "[1]";
  EXPECT_THROW(save_pool_file(dir.file("p.json"), sample_pool(), bad_meta), PoolFileError);
  bad_meta = sample_metadata();
  bad_meta.description = "not UTF-8: \xff";
  EXPECT_THROW(save_pool_file(dir.file("p.json"), sample_pool(), bad_meta), PoolFileError);
  EXPECT_EQ(read_text(dir.file("p.json")), before);
}

TEST(SeedPool, CommittedSeedIsWhatTheHeuristicDerives) {
  TempDir dir;
  const RunResult r = run(SB_SEEDPOOL, "--out '" + dir.file("seed.json").string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const PoolFile derived = read_pool_file(dir.file("seed.json"));
  const PoolFile committed = read_pool_file(SB_SEED_POOL_FILE);
  EXPECT_TRUE(same_bits(derived.pool, committed.pool))
      << "regenerate with: superball-seedpool --out policies/pools/seed_handwritten.json";
  EXPECT_EQ(committed.metadata.origin.kind, "hand-written");
  for (const auto& kind : committed.pool.targets_m) {
    for (const float t : kind) {
      EXPECT_GE(t, 0.6f);
      EXPECT_LE(t, 1.1f);
    }
  }
  // The open base's flop edge DE lies in the base (h = 0) and the open lean has no floor: it keeps
  // the pretension length L*sqrt(3/8) - 50 N / 3000 N/m = 0.9019 m.
  const int open = static_cast<int>(topo::FaceKind::kOpen);
  const topo::Edge de = topo::kFaceList[pool::first_face_of_kind(topo::FaceKind::kOpen)].edge(0);
  EXPECT_EQ(fw::encode_pool_length(committed.pool.targets_m[open][topo::cable_index(de.a, de.b)]),
            9019);
}

}  // namespace
}  // namespace sb::policies
