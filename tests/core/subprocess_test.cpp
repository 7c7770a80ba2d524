// core/subprocess.hpp: programs run from an argument vector, never through a shell.
#include "trackgrasp/core/subprocess.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"

namespace trackgrasp::core {
namespace {

TEST(Subprocess, FindsProgramsOnThePathOnly) {
  EXPECT_TRUE(program_on_path("sh"));
  EXPECT_FALSE(program_on_path("no-such-program-trackgrasp"));
  EXPECT_FALSE(program_on_path("/bin/sh"));  // a path is not a name on $PATH
}

TEST(Subprocess, ArgumentsAreNotInterpretedByAShell) {
  const auto dir = testing::make_scratch_dir("subprocess");
  // If a shell saw this argument it would create `injected`; as an argument it is just text.
  EXPECT_EQ(run_program({"true", "x; touch injected"}, dir), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "injected"));
  // Runs in cwd, and reports the exit status.
  EXPECT_EQ(run_program({"touch", "made_here"}, dir), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "made_here"));
  EXPECT_EQ(run_program({"false"}), 1);
  EXPECT_EQ(run_program({"no-such-program-trackgrasp"}), -1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::core
