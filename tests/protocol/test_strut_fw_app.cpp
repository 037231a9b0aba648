// strut-fw's pieces that need no bus: argument parsing, the 100 Hz deadline schedule and the
// statistics JSON.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/args.hpp"
#include "firmware/app/cycle_pacer.hpp"
#include "firmware/app/run_stats.hpp"

namespace sb::fw::app {
namespace {

struct Parsed {
  ArgsOutcome outcome;
  StrutFwArgs args;
  std::string error;
};

Parsed parse(std::vector<const char*> argv) {
  argv.insert(argv.begin(), "strut-fw");
  Parsed p{};
  char error[256] = {};
  p.outcome = parse_args(static_cast<int>(argv.size()), argv.data(), p.args, error, sizeof error);
  p.error = error;
  return p;
}

TEST(StrutFwArgs, ParsesEveryOptionInBothForms) {
  const Parsed p = parse({"--bus", "vcan0", "--strut=5", "--store", "/tmp/s", "--duration", "2.5",
                          "--stats-json=/tmp/x.json"});
  ASSERT_EQ(p.outcome, ArgsOutcome::kRun) << p.error;
  EXPECT_STREQ(p.args.bus, "vcan0");
  EXPECT_EQ(p.args.strut, 5);
  EXPECT_STREQ(p.args.store_dir, "/tmp/s");
  EXPECT_DOUBLE_EQ(p.args.duration_s, 2.5);
  EXPECT_STREQ(p.args.stats_json, "/tmp/x.json");
  const Parsed minimal = parse({"--strut", "0", "--bus", "can0"});
  ASSERT_EQ(minimal.outcome, ArgsOutcome::kRun);
  EXPECT_EQ(minimal.args.store_dir, nullptr);
  EXPECT_EQ(minimal.args.duration_s, 0.0);
  EXPECT_EQ(parse({"--help"}).outcome, ArgsOutcome::kHelp);
}

TEST(StrutFwArgs, DriveBackendAndItsBus) {
  const Parsed virt = parse({"--bus", "vcan0", "--strut", "2"});
  EXPECT_EQ(virt.args.drives, DriveBackend::kVirtual);
  EXPECT_EQ(virt.args.drive_bus, nullptr);
  const Parsed real =
      parse({"--bus", "can0", "--strut", "2", "--drives", "cia402", "--drive-bus=can1"});
  ASSERT_EQ(real.outcome, ArgsOutcome::kRun) << real.error;
  EXPECT_EQ(real.args.drives, DriveBackend::kCia402);
  EXPECT_STREQ(real.args.drive_bus, "can1");
  EXPECT_EQ(parse({"--bus", "vcan0", "--strut", "2", "--drives", "virtual"}).args.drives,
            DriveBackend::kVirtual);
}

TEST(StrutFwArgs, RejectsBadInputWithOneClearLine) {
  const std::vector<std::pair<std::vector<const char*>, const char*>> cases{
      {{"--bus", "vcan0", "--strut", "9"}, "--strut must be a strut id 0..5"},
      {{"--bus", "vcan0", "--strut", "-1"}, "--strut must be"},
      {{"--bus", "vcan0", "--strut", "two"}, "--strut must be"},
      {{"--strut", "1"}, "missing --bus"},
      {{"--bus", "vcan0"}, "missing --strut"},
      {{"--bus"}, "--bus needs a value"},
      {{"--bus", "vcan0", "--strut", "1", "--duration", "-3"}, "--duration must be"},
      {{"--bus", "vcan0", "--strut", "1", "--duration", "nan"}, "--duration must be"},
      {{"--bus", "vcan0", "--strut", "1", "--frobnicate", "1"}, "unknown argument '--frobnicate'"},
      {{"--bus", "vcan0", "--strut", "1", "--drives", "epos"},
       "--drives must be virtual or cia402"},
      {{"--bus", "vcan0", "--strut", "1", "--drives", "cia402"},
       "--drives cia402 needs --drive-bus"},
      {{"--bus", "vcan0", "--strut", "1", "--drive-bus", "vcan1"}, "give --drives cia402 with it"},
      {{"--bus", "vcan0", "--strut", "1", "--drives", "cia402", "--drive-bus", "vcan0"},
       "--drive-bus must be another interface than --bus"},
      {{"--bus", "vcan0", "--strut", "1", "--drives", "cia402", "--drive-bus", ""},
       "--drive-bus needs an interface name"},
  };
  for (const auto& [argv, want] : cases) {
    const Parsed p = parse(argv);
    EXPECT_EQ(p.outcome, ArgsOutcome::kError) << want;
    EXPECT_NE(p.error.find(want), std::string::npos) << p.error;
    EXPECT_EQ(p.error.find('\n'), std::string::npos) << p.error;
  }
}

TEST(CyclePacer, KeepsAFixedGridWhenOnTime) {
  CyclePacer p(10'000, 1'000'000);
  EXPECT_EQ(p.next_deadline_us(), 1'010'000u);
  p.on_cycle_start(1'010'050);  // woke 50 us late: on time
  EXPECT_EQ(p.next_deadline_us(), 1'020'000u) << "no drift by the wake-up latency";
  p.on_cycle_start(1'029'000);  // early wake (cannot happen with an absolute sleep, still fine)
  EXPECT_EQ(p.next_deadline_us(), 1'030'000u);
  p.on_cycle_start(1'039'999);  // 9.999 ms late: not a miss
  EXPECT_EQ(p.missed_deadlines(), 0u);
  EXPECT_EQ(p.max_late_us(), 9'999u);
}

TEST(CyclePacer, CountsAMissAndSkipsAheadInsteadOfBursting) {
  CyclePacer p(10'000, 0);
  p.on_cycle_start(10'000);
  // The cycle due at 20 ms starts at 55 ms: 3.5 periods late.
  p.on_cycle_start(55'000);
  EXPECT_EQ(p.missed_deadlines(), 1u);
  EXPECT_EQ(p.skipped_cycles(), 3u);
  EXPECT_EQ(p.next_deadline_us(), 60'000u) << "the next grid point after now, not 30 ms";
  p.on_cycle_start(60'010);
  EXPECT_EQ(p.next_deadline_us(), 70'000u);
  EXPECT_EQ(p.missed_deadlines(), 1u);
}

TEST(RunStats, WritesOneJsonObject) {
  char buf[4096] = {};
  std::FILE* f = fmemopen(buf, sizeof buf - 1, "w");
  ASSERT_NE(f, nullptr);
  RunStats s;
  s.strut = 3;
  s.cycles = 1200;
  s.missed_deadlines = 2;
  s.fault_word = 0x10;
  s.pool_source = "builtin";
  ASSERT_TRUE(write_stats_json(f, s));
  std::fclose(f);
  const std::string text(buf);
  EXPECT_EQ(text.front(), '{');
  EXPECT_EQ(text.substr(text.size() - 2), "}\n");
  EXPECT_NE(text.find("\"strut\": 3"), std::string::npos) << text;
  EXPECT_NE(text.find("\"cycles\": 1200"), std::string::npos) << text;
  EXPECT_NE(text.find("\"duplicate_id_frames\": 0"), std::string::npos) << text;
  EXPECT_NE(text.find("\"missed_deadlines\": 2"), std::string::npos) << text;
  EXPECT_NE(text.find("\"fault_word\": 16"), std::string::npos) << text;
  EXPECT_NE(text.find("\"pool_source\": \"builtin\""), std::string::npos) << text;
}

}  // namespace
}  // namespace sb::fw::app
