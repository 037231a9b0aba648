// HIL with CiA 402 drives on vcan: `superball hil run --drives cia402`, six strut-fw with
// `--drives cia402 --drive-bus vcanN`, the virtual robot serving 24 virtual CiA 402 drives on
// vcan1..vcan6 (sim_hal/hil/drive_buses.hpp), all inside the vcan sandbox.
//
// Wall time inside the sandbox: HilCia402 ~90 s (40 s with CiA 402 drives, 40 s with the virtual
// ones), HilCia402Faults ~35 s, HilCia402SdoAbort ~15 s, HilCia402Estop ~25 s, HilCia402Kill
// ~20 s.
//
// The wall-clock figures (missed deadlines, the bring-up's time, the longest stop, boards seen
// missing for a moment) depend on what else the machine runs: printed here, judged by
// HilCia402Timing (ctest perf.hil.cia402, label perf).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/safety/fault_word.hpp"
#include "tests/hil/hil_harness.hpp"

#ifdef SB_HAVE_CANDUMP_DECODER
#include "tools/protocol/candump_decoder.hpp"
#include "tools/protocol/dbc.hpp"
#include "tools/protocol/drive_bus_dbc.hpp"
#endif

namespace {

namespace h = sb::test::hil;
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kSeed = 1;
constexpr double kMinProgress_m = 0.5;
// A target the robot reaches in about 15 s at the default pool's 30 m/min, with time to spare:
// the perf run's. Long enough that a run reaches it: in process with --jitter 97 of seeds 1-100
// do in 30 s, all 100 in 40 s.
constexpr const char* kNearTarget = "--targets 6,0";
constexpr int kNearTargetDuration_s = 40;
// The functional runs' target, half as far: a busy machine slows the rolling (4.2 m in the 40 s
// beside two CPU hogs, 13.6 s of it in an unknown state), and reaching a target is what they
// check, not how fast.
constexpr const char* kTarget = "--targets 3,0";
constexpr const char* kDriveBuses = "vcan1,vcan2,vcan3,vcan4,vcan5,vcan6";
// The longest stop of a rolling robot (sim::kLongestAllowedStop_s, the outcome rule's); a loaded
// machine stretches it (5.2 s measured under load), so the functional test allows twice that,
// which still fails a robot that stopped rolling.
constexpr double kLongestStop_s = 5.0;
constexpr double kLongestStopUnderLoad_s = 2 * kLongestStop_s;

h::Result run(const fs::path& dir, double duration_s, const std::string& extra) {
  std::ostringstream a;
  a << "hil run --bus vcan0 --seed " << kSeed << " --duration " << duration_s
    << " --json --log-dir " << (dir / "log").string() << " " << extra;
  return h::run_superball(SB_SUPERBALL, a.str(), dir);
}

std::string cia402(const std::string& extra = "") {
  return std::string("--drives cia402 --drive-buses ") + kDriveBuses + " " + extra;
}

const json& board_stats(const json& s, int strut) {
  return s["processes"][strut]["runs"].back()["stats"];
}

void print_drive_figures(const char* name, const json& s) {
  std::printf("[%s] drive bus load", name);
  for (const json& b : s["server"]["drive_buses"])
    std::printf(" %.2f%%", 100 * b["load"].get<double>());
  std::printf("\n[%s] drive states %s\n", name, s["server"]["drive_states"].dump().c_str());
  for (int i = 0; i < 6; ++i) {
    const json& st = board_stats(s, i);
    if (st.is_object() && st.contains("drive_bus")) {
      std::printf("[%s] strut %d drive_bus %s\n", name, i, st["drive_bus"].dump().c_str());
    }
  }
  std::fflush(stdout);
}

// Displacement of the centre of mass over the last `window_s` of the trajectory.
double late_displacement_m(const fs::path& csv, double window_s) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header: time_s,com_x_m,com_y_m,...
  std::vector<std::array<double, 3>> rows;
  while (std::getline(in, line)) {
    std::array<double, 3> r{};
    char comma = 0;
    std::istringstream ls(line);
    if (ls >> r[0] >> comma >> r[1] >> comma >> r[2]) rows.push_back(r);
  }
  if (rows.empty()) return 0.0;
  const double end_s = rows.back()[0];
  const auto first = std::find_if(rows.begin(), rows.end(),
                                  [&](const auto& r) { return r[0] >= end_s - window_s; });
  return std::hypot(rows.back()[1] - (*first)[1], rows.back()[2] - (*first)[2]);
}

#ifdef SB_HAVE_CANDUMP_DECODER
// Every line of strut 0's drive-bus log decodes through the generated drive-bus DBC, by a known
// message; returns how many lines.
int expect_drive_log_decodes(const fs::path& log) {
  const sb::protocol::DbcParseResult dbc =
      sb::protocol::parse_dbc(sb::protocol::make_drive_bus_dbc());
  EXPECT_TRUE(dbc.dbc) << dbc.error;
  if (!dbc.dbc) return 0;
  const sb::protocol::CandumpDecoder decoder(*dbc.dbc);
  std::ifstream in(log);
  EXPECT_TRUE(in) << log;
  std::string line;
  int n = 0;
  int bad = 0;
  int tpdo = 0;
  while (std::getline(in, line)) {
    ++n;
    const sb::protocol::DecodedFrame d = decoder.decode_line(line);
    if (d.message == nullptr || !d.problem.empty()) {
      if (++bad <= 5) ADD_FAILURE() << "line " << n << " '" << line << "': " << d.problem;
    } else if (sb::protocol::format_decoded(d).find("TPDO1_DRIVE") != std::string::npos) {
      ++tpdo;
    }
  }
  EXPECT_EQ(bad, 0);
  EXPECT_GT(tpdo, 100) << "the drives' feedback PDOs should be in the log";
  return n;
}
#endif

TEST(HilCia402, SixBoardsOnCia402DrivesRollToTheTargetAsOnTheVirtualOnes) {
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const h::Result r = run(dir, kNearTargetDuration_s, cia402(kTarget));
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  h::print_figures("cia402", r.summary);
  print_drive_figures("cia402", r.summary);
  const json& s = r.summary;
  EXPECT_EQ(r.exit_status, 0) << s["errors"].dump() << "\n" << r.stderr_text;
  EXPECT_EQ(s["drives"], "cia402");
  EXPECT_TRUE(s["all_alive_at_start"].get<bool>());
  // Not struts_alive_min: a board starved of the shared CPU for over 100 ms reads as missing for
  // a moment. Each board is still the one process it started as (expect_clean_boards).
  EXPECT_EQ(s["struts_alive"], 6);
  h::expect_clean_boards(s);
  for (int i = 0; i < 6; ++i) {
    const json& st = board_stats(s, i);
    ASSERT_TRUE(st.contains("drive_bus")) << "strut " << i;
    EXPECT_TRUE(st["drive_bus"]["operational"].get<bool>()) << "strut " << i;
    EXPECT_EQ(st["drive_bus"]["sdo_aborts"], 0) << "strut " << i;
    EXPECT_GT(st["drive_bus"]["enabled_after_ms"].get<int>(), 0) << "strut " << i;
  }
  for (const json& state : s["server"]["drive_states"]) EXPECT_EQ(state, "operation enabled");
  for (const json& b : s["server"]["drive_buses"]) {
    EXPECT_GT(b["load"].get<double>(), 0.05);
    EXPECT_LT(b["load"].get<double>(), 0.5);
    EXPECT_EQ(b["send_failures"], 0);
  }
  const double cia402_m = s["progress_toward_goal_m"].get<double>();
  EXPECT_GT(cia402_m, kMinProgress_m);
  EXPECT_EQ(s["targets_reached"], 1) << s["outcome_detail"];
  EXPECT_LE(s["longest_without_state_change_s"].get<double>(), kLongestStopUnderLoad_s)
      << s["outcome_detail"];
#ifdef SB_HAVE_CANDUMP_DECODER
  const int lines = expect_drive_log_decodes(dir / "log" / "drive_bus0.log");
  std::printf("[cia402] drive bus 0 log: %d frames decoded\n", lines);
#endif

  // The same seed and target with the virtual drives. HIL is not bit-identical run to run and
  // rolling is chaotic, so both must reach it; docs/RESULTS.md compares their progress over seeds.
  const fs::path ref_dir = dir / "virtual";
  fs::create_directories(ref_dir);
  const h::Result ref = run(ref_dir, kNearTargetDuration_s, kTarget);
  ASSERT_TRUE(ref.summary.is_object()) << ref.stderr_text;
  h::print_figures("virtual", ref.summary);
  const double virtual_m = ref.summary["progress_toward_goal_m"].get<double>();
  std::printf("[cia402] progress CiA 402 %.3f m, virtual drives %.3f m\n", cia402_m, virtual_m);
  EXPECT_GT(virtual_m, kMinProgress_m);
  EXPECT_EQ(ref.summary["targets_reached"], 1) << ref.summary["outcome_detail"];
  fs::remove_all(dir);
}

// perf: a CiA 402 run to the farther target, timed (not in `tools/superball test`): on a quiet
// machine the boards keep their deadlines and stay in sight, the drives come up in 300-390 ms, no
// stop lasts 5 s and the robot reaches the target 6 m away within the 40 s.
TEST(HilCia402Timing, SixBoardsOnCia402DrivesKeepDeadlinesAndBringUpInThreeSeconds) {
  constexpr double kMaxMissedShare = 0.01;
  constexpr int kMaxBringUp_ms = 3000;
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const h::Result r = run(dir, kNearTargetDuration_s, cia402(kNearTarget));
  h::expect_deadlines("cia402", r, kMaxMissedShare);
  if (testing::Test::HasFatalFailure()) return;
  const json& s = r.summary;
  EXPECT_EQ(s["struts_alive_min"], 6);
  for (int i = 0; i < 6; ++i) {
    const json& bus = board_stats(s, i)["drive_bus"];
    std::printf("[cia402] strut %d enabled after %s ms\n", i,
                bus["enabled_after_ms"].dump().c_str());
    EXPECT_LT(bus["enabled_after_ms"].get<int>(), kMaxBringUp_ms) << "strut " << i;
  }
  EXPECT_LE(s["longest_without_state_change_s"].get<double>(), kLongestStop_s)
      << s["outcome_detail"];
  EXPECT_EQ(s["targets_reached"], 1) << s["outcome_detail"];
  fs::remove_all(dir);
}

TEST(HilCia402Faults, DriveFaultLostHeartbeatAndEmcyAreReportedAndTheRobotRollsAgain) {
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const h::Result r = run(dir, 30,
                          cia402("--drive-fault 2:1:fault@6 --drive-fault 3:2:emcy@10-11 "
                                 "--drive-fault 4:0:heartbeat@14-17"));
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  h::print_figures("cia402-faults", r.summary);
  print_drive_figures("cia402-faults", r.summary);
  const json& s = r.summary;
  EXPECT_EQ(r.exit_status, 0) << s["errors"].dump() << "\n" << r.stderr_text;
  h::expect_clean_boards(s);

  // Strut 2, drive 1 (node 2): a fault, its error code read, reset, enabled again.
  const json& d2 = board_stats(s, 2)["drive_bus"]["drives"][1];
  EXPECT_GE(d2["faults"].get<int>(), 1) << d2.dump();
  EXPECT_EQ(d2["error_code"], 0x2310) << d2.dump();
  EXPECT_EQ(d2["state"], "operation enabled") << d2.dump();
  EXPECT_NE(s["server"]["struts"][2]["fault_history"].get<int>() & sb::fw::kFaultDriveFeedback, 0)
      << "strut 2 never reported its drive";
  const std::string log2 = h::read_file(dir / "log" / "strut2.log");
  EXPECT_NE(log2.find("drive node 2 error code 0x2310"), std::string::npos) << log2;
  EXPECT_NE(log2.find("drive node 2 fault reset 1 of"), std::string::npos) << log2;

  // Strut 3, drive 2 (node 3): the EMCY counted with its code (then its error reset, 0x0000),
  // the board held meanwhile.
  const json& d3 = board_stats(s, 3)["drive_bus"]["drives"][2];
  EXPECT_GE(d3["emcy_count"].get<int>(), 2) << d3.dump();
  EXPECT_EQ(d3["last_emcy_code"], 0) << d3.dump();
  EXPECT_NE(s["server"]["struts"][3]["fault_history"].get<int>() & sb::fw::kFaultDriveFeedback, 0);
  EXPECT_NE(h::read_file(dir / "log" / "strut3.log").find("drive node 3 EMCY 0x4210"),
            std::string::npos);

  // Strut 4, drive 0 (node 1): heartbeat lost for 3 s, then back.
  const json& b4 = board_stats(s, 4)["drive_bus"];
  EXPECT_GE(b4["heartbeat_losses"].get<int>(), 1) << b4.dump();
  EXPECT_FALSE(b4["drives"][0]["heartbeat_lost"].get<bool>()) << b4.dump();
  EXPECT_NE(s["server"]["struts"][4]["fault_history"].get<int>() & sb::fw::kFaultDriveFeedback, 0);

  // After the last fault (17 s of 30) every drive is enabled again and the robot rolls.
  for (const json& state : s["server"]["drive_states"]) EXPECT_EQ(state, "operation enabled");
  const double late_m = late_displacement_m(dir / "log" / "trajectory.csv", 10.0);
  std::printf("[cia402-faults] centre of mass moved %.2f m in the last 10 s\n", late_m);
  EXPECT_GT(late_m, 0.3);
  fs::remove_all(dir);
}

TEST(HilCia402SdoAbort, AnSdoAbortAtBringUpIsOneClearLineAndTheBoardDoesNotRoll) {
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const h::Result r = run(dir, 8, cia402("--drive-fault 1:3:sdo-abort=0x6081"));
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  print_drive_figures("sdo-abort", r.summary);
  const json& s = r.summary;
  h::expect_clean_boards(s);
  const json& b1 = board_stats(s, 1)["drive_bus"];
  EXPECT_TRUE(b1["failed"].get<bool>()) << b1.dump();
  EXPECT_FALSE(b1["operational"].get<bool>()) << b1.dump();
  EXPECT_GE(b1["sdo_aborts"].get<int>(), 1);
  const std::string failure = b1["failure"].get<std::string>();
  EXPECT_NE(failure.find("node 4"), std::string::npos) << failure;
  EXPECT_NE(failure.find("6081"), std::string::npos) << failure;
  EXPECT_NE(failure.find("08000000"), std::string::npos) << failure;
  const std::string log1 = h::read_file(dir / "log" / "strut1.log");
  EXPECT_NE(log1.find("drive bus bring-up failed"), std::string::npos) << log1;
  // Held: its drive-feedback fault throughout, and node 4 never enabled.
  EXPECT_NE(s["server"]["struts"][1]["fault_history"].get<int>() & sb::fw::kFaultDriveFeedback, 0);
  EXPECT_NE(board_stats(s, 1)["fault_word"].get<int>() & sb::fw::kFaultDriveFeedback, 0);
  EXPECT_NE(s["server"]["drive_states"][1 * 4 + 3], "operation enabled");
  // The other boards came up.
  for (int i = 0; i < 6; ++i) {
    if (i == 1) continue;
    EXPECT_TRUE(board_stats(s, i)["drive_bus"]["operational"].get<bool>()) << i;
  }
  fs::remove_all(dir);
}

TEST(HilCia402Estop, TheEstopReachesQuickStopOnAll24DrivesWithinACycle) {
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  // The stop source asserts 1 s, 10 s after the run starts (its boards are up within ~3 s).
  const std::string source = std::string("(sleep 10; ") + SB_SUPERBALL +
                             " estop --bus vcan0 --duration 1 >" + (dir / "estop.txt").string() +
                             " 2>&1) &";
  ASSERT_EQ(std::system(source.c_str()), 0);
  const h::Result r = run(dir, 20, cia402());
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  print_drive_figures("estop", r.summary);
  const json& s = r.summary;
  const json& q = s["server"]["quick_stop"];
  std::printf("[estop] quick stop %s\n", q.dump().c_str());
  EXPECT_TRUE(q["estop_heard"].get<bool>()) << h::read_file(dir / "estop.txt");
  EXPECT_TRUE(q["all_drives"].get<bool>()) << q.dump();
  // In the first board cycle that began after the e-stop frame: no SYNC between the two when the
  // frame came between cycles, one when it came during a cycle that had drained its queue. The
  // milliseconds (printed, and in docs/RESULTS.md) are that cycle's wait plus the sandbox's
  // scheduling of seven real-time processes on one CPU.
  EXPECT_LE(q["max_cycles_between"].get<int>(), 1) << q.dump();
  for (const json& state : s["server"]["drive_states"]) EXPECT_NE(state, "operation enabled");
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(board_stats(s, i)["estop_latched"].get<bool>()) << i;
  h::expect_clean_boards(s);
  fs::remove_all(dir);
}

// A drive-bus candump -L line: "(secs.usecs) vcanN ID#DATA".
struct LoggedFrame {
  double t_s = 0.0;
  int id = -1;
  std::vector<int> data;
};
std::vector<LoggedFrame> read_candump(const fs::path& log) {
  std::vector<LoggedFrame> frames;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    LoggedFrame f;
    const std::size_t open = line.find('('), close = line.find(')'), hash = line.find('#');
    if (open == std::string::npos || close == std::string::npos || hash == std::string::npos) {
      continue;
    }
    f.t_s = std::stod(line.substr(open + 1, close - open - 1));
    const std::size_t id_at = line.rfind(' ', hash) + 1;
    f.id = std::stoi(line.substr(id_at, hash - id_at), nullptr, 16);
    for (std::size_t i = hash + 1; i + 1 < line.size(); i += 2) {
      f.data.push_back(std::stoi(line.substr(i, 2), nullptr, 16));
    }
    frames.push_back(f);
  }
  return frames;
}

// The board (strut-fw) is SIGKILLed mid-run and not restarted: its drives, watching its heartbeat
// (0x1016, 300 ms) with 0x6007 = quick stop, must leave operation enabled on their own. Strut 0,
// whose drive bus the run logs (drive_bus0.log), so the timing comes from the bus's own stamps.
TEST(HilCia402Kill, ABoardKilledMidRunLeavesNoDriveEnabled) {
  constexpr double kConsumerTime_s = 0.300;  // the bring-up's 0x1016:1 (DriveConfig's default)
  // The virtual robot serves the drive buses on the sandbox's one CPU beside six real-time
  // boards: a drive's tick may come late (63 ms measured). A drive that took twice its watch
  // would be a broken watch, whatever the load.
  constexpr double kServingSlack_s = kConsumerTime_s;
  const fs::path dir = h::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const h::Result r = run(dir, 14, cia402("--kill 0@8"));
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  print_drive_figures("cia402-kill", r.summary);
  const json& s = r.summary;
  // Strut 0 was killed (no stats); the other five ran to the end.
  EXPECT_NE(s["processes"][0]["runs"].back()["end"].get<std::string>().find("SIGKILL"),
            std::string::npos)
      << s["processes"][0].dump();
  for (int i = 1; i < 6; ++i) EXPECT_EQ(s["processes"][i]["runs"].back()["end"], "exit 0") << i;
  // Its four drives are not enabled at the end; everyone else's are (their boards are alive).
  const json& states = s["server"]["drive_states"];
  for (int d = 0; d < 24; ++d) {
    if (d < 4) {
      EXPECT_NE(states[d], "operation enabled") << "drive " << d << " of the dead board";
    } else {
      EXPECT_EQ(states[d], "operation enabled") << "drive " << d;
    }
  }

  const std::vector<LoggedFrame> frames = read_candump(dir / "log" / "drive_bus0.log");
  double last_heartbeat_s = -1.0, last_board_s = -1.0;
  for (const LoggedFrame& f : frames) {
    if (f.id == 0x77F) last_heartbeat_s = f.t_s;
    // What the board sends: NMT, SYNC, RPDO1s, SDO requests, its heartbeat.
    if (f.id == 0x000 || f.id == 0x080 || (f.id >= 0x201 && f.id <= 0x204) ||
        (f.id >= 0x601 && f.id <= 0x604) || f.id == 0x77F) {
      last_board_s = f.t_s;
    }
  }
  ASSERT_GT(last_heartbeat_s, 0.0) << "no board heartbeat on drive bus 0";
  double worst_s = 0.0;
  for (int node = 1; node <= 4; ++node) {
    // The heartbeat event: EMCY 0x8130 (life guard / heartbeat), error register with bit 4.
    double emcy_s = -1.0;
    for (const LoggedFrame& f : frames) {
      if (f.id == 0x080 + node && f.data.size() >= 3 && f.data[0] == 0x30 && f.data[1] == 0x81 &&
          f.t_s > last_heartbeat_s) {
        emcy_s = f.t_s;
        EXPECT_NE(f.data[2] & 0x10, 0) << "node " << node;
        break;
      }
    }
    ASSERT_GT(emcy_s, 0.0) << "node " << node << ": no heartbeat event after the board died";
    const double after_s = emcy_s - last_heartbeat_s;
    // Not before the consumer time (no false alarm on a live board's jitter), and within it
    // plus the serving slack.
    EXPECT_GE(after_s, kConsumerTime_s) << "node " << node;
    EXPECT_LE(after_s, kConsumerTime_s + kServingSlack_s) << "node " << node;
    worst_s = std::max(worst_s, after_s);
    std::printf(
        "[cia402-kill] node %d: EMCY 0x8130 %.1f ms after the board's last heartbeat, "
        "%.1f ms after its last frame\n",
        node, 1e3 * after_s, 1e3 * (emcy_s - last_board_s));
  }
  std::printf("[cia402-kill] slowest drive: %.1f ms after the last heartbeat\n", 1e3 * worst_s);
  std::fflush(stdout);
  fs::remove_all(dir);
}

}  // namespace
