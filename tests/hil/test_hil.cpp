// HIL on vcan: runs `superball hil run` (the virtual robot server, six strut-fw processes, a bus
// monitor) as a subprocess inside the vcan sandbox and checks its JSON summary and candump log.
//
// Wall time inside the sandbox: HilNominal ~70 s (a 60 s run and the in-process reference),
// HilKill, HilDrop, HilStorm ~35 s each (30 s runs).
//
// What these check holds however busy the machine is. The wall-clock figures do not (missed
// deadlines, the longest stop, boards seen missing for a moment, how many cycles every board
// named the face: state_agreement's tight bound): printed here, judged by the HilDeadlines
// cases, the ctest entries perf.hil.* (label perf, which `tools/superball test` leaves out;
// tests/hil/hil_harness.hpp).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/protocol/message_table.hpp"
#include "firmware/safety/fault_word.hpp"
#include "sim_hal/lockstep/run_figures.hpp"
#include "tests/hil/hil_harness.hpp"

#ifdef SB_HAVE_CANDUMP_DECODER
#include "tools/protocol/candump_decoder.hpp"
#include "tools/protocol/dbc.hpp"
#include "tools/protocol/dbc_writer.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sb::test::hil::expect_boards_agree;
using sb::test::hil::expect_clean_boards;
using sb::test::hil::expect_deadlines;
using sb::test::hil::make_temp_dir;
using sb::test::hil::print_figures;
using sb::test::hil::read_file;
using sb::test::hil::Result;

Result run_superball(const std::string& args, const fs::path& work) {
  return sb::test::hil::run_superball(SB_SUPERBALL, args, work);
}

constexpr int kSeed = 1;

// Progress a 60 s run must make toward the goal to count as rolling: several flops' worth.
constexpr double kMinProgress_m = 0.5;

std::string hil_args(const fs::path& log_dir, double duration_s, const std::string& extra) {
  std::ostringstream a;
  a << "hil run --bus vcan0 --seed " << kSeed << " --duration " << duration_s
    << " --json --log-dir " << log_dir.string() << " " << extra;
  return a.str();
}

void expect_common(const Result& r, const char* name) {
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  print_figures(name, r.summary);
  EXPECT_EQ(r.exit_status, 0) << r.summary["errors"].dump() << "\n" << r.stderr_text;
  EXPECT_TRUE(r.summary["all_alive_at_start"].get<bool>());
  EXPECT_EQ(r.summary["frames"]["monitor_overruns"], 0);
  const double load = r.summary["bus_load"].get<double>();
  EXPECT_GT(load, 0.05);
  EXPECT_LT(load, 0.5);  // the design's budget
}

// The real-time bound of a nominal run; the fault runs load the sandbox's one CPU harder (dropped
// frames to miss), so theirs is looser.
constexpr double kMaxMissedShare = 0.01;
constexpr double kFaultRunMaxMissedShare = 0.05;
constexpr double kLongestStopUnderLoad_s = 2 * sb::sim::kLongestAllowedStop_s;

// The runs, shared by the functional tests and the HilDeadlines cases that time them.
constexpr double kNominalRun_s = 60.0;
constexpr double kFaultRun_s = 30.0;
constexpr const char* kDrop = "--drop 0.05";

#ifdef SB_HAVE_CANDUMP_DECODER
// Every line of the log is a candump -L frame whose id the table (and the DBC made from it) knows.
void expect_log_decodes(const fs::path& log, std::uint64_t frames_seen) {
  const sb::protocol::DbcParseResult dbc = sb::protocol::parse_dbc(sb::protocol::make_dbc());
  ASSERT_TRUE(dbc.dbc) << dbc.error;
  const sb::protocol::CandumpDecoder decoder(*dbc.dbc);
  std::ifstream in(log);
  ASSERT_TRUE(in) << log;
  std::string line;
  std::uint64_t n = 0;
  int bad = 0;
  while (std::getline(in, line)) {
    ++n;
    const sb::protocol::DecodedFrame d = decoder.decode_line(line);
    const bool ok = d.message != nullptr && d.problem.empty() &&
                    sb::fw::proto::find_message(static_cast<std::uint16_t>(d.frame.id)) != nullptr;
    if (!ok && ++bad <= 5) ADD_FAILURE() << "line " << n << " '" << line << "': " << d.problem;
  }
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(n, frames_seen) << "the log should hold every frame the monitor counted";
}
#endif

TEST(HilNominal, SixtySecondsAgreeAndMatchInProcess) {
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kNominalRun_s, ""), dir);
  expect_common(r, "nominal");
  const json& s = r.summary;
  EXPECT_EQ(s["struts_alive"], 6);
  // Not struts_alive_min: a board starved of the shared CPU for over 100 ms reads as missing for
  // a moment. Each board is still the one process it started as (expect_clean_boards).
  expect_boards_agree(s);
  // Enough cycles at rest (1 s) for the agreement to mean something. How long the robot rests
  // depends on the pool's gait and where its chaotic path lands it: with the default pool, 122 to
  // 1722 of 6000 cycles over six runs (a run that rolled 26 m rested only 122 cycles).
  EXPECT_GT(s["agreement"]["counted_cycles"].get<int>(), 100) << "too few cycles on a face";
  // A stop is a failure to roll, whatever the agreement says (issue 9: a 40 s faceless rest once
  // scored 1.0 agreement). A loaded machine stretches a flop (5.2 s measured), so twice the
  // outcome rule's bound here, and the rule's own in HilDeadlines.
  EXPECT_LE(s["longest_without_state_change_s"].get<double>(), kLongestStopUnderLoad_s)
      << s["outcome_detail"];
  EXPECT_EQ(s["targets_total"], 1);
  expect_clean_boards(s);
  EXPECT_TRUE(s["pool"]["boards_run_builtin"].get<bool>()) << s["pool"].dump();

  // The same seed in process. Real-time scheduling is not bit-identical, and rolling is chaotic:
  // a few milliseconds of timing decide whether a flop lands on a face from which the pool of the
  // moment rolls on or one where it stalls, so two runs of the same pool can end metres apart.
  // Both must make real progress toward the goal; the figures are printed for docs/RESULTS.md.
  const Result ref =
      run_superball("run --seed " + std::to_string(kSeed) + " --duration 60 --json --quiet", dir);
  ASSERT_EQ(ref.exit_status, 0) << ref.stderr_text;
  ASSERT_TRUE(ref.summary.is_object());
  const double hil_m = s["progress_toward_goal_m"].get<double>();
  const double inproc_m = ref.summary["progress_toward_goal_m"].get<double>();
  std::printf("[nominal] progress HIL %.3f m, in-process %.3f m\n", hil_m, inproc_m);
  EXPECT_GT(hil_m, kMinProgress_m);
  EXPECT_GT(inproc_m, kMinProgress_m);

#ifdef SB_HAVE_CANDUMP_DECODER
  expect_log_decodes(dir / "log" / "bus.log", s["frames"]["total"].get<std::uint64_t>());
#else
  GTEST_SKIP() << "tools/protocol's candump decoder is not built: log not decoded";
#endif
  fs::remove_all(dir);
}

TEST(HilKill, KilledBoardIsReportedMissingAndRejoinsAfterRestart) {
  constexpr double kKill_s = 8.0;
  constexpr double kRestart_s = 18.0;
  constexpr int kVictim = 2;
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", 30, "--kill 2@8-18"), dir);
  expect_common(r, "kill");
  const json& s = r.summary;
  EXPECT_EQ(s["struts_alive_min"], 5);
  EXPECT_EQ(s["struts_alive"], 6);
  expect_clean_boards(s);
  ASSERT_EQ(s["processes"][kVictim]["runs"].size(), 2u);

  // The server saw it go and come back, and only it.
  bool went = false;
  bool back = false;
  for (const json& e : s["alive_events"]) {
    if (e["strut"] != kVictim) continue;
    const double t = e["t_s"].get<double>();
    if (!e["alive"].get<bool>() && t >= kKill_s && t < kKill_s + 0.5) went = true;
    if (e["alive"].get<bool>() && t >= kRestart_s && t < kRestart_s + 2.0) back = true;
  }
  EXPECT_TRUE(went) << s["alive_events"].dump();
  EXPECT_TRUE(back) << s["alive_events"].dump();

  // The others kept running and said so: the stale-contacts bit in their status.
  for (int i = 0; i < 6; ++i) {
    const json& st = s["server"]["struts"][i];
    if (i == kVictim) continue;
    EXPECT_EQ(st["went_missing"], 0) << "strut " << i;
    EXPECT_GT(st["stale_reports"].get<int>(), 0) << "strut " << i << " never reported the gap";
    EXPECT_NE(st["fault_history"].get<int>() & sb::fw::kFaultStaleContacts, 0);
  }
  EXPECT_EQ(s["server"]["struts"][kVictim]["went_missing"], 1);
  EXPECT_EQ(s["server"]["struts"][kVictim]["rejoined"], 1);
  fs::remove_all(dir);
}

TEST(HilDrop, FivePercentDroppedFramesKeepTheStateAgreed) {
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kFaultRun_s, kDrop), dir);
  expect_common(r, "drop");
  const json& s = r.summary;
  const double sent = s["server"]["frames"]["sent"].get<double>();
  const double dropped = s["server"]["frames"]["dropped_by_fault_injection"].get<double>();
  EXPECT_NEAR(dropped / (sent + dropped), 0.05, 0.01);
  // Not struts_alive_min: a board starved of the shared CPU for over 100 ms reads as missing.
  EXPECT_EQ(s["struts_alive"], 6);
  expect_boards_agree(s);
  expect_clean_boards(s);
  fs::remove_all(dir);
}

// Without the e-stop id (hil_storm.cpp), the storm measures a robot that rolls.
TEST(HilStorm, GarbageOnEveryIdCrashesNothingAndIsNotTakenForState) {
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", 30, "--storm --storm-rate 2000"), dir);
  expect_common(r, "storm");
  const json& s = r.summary;
  EXPECT_GT(s["frames"]["storm_sent"].get<double>(), 0.9 * 2000 * 30);
  EXPECT_GT(s["frames"]["not_in_table"].get<double>(), 0);
  EXPECT_EQ(s["struts_alive"], 6);
  // Not struts_alive_min: a board starved of the shared CPU for over 100 ms reads as missing.
  expect_clean_boards(s);
  const double progress_m = s["progress_toward_goal_m"].get<double>();
  std::printf("[storm] progress %.3f m, state agreement %.4f\n", progress_m,
              s["state_agreement"].get<double>());
  EXPECT_GT(progress_m, kMinProgress_m) << "the storm must not stop the robot";
  // A forged status or endcap frame changes one sample; the face debounce (3 samples) must keep
  // it from becoming a face, so no board's estimate may stay wrong beyond debounce + pipeline.
  expect_boards_agree(s);
  for (const json& st : s["server"]["struts"]) {
    std::printf("[storm] strut %d fault history 0x%02x, status out of sequence %d\n",
                st["strut"].get<int>(), st["fault_history"].get<int>(),
                st["status_out_of_sequence"].get<int>());
  }
  fs::remove_all(dir);
}

// The board images themselves on the bus: boards 0 and 3 run the cross-built strut-fw (arm64,
// armhf) under qemu-user, the others the host's. tools/superball test builds the images after the
// ci ctest and runs this entry again with their paths in SUPERBALL_STRUT_FW_ARM64/_ARMHF.
constexpr double kEmulatedRun_s = 40.0;
// Near enough that a rolling robot reaches it well within the run (seed 1 in process: ~6 m in
// 20 s; --goal 100,0 is the same direction).
constexpr const char* kEmulatedTarget = "3,0";

// The arguments of a run with boards 0 and 3 as the images, or "" without them.
std::string emulated_args() {
  const char* arm64 = std::getenv("SUPERBALL_STRUT_FW_ARM64");
  const char* armhf = std::getenv("SUPERBALL_STRUT_FW_ARMHF");
  if (arm64 == nullptr || armhf == nullptr || arm64[0] == '\0' || armhf[0] == '\0') return "";
  return std::string("--goal ") + kEmulatedTarget + " --emulate 0=arm64,3=armhf --strut-fw-arm64 " +
         arm64 + " --strut-fw-armhf " + armhf;
}
constexpr const char* kNoImages =
    "no board images: SUPERBALL_STRUT_FW_ARM64 and SUPERBALL_STRUT_FW_ARMHF name the strut-fw of "
    "the arm64 and armhf presets (tools/superball test sets them once it has built those)";

void print_emulated_boards(const json& s) {
  for (const json& b : s["emulated_boards"]) {
    std::printf("[emulated] strut %d (%s) missed %s\n", b["strut"].get<int>(),
                b["arch"].get<std::string>().c_str(), b["missed_deadlines"].dump().c_str());
  }
  std::fflush(stdout);
}

TEST(HilEmulated, ArmBoardImagesUnderQemuAgreeAndReachTheTarget) {
  const std::string extra = emulated_args();
  if (extra.empty()) GTEST_SKIP() << kNoImages;
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kEmulatedRun_s, extra), dir);
  expect_common(r, "emulated");
  const json& s = r.summary;
  ASSERT_EQ(s["emulated_boards"].size(), 2u) << s["emulated_boards"].dump();
  EXPECT_EQ(s["processes"][0]["image"], "arm64");
  EXPECT_EQ(s["processes"][3]["image"], "armhf");
  EXPECT_EQ(s["processes"][1]["image"], "native");
  print_emulated_boards(s);
  // qemu-user 7.2 refuses the SOL_CAN_RAW options, so an emulated board says it filters in the
  // process (hal/linux/socketcan_port.hpp); a native board has nothing to say.
  for (int strut = 0; strut < 6; ++strut) {
    const std::string log = read_file(dir / "log" / ("strut" + std::to_string(strut) + ".log"));
    const bool emulated = strut == 0 || strut == 3;
    EXPECT_EQ(log.find("CAN_RAW_FILTER: filtered in the process") != std::string::npos, emulated)
        << "strut " << strut << " log:\n"
        << log;
  }
  // Not struts_alive_min: a sandbox CPU starved by the host for over 100 ms makes any board, an
  // emulated one or not, read as missing for a moment (an all-native run showed it too).
  EXPECT_EQ(s["struts_alive"], 6);
  expect_boards_agree(s);
  EXPECT_EQ(s["targets_reached"], 1) << s["outcome_detail"];
  expect_clean_boards(s);
  fs::remove_all(dir);
}

// ---- perf: the same runs, timed (perf.hil.*; not in `tools/superball test`) -----------------

TEST(HilDeadlines, NominalRunKeepsDeadlinesAndNeverStops) {
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kNominalRun_s, ""), dir);
  expect_deadlines("nominal", r, kMaxMissedShare);
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.summary["struts_alive_min"], 6);
  EXPECT_GE(r.summary["state_agreement"].get<double>(), 0.99) << r.summary["agreement"].dump();
  EXPECT_LE(r.summary["longest_without_state_change_s"].get<double>(),
            sb::sim::kLongestAllowedStop_s)
      << r.summary["outcome_detail"];
  fs::remove_all(dir);
}

TEST(HilDeadlines, DropRunKeepsDeadlinesAndAgrees) {
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kFaultRun_s, kDrop), dir);
  expect_deadlines("drop", r, kFaultRunMaxMissedShare);
  if (HasFatalFailure()) return;
  EXPECT_GE(r.summary["state_agreement"].get<double>(), 0.98) << r.summary["agreement"].dump();
  fs::remove_all(dir);
}

TEST(HilEmulatedDeadlines, ArmBoardImagesUnderQemuKeepDeadlinesAndAgree) {
  const std::string extra = emulated_args();
  if (extra.empty()) GTEST_SKIP() << kNoImages;
  const fs::path dir = make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const Result r = run_superball(hil_args(dir / "log", kEmulatedRun_s, extra), dir);
  expect_deadlines("emulated", r, kMaxMissedShare);
  if (HasFatalFailure()) return;
  print_emulated_boards(r.summary);
  EXPECT_GE(r.summary["state_agreement"].get<double>(), 0.99) << r.summary["agreement"].dump();
  fs::remove_all(dir);
}

}  // namespace
