// The TUM trajectories of a run (write_arm_run: tum_truth.txt, tum_host_prediction.txt,
// tum_tool.txt; issue 25): `t x y z qx qy qz qw` lines, read back here as evo reads them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

struct TumPose {
  double t;
  core::Vec3 p;
  Eigen::Quaterniond q;
};

std::vector<TumPose> read_tum(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<TumPose> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    TumPose p;
    double qx, qy, qz, qw;
    ls >> p.t >> p.p.x() >> p.p.y() >> p.p.z() >> qx >> qy >> qz >> qw;
    EXPECT_FALSE(ls.fail()) << file << ": " << line;
    std::string rest;
    EXPECT_FALSE(ls >> rest) << file << ": more than 8 fields: " << line;
    p.q = Eigen::Quaterniond(qw, qx, qy, qz);
    out.push_back(p);
  }
  return out;
}

TEST(TumOutput, TruthPredictionAndToolAreTimeOrderedPosesOfTheRun) {
  const SimScenario s = load_sim_scenario("default", {"duration=3"});
  const ArmRunResult r = run_arm(s.run);
  const auto dir = testing::make_scratch_dir("tum_output");
  write_arm_run(r, dir);
  const std::vector<TumPose> truth = read_tum(dir / "tum_truth.txt");
  const std::vector<TumPose> tool = read_tum(dir / "tum_tool.txt");
  const std::vector<TumPose> pred = read_tum(dir / "tum_host_prediction.txt");
  ASSERT_EQ(truth.size(), r.rows.size());
  ASSERT_EQ(tool.size(), r.rows.size());
  ASSERT_GT(pred.size(), 100u);  // packets from the end of the warm-up on
  for (const auto* f : {&truth, &tool, &pred})
    for (std::size_t k = 0; k < f->size(); ++k) {
      EXPECT_NEAR((*f)[k].q.norm(), 1.0, 1e-12);
      if (k > 0) {
        EXPECT_GT((*f)[k].t, (*f)[k - 1].t) << "stamps strictly increasing";
      }
    }
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    EXPECT_EQ(truth[k].t, r.rows[k].t_s);
    EXPECT_LT((truth[k].p - r.rows[k].train_W).norm(), 1e-15);
    EXPECT_LT((tool[k].p - r.rows[k].actual_tool_W).norm(), 1e-15);
    // The Train frame's x is the train's heading in the table plane.
    const core::Vec3 x = truth[k].q.toRotationMatrix().col(0);
    EXPECT_NEAR(x.z(), 0.0, 1e-12);
  }
  // Each prediction is stamped at the instant it predicts: capture + the host's horizon.
  std::size_t i = 0;
  for (const ArmRow& row : r.rows) {
    if (!row.sent) continue;
    ASSERT_LT(i, pred.size());
    EXPECT_NEAR(pred[i].t, row.capture_t_s + s.run.control.trajectory.host_horizon_s, 1e-12);
    EXPECT_LT((pred[i].p - row.host_prediction_W).norm(), 1e-15);
    ++i;
  }
  EXPECT_EQ(i, pred.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::sim
