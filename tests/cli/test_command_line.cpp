// The command a trained pool records: the same text whichever machine and directory it ran in.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tools/cli/command_line.hpp"

namespace {

using sb::cli::portable_command_line;
using sb::cli::portable_word;

const std::filesystem::path kRepo = "/home/lab/superball";

TEST(CommandLine, PathsInsideTheRepositoryAreRelativeToItsTop) {
  EXPECT_EQ(portable_word("/home/lab/superball/policies/pools/default.json", "/tmp", kRepo),
            "policies/pools/default.json");
  // Typed relative to a directory below the top, or with a detour: the same file, the same text.
  EXPECT_EQ(portable_word("../policies/pools/default.json", kRepo / "build", kRepo),
            "policies/pools/default.json");
  EXPECT_EQ(portable_word("policies/./pools/../pools/default.json", kRepo, kRepo),
            "policies/pools/default.json");
  EXPECT_EQ(portable_word("--from-pool=/home/lab/superball/policies/pools/a.json", "/", kRepo),
            "--from-pool=policies/pools/a.json");
}

TEST(CommandLine, AbsolutePathsElsewhereKeepOnlyTheirName) {
  EXPECT_EQ(portable_word("/work/runs/s13/train/final", kRepo, kRepo), "final");
  EXPECT_EQ(portable_word("/work/runs/s13/train/final/", kRepo, kRepo), "final");
  EXPECT_EQ(portable_word("--out=/work/runs/final", kRepo, kRepo), "--out=final");
  // A sibling whose name starts like the repository's is not inside it.
  EXPECT_EQ(portable_word("/home/lab/superball-old/pool.json", kRepo, kRepo), "pool.json");
}

TEST(CommandLine, OtherWordsAreAsTyped) {
  EXPECT_EQ(portable_word("--generations", "/x", kRepo), "--generations");
  EXPECT_EQ(portable_word("30", "/x", kRepo), "30");
  EXPECT_EQ(portable_word("runs/final", "/work", kRepo), "runs/final") << "relative, outside";
  EXPECT_EQ(portable_word("terrain.kind=a/b", kRepo, kRepo), "terrain.kind=a/b") << "a setting";
  EXPECT_EQ(portable_word("--targets=8,0;8,8", kRepo, kRepo), "--targets=8,0;8,8");
}

TEST(CommandLine, TheWholeCommandReadsTheSameOnTwoMachines) {
  const std::vector<std::string> lab = {"/home/lab/superball/build/release/tools/superball",
                                        "train",
                                        "flop",
                                        "--out",
                                        "/work/runs/s13/final",
                                        "--from-pool",
                                        "policies/pools/evolved_0.3mps.json",
                                        "--seed",
                                        "1"};
  const std::vector<std::string> ci = {"../build/ci/tools/superball",
                                       "train",
                                       "flop",
                                       "--out",
                                       "/scratch/ci/final",
                                       "--from-pool",
                                       "/builds/sb/policies/pools/evolved_0.3mps.json",
                                       "--seed",
                                       "1"};
  const std::string want =
      "superball train flop --out final --from-pool policies/pools/evolved_0.3mps.json --seed 1";
  EXPECT_EQ(portable_command_line(lab, kRepo, kRepo), want);
  EXPECT_EQ(portable_command_line(ci, "/builds/sb/tools", "/builds/sb"), want);
}

TEST(CommandLine, WordsTheShellWouldSplitAreQuoted) {
  EXPECT_EQ(portable_command_line({"superball", "run", "--targets", "8,0;8,8", "it's"}, "/", kRepo),
            "superball run --targets '8,0;8,8' 'it'\\''s'");
  EXPECT_EQ(portable_command_line({"superball", "--name", ""}, "/", kRepo), "superball --name ''");
}

}  // namespace
