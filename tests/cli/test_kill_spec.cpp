// The one --kill parser of `run` and `hil run`: what it accepts and what it rejects.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "tools/cli/kill_spec.hpp"

namespace {

using sb::cli::parse_kill_spec;

TEST(KillSpec, StrutAndTimeWithoutRestart) {
  const sb::sim::BoardKill k = parse_kill_spec("3@12.5");
  EXPECT_EQ(k.strut, 3);
  EXPECT_DOUBLE_EQ(k.time_s, 12.5);
  EXPECT_LT(k.restart_time_s, 0.0);  // stays dead
}

TEST(KillSpec, StrutTimeAndRestart) {
  const sb::sim::BoardKill k = parse_kill_spec("0@5-9");
  EXPECT_EQ(k.strut, 0);
  EXPECT_DOUBLE_EQ(k.time_s, 5.0);
  EXPECT_DOUBLE_EQ(k.restart_time_s, 9.0);
}

TEST(KillSpec, EveryStrutAndTimeZero) {
  for (int s = 0; s < 6; ++s) EXPECT_EQ(parse_kill_spec(std::to_string(s) + "@0").strut, s);
  EXPECT_DOUBLE_EQ(parse_kill_spec("5@0").time_s, 0.0);
}

TEST(KillSpec, RejectsWhatIsNotTheForm) {
  for (const char* bad : {"", "3", "3@", "@5", "6@1", "-1@1", "3@-1", "3:5", "3@5x", "3@5-",
                          "3@5-7x", "3@5+7", "a@5", "3@5-7-9"}) {
    EXPECT_THROW(parse_kill_spec(bad), std::runtime_error) << "'" << bad << "'";
  }
}

TEST(KillSpec, RestartMustComeAfterTheKill) {
  EXPECT_THROW(parse_kill_spec("2@5-5"), std::runtime_error);
  EXPECT_THROW(parse_kill_spec("2@5-4"), std::runtime_error);
  EXPECT_NO_THROW(parse_kill_spec("2@5-5.01"));
}

TEST(KillSpec, ErrorIsOneLineNamingTheText) {
  try {
    parse_kill_spec("9@1");
    FAIL() << "accepted 9@1";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'9@1'"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
