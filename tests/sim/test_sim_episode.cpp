// The demo episode and the benchmark: a CSV trajectory with the documented columns, a summary,
// and the bench's step count.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/topology/faces.hpp"
#include "sim_hal/episode/episode.hpp"

namespace sb::sim {
namespace {

int count_fields(const std::string& line) {
  int fields = 1;
  for (char ch : line) fields += ch == ',' ? 1 : 0;
  return fields;
}

TEST(SimEpisode, WritesTrajectoryAndSummary) {
  const std::string path = ::testing::TempDir() + "episode_trajectory.csv";
  const EpisodeSummary s = run_episode(SimConfig{}, 3, 4.0, path, 10.0);
  EXPECT_TRUE(s.settled);
  EXPECT_NEAR(s.duration_s, 4.0, 1e-9);
  EXPECT_GT(s.mean_tension_N, 0.0);
  EXPECT_GE(s.max_tension_N, s.mean_tension_N);
  EXPECT_GE(s.face_down, 0);
  EXPECT_LT(s.face_down, topo::kFaces);
  EXPECT_NE(s.contacts, 0u);
  EXPECT_GE(s.displacement_m, 0.0);

  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("time_s,com_x_m,com_y_m,com_z_m,n0_x_m,", 0), 0u) << header;
  EXPECT_NE(header.find(",rest23_m,tension0_N,"), std::string::npos);
  EXPECT_EQ(header.substr(header.size() - 19), ",contacts,face_down");
  const int columns = 1 + 3 + 3 * 12 + 24 + 24 + 2;
  EXPECT_EQ(count_fields(header), columns);
  std::string line;
  int rows = 0;
  double last_time_s = -1.0;
  while (std::getline(in, line)) {
    ASSERT_EQ(count_fields(line), columns) << line;
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, last_time_s);
    last_time_s = t;
    ++rows;
  }
  // 10 rows a second over the settling and the 4 s of commands, plus the row at release.
  EXPECT_NEAR(rows, 1 + 10 * (last_time_s + 1e-9), 1.0);
  EXPECT_GT(last_time_s, 4.0);
  std::remove(path.c_str());
}

TEST(SimBench, CountsStepsAndTimesThem) {
  const BenchResult r = run_bench(SimConfig{}, 2.0, 1);
  EXPECT_EQ(r.steps, 2000u);
  EXPECT_GT(r.us_per_step, 0.0);
  EXPECT_GT(r.real_time_factor, 0.0);
  EXPECT_NEAR(r.real_time_factor * r.us_per_step, 1e6 * 0.001, 1e-6 * r.real_time_factor);
}

}  // namespace
}  // namespace sb::sim
