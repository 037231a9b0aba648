#pragma once
// What the HIL tests share: running the superball CLI as a subprocess inside the vcan sandbox,
// reading its JSON summary, and the checks every run is asked for.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace sb::test::hil {

namespace fs = std::filesystem;
using nlohmann::json;

// Missed deadlines measure the machine as much as the firmware: the sandbox has one CPU for seven
// real-time processes, and whatever else the host runs takes from it. So only the perf entries
// (ctest -L perf, the HilDeadlines suites) judge them, against this bound unless the environment
// sets another: SUPERBALL_HIL_MAX_MISSED (share of cycles). The functional tests print them.
inline double max_missed_share(double bound) {
  const char* v = std::getenv("SUPERBALL_HIL_MAX_MISSED");
  return v != nullptr ? std::atof(v) : bound;
}

inline fs::path make_temp_dir() {
  std::string tmpl = (fs::temp_directory_path() / "superball-hil-test.XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) return {};
  return fs::path(tmpl);
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int exit_status = -1;
  json summary;
  std::string stderr_text;
};

// Runs `superball` (the path) with args; the summary is its last stdout line.
inline Result run_superball(const std::string& superball, const std::string& args,
                            const fs::path& work) {
  const fs::path out = work / "stdout.txt";
  const fs::path err = work / "stderr.txt";
  const std::string cmd = superball + " " + args + " >" + out.string() + " 2>" + err.string();
  Result r;
  const int rc = std::system(cmd.c_str());
  r.exit_status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.stderr_text = read_file(err);
  std::stringstream lines(read_file(out));
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty()) last = line;
  }
  try {
    r.summary = json::parse(last);
  } catch (const json::exception&) {
    r.summary = nullptr;
  }
  return r;
}

// The figures every run is asked for, printed so the ctest log records them.
inline void print_figures(const char* name, const json& s) {
  std::printf(
      "[%s] duration %.1fs progress %.3fm agreement %.4f (%s counted, %s unknown, %s wrong) alive "
      "%d (min %d) missed %s of %s (%.4f; server %s, struts %s) frames %s bus load %.2f%%\n",
      name, s["duration_s"].get<double>(), s["progress_toward_goal_m"].get<double>(),
      s["state_agreement"].get<double>(), s["agreement"]["counted_cycles"].dump().c_str(),
      s["agreement"]["unknown_face_cycles"].dump().c_str(),
      s["agreement"]["wrong_face_cycles"].dump().c_str(), s["struts_alive"].get<int>(),
      s["struts_alive_min"].get<int>(), s["missed_deadlines"]["total"].dump().c_str(),
      s["missed_deadlines"]["cycles"].dump().c_str(),
      s["missed_deadlines"]["fraction"].get<double>(),
      s["missed_deadlines"]["server"].dump().c_str(),
      s["missed_deadlines"]["struts"].dump().c_str(), s["frames"]["total"].dump().c_str(),
      100.0 * s["bus_load"].get<double>());
  std::printf("[%s] cpu %s\n", name, s["cpu"].dump().c_str());
  std::printf(
      "[%s] %s: %s; unknown state %.1f s, longest without a state change %.1f s, longest still "
      "%.1f s, recoveries %s\n",
      name, s["outcome"].get<std::string>().c_str(), s["outcome_detail"].get<std::string>().c_str(),
      s["unknown_state_s"].get<double>(), s["longest_without_state_change_s"].get<double>(),
      s["longest_still_s"].get<double>(), s["recoveries"].dump().c_str());
  std::fflush(stdout);
}

// Every board process ran to the end and stopped cleanly on SIGTERM (runs killed on purpose
// excepted).
inline void expect_clean_boards(const json& s) {
  for (const json& p : s["processes"]) {
    const json& last = p["runs"].back();
    EXPECT_EQ(last["end"], "exit 0") << "strut " << p["strut"] << ": " << last.dump();
    EXPECT_TRUE(last["stats"].is_object()) << "strut " << p["strut"] << " wrote no stats";
  }
}

// The boards agree: none names a wrong face for longer than a landing's debounce and pipeline,
// and in most cycles at rest every board names the right one. A board whose peers' frames went
// stale (the CPU starved it or them) names no face rather than guess; such cycles lower
// state_agreement without being wrong (0.918-0.982 measured with two CPU hogs beside the suite),
// so its bound here only catches boards that stopped naming faces; the perf cases hold the tight
// one.
inline constexpr double kMinAgreementOnABusyMachine = 0.8;
inline void expect_boards_agree(const json& s) {
  const json& a = s["agreement"];
  EXPECT_LE(a["longest_wrong_face_cycles"].get<int>(), 10) << a.dump();
  EXPECT_LE(a["wrong_face_cycles"].get<double>(), 0.01 * a["counted_cycles"].get<double>() + 10)
      << a.dump();
  EXPECT_GE(s["state_agreement"].get<double>(), kMinAgreementOnABusyMachine) << a.dump();
}

// The perf entries' one check: the summary exists and the boards and server missed fewer than
// `bound` of their deadlines (SUPERBALL_HIL_MAX_MISSED overrides it).
inline void expect_deadlines(const char* name, const Result& r, double bound) {
  ASSERT_TRUE(r.summary.is_object()) << "no JSON summary; stderr:\n" << r.stderr_text;
  print_figures(name, r.summary);
  const double max_share = max_missed_share(bound);
  EXPECT_LT(r.summary["missed_deadlines"]["fraction"].get<double>(), max_share)
      << "missed deadlines: " << r.summary["missed_deadlines"].dump();
}

}  // namespace sb::test::hil
