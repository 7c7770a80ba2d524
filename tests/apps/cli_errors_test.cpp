// The CLI's contract for bad input (README, "The `trackgrasp` command"): one line on stderr that
// names the culprit, exit code 2, nothing written; and Usage lines that say `trackgrasp`, not
// the path the binary was started from.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

TEST(CliErrors, EveryParseErrorIsOneLineNamingTheFlagAndExitCodeTwo) {
  const auto dir = testing::make_scratch_dir("cli_errors");
  const std::string out = (dir / "out").string();
  struct Case {
    std::vector<std::string> args;
    std::string named;  // what the line must name
  };
  const std::vector<Case> cases = {
      {{"sim"}, "--out"},                                           // a required flag missing
      {{"sim", "--out", out, "--no-such-flag"}, "--no-such-flag"},  // an unknown flag
      {{"sweep", "--seeds", "abc", "--out", out}, "abc"},           // a value that does not convert
      {{"no-such-command"}, "no-such-command"},                     // an unknown subcommand
      {{}, "subcommand"},                                           // none at all
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {TRACKGRASP_CLI};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const auto r = run_command(argv);
    const std::string shown = c.args.empty() ? "(no arguments)" : c.args.front();
    EXPECT_EQ(r.exit_code, 2) << shown << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << shown << ": " << r.err;
    EXPECT_EQ(r.err.rfind("trackgrasp: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.named), std::string::npos) << shown << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << shown;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliErrors, HelpAndVersionSucceedAndUsageSaysTrackgrasp) {
  const auto help = run_command({TRACKGRASP_CLI, "--help"});
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("Usage: trackgrasp "), std::string::npos) << help.out;
  const auto sub = run_command({TRACKGRASP_CLI, "sim", "--help"});
  EXPECT_EQ(sub.exit_code, 0) << sub.err;
  EXPECT_NE(sub.out.find("Usage: trackgrasp sim"), std::string::npos) << sub.out;
  EXPECT_EQ(sub.out.find(TRACKGRASP_CLI), std::string::npos) << "the binary's path in " << sub.out;
  const auto version = run_command({TRACKGRASP_CLI, "--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("trackgrasp"), std::string::npos) << version.out;
}

}  // namespace
}  // namespace trackgrasp
