// strut-fw --config: every FirmwareConfig field is in the one table (counted against the struct),
// each range is tried at both sides of both bounds, the checks between fields, the file syntax,
// and print -> read gives the same config.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "../hal/temp_dir.hpp"
#include "firmware/app/config_fields.hpp"
#include "firmware/app/config_file.hpp"

namespace sb::fw::app {
namespace {

// How many members an aggregate has: the most initialisers it takes of a type that converts to
// anything (no brace elision, since each converts to the member's own type).
struct Any {
  template <class T>
  operator T() const;  // NOLINT(google-explicit-constructor): only ever unevaluated
};
template <class T, class... A>
constexpr std::size_t member_count() {
  if constexpr (requires { T{A{}..., Any{}}; }) {
    return member_count<T, A..., Any>();
  } else {
    return sizeof...(A);
  }
}

// Counts the table's entries per struct, and checks each struct's count against its members.
struct MemberCheck {
  std::vector<std::string> problems;
  std::size_t count = 0;
  template <class T, class Fields>
  void group(const char* name, T& member, Fields&& fields) {
    MemberCheck inner;
    fields(inner, member);
    if (inner.count != member_count<std::remove_const_t<T>>()) {
      problems.push_back(std::string(name) + ": " + std::to_string(inner.count) + " of " +
                         std::to_string(member_count<std::remove_const_t<T>>()) + " fields");
    }
    problems.insert(problems.end(), inner.problems.begin(), inner.problems.end());
    ++count;
  }
  template <class T, class... B>
  void field(const char*, T&, B...) {
    ++count;
  }
};

TEST(FirmwareConfigFields, EveryFieldOfEveryStructIsListedOnce) {
  FirmwareConfig c;
  MemberCheck top;
  firmware_config_fields(top, c);
  for (const std::string& p : top.problems) ADD_FAILURE() << p;
  EXPECT_EQ(top.count, member_count<FirmwareConfig>())
      << "a FirmwareConfig field is missing from firmware/app/config_fields.hpp";
}

struct ReadResult {
  int bad = 0;
  std::string log;
  FirmwareConfig config;
};

ReadResult read_text(const std::string& text) {
  test::TempDir dir;
  const std::string path = dir.file("strut.conf").string();
  std::ofstream(path) << text;
  ReadResult r;
  std::FILE* log = std::tmpfile();
  r.bad = read_config_file(path.c_str(), r.config, log);
  std::rewind(log);
  char buf[1024];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, log)) > 0;) r.log.append(buf, n);
  std::fclose(log);
  return r;
}

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(FirmwareConfigFile, DefaultsPassAndPrintReadsBackToTheSameConfig) {
  std::FILE* log = std::tmpfile();
  EXPECT_EQ(check_config(FirmwareConfig{}, "defaults", log), 0);
  std::fclose(log);

  FirmwareConfig changed;
  changed.cycle_period_us = 20'000;
  changed.max_target_step_m = 0.0033f;
  changed.recovery.enabled = false;
  changed.recovery.settled_tolerance_m = 0.000123f;
  changed.upload.block_frames = 7;
  std::FILE* out = std::tmpfile();
  write_config(changed, out);
  std::rewind(out);
  std::string text;
  char buf[1024];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, out)) > 0;) text.append(buf, n);
  std::fclose(out);
  EXPECT_NE(text.find("recovery.settled_tolerance_m = "), std::string::npos) << text;
  const ReadResult r = read_text(text);
  EXPECT_EQ(r.bad, 0) << r.log;
  EXPECT_EQ(r.config.cycle_period_us, 20'000u);
  EXPECT_EQ(r.config.max_target_step_m, 0.0033f);
  EXPECT_FALSE(r.config.recovery.enabled);
  EXPECT_EQ(r.config.recovery.settled_tolerance_m, 0.000123f);
  EXPECT_EQ(r.config.upload.block_frames, 7);
  EXPECT_EQ(r.config.status_timeout_us, FirmwareConfig{}.status_timeout_us) << "defaults kept";
}

// For every numeric field: lo and hi accepted, one step beyond each refused, in one line naming
// the field. Values that break a check between fields are no concern here (that is another line).
struct BoundsProbe {
  std::vector<std::string> problems;
  std::string prefix;
  template <class T, class Fields>
  void group(const char* name, T& member, Fields&& fields) {
    BoundsProbe inner;
    inner.prefix = prefix + name + ".";
    fields(inner, member);
    problems.insert(problems.end(), inner.problems.begin(), inner.problems.end());
  }
  template <class T, class B>
  void field(const char* name, T&, B lo_b, B hi_b) {
    const std::string key = prefix + name;
    const T lo = static_cast<T>(lo_b);
    const T hi = static_cast<T>(hi_b);
    T below{}, above{};
    if constexpr (std::is_floating_point_v<T>) {
      below = std::nextafter(lo, -1e30f);
      above = std::nextafter(hi, 1e30f);
    } else {
      below = static_cast<T>(lo - 1);
      above = static_cast<T>(hi + 1);
    }
    expect(key, text(lo), true);
    expect(key, text(hi), true);
    if (!(std::is_unsigned_v<T> && lo == 0)) expect(key, text(below), false);
    expect(key, text(above), false);
  }
  template <class T>
  void field(const char* name, T&) {
    const std::string key = prefix + name;
    expect(key, "true", true);
    expect(key, "false", true);
    expect(key, "yes", false);
  }
  template <class T>
  static std::string text(T v) {
    char buf[40];
    if constexpr (std::is_floating_point_v<T>) {
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));  // exact, for the bounds
    } else {
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    }
    return buf;
  }
  void expect(const std::string& key, const std::string& value, bool ok) {
    const ReadResult r = read_text(key + " = " + value + "\n");
    const std::string first = r.log.substr(0, r.log.find('\n'));
    const bool refused_here = first.find(":1: " + key + " = ") != std::string::npos;
    if (ok == refused_here) {
      problems.push_back(key + " = " + value + (ok ? " refused: " : " taken: ") + r.log);
    }
  }
};

TEST(FirmwareConfigFile, EveryRangeAtBothSidesOfBothBounds) {
  FirmwareConfig c;
  BoundsProbe probe;
  firmware_config_fields(probe, c);
  for (const std::string& p : probe.problems) ADD_FAILURE() << p;
}

TEST(FirmwareConfigFile, ABadFieldIsOneLineAndChangesNothing) {
  const ReadResult r =
      read_text("# a board's settings\n\ncycle_period_us = 0\nface_debounce_samples = 4\n");
  EXPECT_EQ(r.bad, 1);
  EXPECT_EQ(lines(r.log), 1) << r.log;
  EXPECT_NE(r.log.find(":3: cycle_period_us = 0 is out of range 1000..100000"), std::string::npos)
      << r.log;
  EXPECT_EQ(r.config.cycle_period_us, 10'000u);
  EXPECT_EQ(r.config.face_debounce_samples, 4) << "the good line is still read";
}

TEST(FirmwareConfigFile, EachBadLineIsItsOwnLine) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"frobnicate = 1", "unknown key 'frobnicate'"},
      {"recovery = 1", "unknown key 'recovery'"},
      {"cycle_period_us 10000", "'cycle_period_us 10000' is not 'key = value'"},
      {"cycle_period_us = ", "cycle_period_us = '' is not a whole number >= 0"},
      {"cycle_period_us = -5", "is not a whole number >= 0"},
      {"cycle_period_us = 10000us", "is not a whole number >= 0"},
      {"cycle_period_us = 99999999999", "is not a whole number >= 0"},
      {"max_target_step_m = nan", "max_target_step_m = 'nan' is not a number"},
      {"max_target_step_m = 1e99", "is not a number"},
      {"face_debounce_samples = 2.5", "is not a whole number"},
      {"recovery.enabled = 1", "recovery.enabled = '1' is not true or false"},
      {std::string(300, 'x'), "line longer than 255 characters"},
  };
  std::string text;
  for (const auto& c : cases) text += c.first + "\n";
  const ReadResult r = read_text(text);
  EXPECT_EQ(r.bad, static_cast<int>(cases.size()));
  EXPECT_EQ(lines(r.log), static_cast<int>(cases.size())) << r.log;
  for (const auto& c : cases) EXPECT_NE(r.log.find(c.second), std::string::npos) << c.second;

  const ReadResult twice = read_text("goal_timeout_us = 400000\ngoal_timeout_us = 300000\n");
  EXPECT_EQ(twice.bad, 1);
  EXPECT_NE(twice.log.find(":2: goal_timeout_us given twice"), std::string::npos) << twice.log;
  EXPECT_EQ(twice.config.goal_timeout_us, 400'000u);

  const ReadResult missing = read_text("");
  EXPECT_EQ(missing.bad, 0) << "an empty file is the defaults";
  FirmwareConfig c;
  std::FILE* log = std::tmpfile();
  EXPECT_EQ(read_config_file("/nonexistent/strut.conf", c, log), 1);
  std::fclose(log);
}

TEST(FirmwareConfigFile, ChecksBetweenFieldsAtBothSides) {
  // A frame timeout must outlast the period the frames come in.
  EXPECT_EQ(read_text("cycle_period_us = 20000\nstatus_timeout_us = 20001\n").bad, 0);
  const ReadResult r = read_text("cycle_period_us = 20000\nstatus_timeout_us = 20000\n");
  EXPECT_EQ(r.bad, 1);
  EXPECT_NE(r.log.find("status_timeout_us = 20000 must be longer than cycle_period_us = 20000"),
            std::string::npos)
      << r.log;
  EXPECT_EQ(read_text("sensor_timeout_us = 10000\n").bad, 1);
  EXPECT_EQ(read_text("recovery.settled_window_us = 10001\n").bad, 0);

  EXPECT_EQ(read_text("rest_length.min_m = 0.7\nrest_length.max_m = 0.95\n").bad, 0);
  const ReadResult crossed = read_text("rest_length.min_m = 0.9\nrest_length.max_m = 0.9\n");
  EXPECT_EQ(crossed.bad, 1) << crossed.log;
  EXPECT_NE(crossed.log.find("rest_length.min_m = 0.9 must be below rest_length.max_m = 0.9"),
            std::string::npos)
      << crossed.log;
  const ReadResult neutral = read_text("rest_length.max_m = 0.85\n");
  EXPECT_EQ(neutral.bad, 1);
  EXPECT_NE(
      neutral.log.find("recovery.neutral_rest_length_m = 0.9 must lie in rest_length 0.6..0.85"),
      std::string::npos)
      << neutral.log;

  EXPECT_EQ(read_text("recovery.flop_hard_timeout_us = 1500000\n").bad, 0) << "equal is fine";
  EXPECT_EQ(read_text("recovery.flop_hard_timeout_us = 1499999\n").bad, 1);

  // The drives' heartbeat: the board's consumer timeout must outlast one producer period.
  EXPECT_EQ(read_text("drive.heartbeat_consumer_timeout_ms = 101\n").bad, 0);
  const ReadResult heartbeat = read_text("drive.heartbeat_consumer_timeout_ms = 100\n");
  EXPECT_EQ(heartbeat.bad, 1);
  EXPECT_NE(heartbeat.log.find("drive.heartbeat_consumer_timeout_ms = 100 must be longer than "
                               "drive.heartbeat_producer_ms = 100"),
            std::string::npos)
      << heartbeat.log;
  // The bring-up's back-off: its ceiling not below its first wait.
  EXPECT_EQ(read_text("drive.bringup_retry_max_us = 100000\n").bad, 0) << "equal is fine";
  const ReadResult retry = read_text("drive.bringup_retry_max_us = 99999\n");
  EXPECT_EQ(retry.bad, 1);
  EXPECT_NE(retry.log.find("drive.bringup_retry_max_us = 99999 must not be below "
                           "drive.bringup_retry_us = 100000"),
            std::string::npos)
      << retry.log;
  // And the drives' watch on the board's heartbeat (0x1016:1) must outlast the board's period.
  EXPECT_EQ(read_text("drive.master_heartbeat_timeout_ms = 101\n").bad, 0);
  const ReadResult master = read_text("drive.master_heartbeat_timeout_ms = 100\n");
  EXPECT_EQ(master.bad, 1);
  EXPECT_NE(master.log.find("drive.master_heartbeat_timeout_ms = 100 must be longer than "
                            "drive.master_heartbeat_ms = 100"),
            std::string::npos)
      << master.log;
}

}  // namespace
}  // namespace sb::fw::app
