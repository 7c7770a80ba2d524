// `trackgrasp filter` end to end, and every kind of bad input the issue names.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "support/cli_fixture.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

class FilterCli : public testing::CliFileTest {
 protected:
  FilterCli() : CliFileTest("filter_cli") {}
  std::string pred() const { return out_ + "/pred.csv"; }
  void expect_clean_failure(const std::vector<std::string>& extra, const std::string& culprit) {
    std::vector<std::string> args = {TRACKGRASP_CLI, "filter", "--out", pred()};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_clean_failure_of(args, culprit);
  }
};

TEST_F(FilterCli, WritesOnePredictionRowPerInputRowAtTheHorizon) {
  std::string csv = "t_s,x_m,y_m,z_m\n";
  for (int k = 0; k < 120; ++k) {
    const double t = k / 60.0;
    csv += k % 10 == 5 ? std::to_string(t) + ",,,\n"  // a gap now and then
                       : std::to_string(t) + "," + std::to_string(0.2 * t) + ",0.1,0.05\n";
  }
  const auto in = write("meas.csv", csv);
  const auto r = run_command({TRACKGRASP_CLI, "filter", "--in", in, "--filter", "cv", "--horizon",
                              "0.35", "--out", pred()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream f(pred());
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "t_s,t_pred_s,x_m,y_m,z_m,vx_mps,vy_mps,heading_rad,curvature_1pm");
  int rows = 0;
  std::string last;
  while (std::getline(f, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 120);
  // The last prediction: x ≈ 0.2 · (119/60 + 0.35) for a constant-velocity input.
  std::stringstream ss(last);
  std::string t, tp, x;
  std::getline(ss, t, ',');
  std::getline(ss, tp, ',');
  std::getline(ss, x, ',');
  EXPECT_NEAR(std::stod(tp) - std::stod(t), 0.35, 1e-9);
  EXPECT_NEAR(std::stod(x), 0.2 * (119 / 60.0 + 0.35), 0.005);
}

TEST_F(FilterCli, EveryFilterRunsOnTheSameInput) {
  const auto in = write("meas.csv", "t_s,x_m,y_m,z_m\n0,0,0,0\n0.1,0.02,0,0\n0.2,0.04,0.001,0\n");
  for (const char* name : {"abg", "cv", "ca", "ctrv", "imm", "paper"}) {
    const auto r =
        run_command({TRACKGRASP_CLI, "filter", "--in", in, "--filter", name, "--out", pred()});
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
}

TEST_F(FilterCli, TimeGoingBackwardsIsAnErrorNamingTheLine) {
  const auto in = write("back.csv", "t_s,x_m,y_m,z_m\n0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n");
  expect_clean_failure({"--in", in, "--filter", "cv"}, "line 4, t_s");
}

TEST_F(FilterCli, NanAndInfAreErrorsNamingLineAndField) {
  expect_clean_failure({"--in", write("nan.csv", "t_s,x_m,y_m,z_m\n0,0,nan,0\n"), "--filter", "cv"},
                       "line 2, y_m");
  expect_clean_failure({"--in", write("inf.csv", "t_s,x_m,y_m,z_m\n0,0,0,inf\n"), "--filter", "cv"},
                       "line 2, z_m");
  expect_clean_failure(
      {"--in", write("tnan.csv", "t_s,x_m,y_m,z_m\nnan,0,0,0\n"), "--filter", "cv"}, "line 2, t_s");
}

TEST_F(FilterCli, MalformedRowsAndHeadersAreErrorsNamingTheLine) {
  expect_clean_failure({"--in", write("cols.csv", "t_s,x_m,y_m,z_m\n0,0,0\n"), "--filter", "cv"},
                       "line 2");
  expect_clean_failure({"--in", write("txt.csv", "t_s,x_m,y_m,z_m\n0,abc,0,0\n"), "--filter", "cv"},
                       "line 2, x_m");
  expect_clean_failure({"--in", write("part.csv", "t_s,x_m,y_m,z_m\n0,1,,\n"), "--filter", "cv"},
                       "line 2");
  expect_clean_failure({"--in", write("hdr.csv", "t,x,y,z\n0,0,0,0\n"), "--filter", "cv"},
                       "line 1");
}

TEST_F(FilterCli, UnknownFilterOrParameterAndMissingFileAreErrors) {
  const auto in = write("ok.csv", "t_s,x_m,y_m,z_m\n0,0,0,0\n");
  expect_clean_failure({"--in", in, "--filter", "kalman9"}, "kalman9");
  expect_clean_failure({"--in", in, "--filter", "abg", "--param", "zeta=3"}, "zeta");
  expect_clean_failure({"--in", in, "--filter", "abg", "--param", "theta=x"}, "theta=x");
  expect_clean_failure({"--in", (dir_ / "none.csv").string(), "--filter", "cv"}, "none.csv");
  expect_clean_failure({"--in", in, "--filter", "cv", "--horizon", "-1"}, "--horizon");
}

}  // namespace
}  // namespace trackgrasp
