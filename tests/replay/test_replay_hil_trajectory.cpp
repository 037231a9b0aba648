// What `hil run --log-dir` leaves for the replay, without a bus: the HIL server's trajectory has
// the board columns from the boards' status frames, its .meta.json the targets, and the replay
// reads both (a board that stops talking becomes a timeline marker).
#include <gtest/gtest.h>

#include <filesystem>

#include "firmware/protocol/messages.hpp"
#include "sim_hal/episode/trajectory_meta.hpp"
#include "sim_hal/hil/robot_server.hpp"
#include "sim_hal/virtual_robot.hpp"
#include "tests/hil/queue_port.hpp"
#include "tools/replay/replay_data.hpp"
#include "tools/replay/run_table.hpp"

namespace sb::replay {
namespace {

using test::QueuePort;

TEST(ReplayHilTrajectory, BoardColumnsComeFromTheStatusFrames) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "hil-replay";
  std::filesystem::create_directories(dir);
  const std::string csv = (dir / "trajectory.csv").string();
  QueuePort port;
  sim::hil::ServerOptions o;
  o.settle_s = 0.5;
  o.targets = {{4.0, 0.0}, {4.0, 4.0}};
  o.trajectory_csv = csv;
  {
    sim::hil::RobotServer server(port, o);
    ASSERT_TRUE(server.init());
    const int face = server.robot().face_down();
    std::array<std::uint8_t, topo::kRods> sequence{};
    std::uint64_t now_us = 1'000'000;
    for (int cycle = 0; cycle < 200; ++cycle) {
      for (int s = 0; s < topo::kRods; ++s) {
        if (s == 4 && cycle >= 100) continue;  // board 4 goes silent after 1 s
        fw::proto::StrutStatusMsg m;
        m.strut = s;
        m.sequence = sequence[static_cast<std::size_t>(s)]++;
        m.face = static_cast<std::uint8_t>(face);
        m.flop_state = 17;
        m.fault_word = s == 2 ? 0x02 : 0x00;
        hal::CanFrame f;
        ASSERT_TRUE(fw::proto::encode(m, f));
        port.rx.push_back(f);
      }
      server.cycle(now_us);
      now_us += 10'000;
    }
  }
  const RunTable t = RunTable::load(csv);
  ASSERT_GT(t.rows(), 50u);
  const std::size_t mid = t.rows() / 3;  // all six talking
  EXPECT_EQ(t.at(mid, t.require("b0_alive")), 1.0);
  EXPECT_EQ(t.at(mid, t.require("b3_state")), 17.0);
  EXPECT_EQ(t.at(mid, t.require("b2_fault")), 2.0);
  EXPECT_EQ(t.at(t.rows() - 1, t.require("b4_alive")), 0.0);
  EXPECT_EQ(t.at(t.rows() - 1, t.require("b5_alive")), 1.0);
  ASSERT_TRUE(std::filesystem::exists(sim::trajectory_meta_path(csv)));

  const nlohmann::json d = build_replay_data(find_run_files(dir.string()));
  EXPECT_EQ(d["targets_m"], nlohmann::json({{4.0, 0.0}, {4.0, 4.0}}));
  int board_markers = 0;
  for (const auto& m : d["markers"]) {
    if (m["kind"] == "board") {
      ++board_markers;
      EXPECT_EQ(m["label"], "board 4 silent");
    }
  }
  EXPECT_EQ(board_markers, 1);
}

}  // namespace
}  // namespace sb::replay
