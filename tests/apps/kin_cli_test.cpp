// `trackgrasp kin fk|ik` end to end, and every kind of bad input the issue names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_fixture.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

constexpr const char* kQHeader = "q1,q2,q3,q4,q5,q6";
constexpr const char* kPoseHeader = "r11,r12,r13,px,r21,r22,r23,py,r31,r32,r33,pz";

std::vector<std::vector<std::string>> read_cells(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::string join(const std::vector<std::string>& cells) {
  std::string s;
  for (const auto& c : cells) {
    if (!s.empty()) s += ',';
    s += c;
  }
  return s;
}

class KinCli : public testing::CliFileTest {
 protected:
  KinCli() : CliFileTest("kin_cli") {}
  std::string out(const std::string& name) const { return out_ + "/" + name; }
  void expect_clean_failure(const std::vector<std::string>& args, const std::string& culprit) {
    std::vector<std::string> argv = {TRACKGRASP_CLI, "kin"};
    argv.insert(argv.end(), args.begin(), args.end());
    expect_clean_failure_of(argv, culprit);
  }
  void expect_fk_failure(const std::string& q_csv, const std::string& culprit) {
    expect_clean_failure({"fk", "--in", write("q.csv", q_csv), "--out", out("poses.csv")}, culprit);
  }
};

TEST_F(KinCli, FkWritesTheNominalPosesOfPuma560Md) {
  const auto in = write("q.csv", std::string(kQHeader) +
                                     "\n0,0,0,0,0,0\n0,1.5707963267948966,-1.5707963267948966,0,0,"
                                     "0\n0,0.7853981633974483,3.141592653589793,0,"
                                     "0.7853981633974483,0\n");
  const auto r = run_command({TRACKGRASP_CLI, "kin", "fk", "--in", in, "--out", out("p.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_cells(out("p.csv"));
  ASSERT_EQ(rows.size(), 4u);
  const std::string header = join(rows[0]);
  EXPECT_EQ(header, kPoseHeader);
  // PUMA560.md's table (rotation rows, position): qz, qr, qn.
  const double want[3][12] = {
      {1, 0, 0, 0.4521, 0, 1, 0, -0.15005, 0, 0, 1, 0.4318},
      {1, 0, 0, 0.0203, 0, 1, 0, -0.15005, 0, 0, 1, 0.8636},
      {0, 0, 1, 0.596303, 0, 1, 0, -0.15005, -1, 0, 0, -0.014354},
  };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 12; ++j)
      EXPECT_NEAR(std::stod(rows[std::size_t(i) + 1][std::size_t(j)]), want[i][j], 1e-6)
          << "row " << i << " column " << rows[0][std::size_t(j)];
}

TEST_F(KinCli, FkThenIkSeededWithTheSameJointsGivesThemBack) {
  // Random joints inside the limits (PUMA560.md, shrunk by 5°), |q5| ≥ 5° (clear of the wrist
  // singularity), plus the wrist-singular qz, where q4 is the seed's and so is q4 + q6.
  const double lo[6] = {-155, -40, -220, -105, 5, -261}, hi[6] = {155, 220, 40, 165, 95, 261};
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::string q_csv = std::string(kQHeader) + "\n0,0,0,0,0,0\n";
  std::vector<std::vector<double>> q_in = {{0, 0, 0, 0, 0, 0}};
  for (int n = 0; n < 100; ++n) {
    std::vector<double> q(6);
    for (int i = 0; i < 6; ++i) q[i] = (lo[i] + (hi[i] - lo[i]) * u(rng)) * std::numbers::pi / 180;
    if (n % 2) q[4] = -q[4];
    q_in.push_back(q);
    for (int i = 0; i < 6; ++i) {
      std::ostringstream s;
      s.precision(17);
      s << q[i];
      q_csv += s.str() + (i < 5 ? "," : "\n");
    }
  }
  const auto q_file = write("q.csv", q_csv);
  auto r = run_command({TRACKGRASP_CLI, "kin", "fk", "--in", q_file, "--out", out("p.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({TRACKGRASP_CLI, "kin", "ik", "--in", out("p.csv"), "--seeds", q_file, "--out",
                   out("q.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("101 rows"), std::string::npos) << r.out;
  const auto rows = read_cells(out("q.csv"));
  ASSERT_EQ(rows.size(), q_in.size() + 1);
  const std::string header = join(rows[0]);
  EXPECT_EQ(header, std::string(kQHeader) + ",n_solutions,status");
  for (std::size_t n = 0; n < q_in.size(); ++n) {
    const auto& row = rows[n + 1];
    ASSERT_EQ(row.size(), 8u);
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_NEAR(std::stod(row[i]), q_in[n][i], 1e-7) << "row " << n << ", q" << i + 1;
    if (n == 0) {
      EXPECT_EQ(row[7], "singular_wrist");
    } else {
      EXPECT_EQ(row[7], "ok") << "row " << n;
      EXPECT_EQ(row[6], "8") << "row " << n;
    }
  }
}

TEST_F(KinCli, IkReportsUnreachablePosesPerRowAndSucceeds) {
  const auto poses =
      write("p.csv", std::string(kPoseHeader) +
                         "\n1,0,0,0.05,0,1,0,0,0,0,1,0.3\n1,0,0,1.2,0,1,0,0,0,0,1,0\n");
  const auto seeds = write("s.csv", std::string(kQHeader) + "\n0,0,0,0,0,0\n0,0,0,0,0,0\n");
  const auto r = run_command(
      {TRACKGRASP_CLI, "kin", "ik", "--in", poses, "--seeds", seeds, "--out", out("q.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_cells(out("q.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].back(), "out_of_reach_inside_shoulder_cylinder");
  EXPECT_EQ(rows[2].back(), "out_of_reach_beyond_stretched_arm");
  EXPECT_EQ(rows[1][6], "0");
}

TEST_F(KinCli, MissingFilesAreErrorsNamingTheFile) {
  expect_clean_failure({"fk", "--in", (dir_ / "none.csv").string(), "--out", out("p.csv")},
                       "none.csv");
  const auto poses = write("p.csv", std::string(kPoseHeader) + "\n1,0,0,0.5,0,1,0,0,0,0,1,0\n");
  expect_clean_failure(
      {"ik", "--in", poses, "--seeds", (dir_ / "noseeds.csv").string(), "--out", out("q.csv")},
      "noseeds.csv");
  expect_clean_failure(
      {"ik", "--in", (dir_ / "nopose.csv").string(), "--seeds", poses, "--out", out("q.csv")},
      "nopose.csv");
}

TEST_F(KinCli, MissingOrExtraColumnsAreErrorsNamingLineAndField) {
  expect_fk_failure("q1,q2,q3,q4,q5\n0,0,0,0,0\n", "line 1, q6");
  expect_fk_failure("q1,q2,q3,q4,q5,q6,q7\n0,0,0,0,0,0,0\n", "line 1, q7");
  expect_fk_failure(std::string(kQHeader) + "\n0,0,0,0,0\n", "line 2, q6");
  expect_fk_failure(std::string(kQHeader) + "\n0,0,0,0,0,0\n0,0,0,0,0,0,1\n", "line 3, column 7");
}

TEST_F(KinCli, MalformedAndNonFiniteNumbersAreErrorsNamingLineAndField) {
  expect_fk_failure(std::string(kQHeader) + "\n0,zero,0,0,0,0\n", "line 2, q2");
  expect_fk_failure(std::string(kQHeader) + "\n0,0,nan,0,0,0\n", "line 2, q3");
  expect_fk_failure(std::string(kQHeader) + "\n0,0,0,inf,0,0\n", "line 2, q4");
  expect_fk_failure(std::string(kQHeader) + "\n0,0,0,0,,0\n", "line 2, q5");
  const auto seeds = write("s.csv", std::string(kQHeader) + "\n0,0,0,0,0,0\n");
  expect_clean_failure(
      {"ik", "--in", write("p.csv", std::string(kPoseHeader) + "\n1,0,0,0.5,0,1,0,0,0,0,1,nan\n"),
       "--seeds", seeds, "--out", out("q.csv")},
      "line 2, pz");
  expect_clean_failure(
      {"ik", "--in", write("p.csv", std::string(kPoseHeader) + "\n1,0,0,0.5,0,2,0,0,0,0,1,0\n"),
       "--seeds", seeds, "--out", out("q.csv")},
      "line 2, r11..r33");
  expect_clean_failure(
      {"ik", "--in", write("p.csv", std::string(kPoseHeader) + "\n1,0,0,0.5,0,1,0,0,0,0,1,0\n"),
       "--seeds", write("s2.csv", std::string(kQHeader) + "\n0,0,0,0,0,-inf\n"), "--out",
       out("q.csv")},
      "line 2, q6");
}

TEST_F(KinCli, SeedRowCountMustMatchThePoses) {
  const auto poses =
      write("p.csv", std::string(kPoseHeader) +
                         "\n1,0,0,0.5,0,1,0,0,0,0,1,0\n1,0,0,0.5,0,1,0,0,0,0,1,0.1\n");
  const auto seeds = write("s.csv", std::string(kQHeader) + "\n0,0,0,0,0,0\n");
  expect_clean_failure({"ik", "--in", poses, "--seeds", seeds, "--out", out("q.csv")},
                       "s.csv: rows: expected 2 rows");
}

TEST_F(KinCli, HelpShowsAnExample) {
  for (const char* sub : {"fk", "ik"}) {
    const auto r = run_command({TRACKGRASP_CLI, "kin", sub, "--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find(std::string("trackgrasp kin ") + sub + " --in"), std::string::npos)
        << r.out;
  }
}

}  // namespace
}  // namespace trackgrasp
