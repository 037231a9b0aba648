// `hil run --emulate`: which boards run a board image under qemu-user, and the argv that starts
// each board.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "tools/cli/board_emulation.hpp"

namespace {

using sb::cli::board_commands;
using sb::cli::BoardImages;
using sb::cli::EmulatedImages;
using sb::cli::parse_emulate_spec;

TEST(EmulateSpec, EmptyIsAllNative) {
  for (const std::string& image : parse_emulate_spec("")) EXPECT_TRUE(image.empty());
}

TEST(EmulateSpec, ChosenBoardsAndTheirArchitectures) {
  const BoardImages images = parse_emulate_spec("0=arm64,3=armhf,5=arm64");
  EXPECT_EQ(images[0], "arm64");
  EXPECT_EQ(images[3], "armhf");
  EXPECT_EQ(images[5], "arm64");
  EXPECT_TRUE(images[1].empty());
  EXPECT_TRUE(images[2].empty());
  EXPECT_TRUE(images[4].empty());
}

TEST(EmulateSpec, RefusesBadText) {
  for (const char* text : {"6=arm64", "0=x86", "0arm64", "=arm64", "0=arm64,0=armhf", "0=arm64,",
                           "10=arm64", "0=", ",", "a=arm64"}) {
    EXPECT_THROW(parse_emulate_spec(text), std::runtime_error) << text;
  }
}

TEST(BoardCommands, NativeBoardsRunStrutFwEmulatedOnesQemuWithTheCrossLibc) {
  // /bin/true stands for an image: only its being executable is checked here.
  const auto commands = board_commands("/native/strut-fw", parse_emulate_spec("1=arm64,4=armhf"),
                                       EmulatedImages{"/bin/true", "/bin/true"});
  EXPECT_EQ(commands[0], std::vector<std::string>{"/native/strut-fw"});
  ASSERT_EQ(commands[1].size(), 6u);
  EXPECT_NE(commands[1][0].find("qemu-aarch64"), std::string::npos);
  EXPECT_EQ(commands[1][2], "/usr/aarch64-linux-gnu");
  EXPECT_EQ(commands[1][4], "LD_LIBRARY_PATH=/lib");  // ld.so and libc from one glibc
  EXPECT_EQ(commands[1][5], "/bin/true");
  ASSERT_EQ(commands[4].size(), 6u);
  EXPECT_NE(commands[4][0].find("qemu-arm"), std::string::npos);
  EXPECT_EQ(commands[4][2], "/usr/arm-linux-gnueabihf");
}

TEST(BoardCommands, AnEmulatedBoardNeedsItsImage) {
  EXPECT_THROW(board_commands("/native/strut-fw", parse_emulate_spec("2=armhf"),
                              EmulatedImages{"/bin/true", ""}),
               std::runtime_error);
  EXPECT_THROW(board_commands("/native/strut-fw", parse_emulate_spec("2=arm64"),
                              EmulatedImages{"/no/such/strut-fw", ""}),
               std::runtime_error);
}

}  // namespace
