// Finds a start state that puts the virtual robot at rest on a given set of endcaps: a start face
// and 24 held rest lengths, drawn at random (seeded) until the settled contact word is the set.
// The recovery regression tests (test_closed_loop_recovery.cpp) start from what it prints; run it
// again when the physics changes and a test's precondition (the settled word) no longer holds.
//   rest_shape_search NODE,NODE,...|faceless|two-face [TRIES] [SEED]
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "firmware/state/contact_assembler.hpp"
#include "firmware/state/face_rule.hpp"
#include "sim_hal/virtual_robot.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: rest_shape_search NODE,NODE,... [TRIES] [SEED]\n");
    return 2;
  }
  const std::string what = argv[1];
  unsigned want = 0;
  if (what != "faceless" && what != "two-face") {
    std::stringstream nodes(what);
    for (std::string n; std::getline(nodes, n, ',');) want |= 1u << std::stoi(n);
  }
  const auto matches = [&](unsigned word) {
    const int fitting = std::popcount(sb::fw::faces_fitting(word, sb::fw::kAllNodesMask));
    if (what == "faceless") return fitting == 0 && std::popcount(word) >= 3;
    if (what == "two-face") return fitting >= 2;
    return word == want;
  };
  const int tries = argc > 2 ? std::atoi(argv[2]) : 2000;
  std::mt19937_64 rng(argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1);
  std::uniform_real_distribution<double> length(0.6, 1.1);
  std::uniform_int_distribution<int> face(0, sb::topo::kFaces - 1);
  const sb::sim::SimConfig config;
  for (int t = 0; t < tries; ++t) {
    const int f = face(rng);
    double lengths[sb::topo::kCables];
    // Rounded as printed, so the printed state is the one that was found.
    for (double& l : lengths) l = std::round(length(rng) * 1000.0) / 1000.0;
    sb::sim::VirtualRobot robot(config, 1);
    robot.place(f, 0.0);
    robot.settle(2.0);
    for (int c = 0; c < sb::topo::kCables; ++c) robot.command_rest_length(c, lengths[c]);
    if (!robot.settle(10.0)) continue;
    if (!matches(robot.contact_bits())) continue;
    std::printf("contacts 0x%03x, start face %d, held rest lengths (m):", robot.contact_bits(), f);
    for (double l : lengths) std::printf(" %.3f", l);
    std::printf("\n");
    return 0;
  }
  std::fprintf(stderr, "rest_shape_search: no start state in %d tries\n", tries);
  return 1;
}
