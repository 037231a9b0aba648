// superball replay's data side: the CSV read by name, the packed node positions against the CSV,
// the markers of a hand-made run, and the page assembled with everything inlined.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/topology/faces.hpp"
#include "tools/replay/markers.hpp"
#include "tools/replay/replay_data.hpp"
#include "tools/replay/replay_page.hpp"
#include "tools/replay/run_table.hpp"

namespace sb::replay {
namespace {

std::vector<std::uint8_t> unbase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    acc = acc << 6 | static_cast<std::uint32_t>(alphabet.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>(acc >> bits & 0xFF));
    }
  }
  return out;
}

template <typename T>
T read_le(const std::vector<std::uint8_t>& b, std::size_t index) {
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < sizeof(T); ++k) v |= std::uint64_t{b[index * sizeof(T) + k]} << 8 * k;
  return static_cast<T>(v);
}

std::string write_temp(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// A run of the given rows with only the columns the markers read.
std::string marker_csv(const std::vector<std::string>& rows) {
  std::string text = "time_s,contacts,face_down";
  for (int b = 0; b < 6; ++b) {
    for (const char* f : {"alive", "face", "state", "fault", "recovery", "gave_up"}) {
      text.append(",").append(column_name("b", b, std::string("_") + f));
    }
  }
  text += "\n";
  for (const std::string& r : rows) text += r + "\n";
  return text;
}

std::string board_fields(int alive, int face, int recovery) {
  std::string out;
  for (int b = 0; b < 6; ++b) {
    out.append(",").append(std::to_string(b == 5 ? alive : 1));
    out.append(",").append(std::to_string(face)).append(",0,0,");
    out.append(std::to_string(recovery)).append(",0");
  }
  return out;
}

TEST(ReplayRunTable, ReadsByNameAndRejectsRaggedRows) {
  const RunTable t = RunTable::load(write_temp("ok.csv", "time_s,a\n0,1.5\n0.1,2\n"));
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.at(1, t.column("a")), 2.0);
  EXPECT_EQ(t.column("b"), -1);
  EXPECT_THROW((void)t.require("b"), std::runtime_error);
  EXPECT_THROW(RunTable::load(write_temp("ragged.csv", "time_s,a\n0,1\n0.1\n")),
               std::runtime_error);
  EXPECT_THROW(RunTable::load(write_temp("nan.csv", "time_s,a\n0,x\n")), std::runtime_error);
  EXPECT_THROW(RunTable::load(::testing::TempDir() + "absent.csv"), std::runtime_error);
}

TEST(ReplayData, PackedNodesMatchTheCsvToAMillimetre) {
  const RunFiles files = find_run_files(SB_REPLAY_TEST_RUN);
  ASSERT_FALSE(files.meta.empty());
  ASSERT_FALSE(files.summary.empty());
  const nlohmann::json d = build_replay_data(files);
  const RunTable csv = RunTable::load(files.csv);
  ASSERT_EQ(d["rows"].get<std::size_t>(), csv.rows());
  const auto first = unbase64(d["nodes"]["first_mm_i32"].get<std::string>());
  const auto steps = unbase64(d["nodes"]["steps_mm"].get<std::string>());
  ASSERT_EQ(d["nodes"]["step_type"], "i16");
  std::vector<std::int64_t> acc(36);
  for (std::size_t k = 0; k < 36; ++k) acc[k] = read_le<std::int32_t>(first, k);
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    for (std::size_t k = 0; k < 36; ++k) {
      if (r > 0) acc[k] += read_le<std::int16_t>(steps, (r - 1) * 36 + k);
      const std::string name =
          "n" + std::to_string(k / 3) + "_" + std::string(1, "xyz"[k % 3]) + "_m";
      ASSERT_NEAR(static_cast<double>(acc[k]) / 1000.0, csv.at(r, csv.require(name)), 0.0005)
          << name << " row " << r;
    }
  }
  EXPECT_EQ(d["targets_m"].size(), 2u);
  EXPECT_EQ(d["cables"].size(), 24u);
  EXPECT_TRUE(d.contains("boards_i8"));
  EXPECT_FALSE(d["outcome"].get<std::string>().empty());
}

TEST(ReplayMarkers, FlopsUnknownRecoveriesLostBoardsAndInjectedFaults) {
  const int f0 = 0, f1 = 10;
  const auto on = [](int face) { return std::to_string(topo::face_node_mask(face)); };
  const std::string csv = marker_csv({
      "2.0," + on(f0) + "," + std::to_string(f0) + board_fields(1, f0, 0),
      "2.1,1," + std::to_string(f0) + board_fields(1, -1, 0),               // in flight, unknown
      "2.2," + on(f1) + "," + std::to_string(f1) + board_fields(1, f1, 1),  // landed; recovery
      "2.3," + on(f1) + "," + std::to_string(f1) + board_fields(0, f1, 0),  // board 5 silent
      "2.4," + on(f1) + "," + std::to_string(f1) + board_fields(1, f1, 0),
  });
  const RunTable run = RunTable::load(write_temp("markers.csv", csv));
  const nlohmann::json meta = {{"config",
                                {{"faults",
                                  {{"impulses", {{{"time_s", 2.25}, {"impulse_Ns", {30, 0, 0}}}}},
                                   {"broken_cables", {{{"cable", 7}, {"time_s", 2.35}}}},
                                   {"stuck_motors", nlohmann::json::array()}}}}}};
  const std::vector<Marker> m = find_markers(run, meta);
  const auto find = [&](const std::string& kind) {
    std::vector<Marker> out;
    for (const Marker& x : m) {
      if (x.kind == kind) out.push_back(x);
    }
    return out;
  };
  ASSERT_EQ(find("flop").size(), 1u);
  EXPECT_NEAR(find("flop")[0].start_s, 0.2, 1e-9);
  EXPECT_EQ(find("flop")[0].label, "flop 0 -> 10");
  ASSERT_EQ(find("unknown").size(), 1u);
  EXPECT_NEAR(find("unknown")[0].start_s, 0.1, 1e-9);
  EXPECT_NEAR(find("unknown")[0].end_s, 0.2, 1e-9);
  ASSERT_EQ(find("recovery").size(), 1u);
  EXPECT_EQ(find("recovery")[0].label, "recovery: faceless_rest");
  ASSERT_EQ(find("board").size(), 1u);
  EXPECT_NEAR(find("board")[0].start_s, 0.3, 1e-9);
  EXPECT_NEAR(find("board")[0].end_s, 0.4, 1e-9);
  ASSERT_EQ(find("fault").size(), 2u);
  EXPECT_NEAR(find("fault")[0].start_s, 0.25, 1e-9);
  EXPECT_EQ(find("fault")[1].label, "broken cable 7");
}

TEST(ReplayPage, InlinesThreeAndTheDataWithNoExternalReference) {
  const nlohmann::json d = build_replay_data(find_run_files(SB_REPLAY_TEST_RUN));
  const std::string html = render_page(d);
  EXPECT_EQ(html.find("@REPLAY_"), std::string::npos);
  EXPECT_EQ(html.find("@THREE_"), std::string::npos);
  EXPECT_NE(html.find("REVISION = '187'"), std::string::npos);  // three.core.js is in
  EXPECT_NE(html.find("class WebGLRenderer"), std::string::npos);
  EXPECT_NE(html.find("class OrbitControls"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
}

}  // namespace
}  // namespace sb::replay
