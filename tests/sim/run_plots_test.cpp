// The run's plots (write_arm_run; issue 25 item 5): run_marks.gp — the schema's states and the
// run's events the x/y/z plot shades and the XY plot marks —, the host prediction error column
// of the error panel, and the plots themselves where gnuplot is installed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/pixel_count.hpp"
#include "support/test_support.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/subprocess.hpp"
#include "trackgrasp/sim/arm_run.hpp"
#include "trackgrasp/sim/scenario.hpp"

namespace trackgrasp::sim {
namespace {

/// run_marks.gp's lines `name = value` and `array name[n] = [v, ...]`, values as written.
std::map<std::string, std::vector<std::string>> read_marks(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::map<std::string, std::vector<std::string>> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream statements(line);
    for (std::string st; std::getline(statements, st, ';');) {
      const auto eq = st.find('=');
      std::string name = st.substr(0, eq), value = st.substr(eq + 1);
      name.erase(0, name.find_first_not_of(' '));
      name.erase(name.find_last_not_of(' ') + 1);
      if (name.rfind("array ", 0) == 0) name = name.substr(6, name.find('[') - 6);
      value.erase(0, value.find_first_not_of(" ["));
      value.erase(value.find_last_not_of(" ]") + 1);
      std::istringstream items(value);
      for (std::string v; std::getline(items, v, ',');) {
        v.erase(0, v.find_first_not_of(" \""));
        v.erase(v.find_last_not_of(" \"") + 1);
        out[name].push_back(v);
      }
    }
  }
  return out;
}

TEST(RunPlots, TheMarksAreTheRunsStatesClosureAndGraspAndTheErrorColumnIsTheHostsError) {
  const SimScenario s = load_sim_scenario("default", {"duration=16"});
  const ArmRunResult r = run_arm(s.run);
  ASSERT_TRUE(r.summary.closed) << r.summary.failure_reason;
  const auto dir = testing::make_scratch_dir("run_plots");
  const auto pngs = write_arm_run(r, dir);
  const auto marks = read_marks(dir / "run_marks.gp");

  // One stretch per state, in the run's order, from t = 0 to the last row.
  std::vector<std::string> want_states;
  for (const ArmRow& row : r.rows)
    if (want_states.empty() || row.state != want_states.back()) want_states.push_back(row.state);
  EXPECT_EQ(marks.at("state_name"), want_states);
  ASSERT_EQ(marks.at("state_t0").size(), want_states.size());
  EXPECT_EQ(marks.at("state_t0").front(), "0");
  EXPECT_EQ(marks.at("state_t1").back(), core::shortest_text(r.rows.back().t_s));
  for (std::size_t k = 1; k < want_states.size(); ++k)
    EXPECT_EQ(marks.at("state_t0")[k], marks.at("state_t1")[k - 1]);
  std::vector<std::string> from_transitions = {r.transitions.at(0).from};
  for (const auto& tr : r.transitions)
    if (tr.to != tr.from) from_transitions.push_back(tr.to);
  EXPECT_EQ(want_states, from_transitions);

  EXPECT_EQ(marks.at("closure_t").at(0), core::shortest_text(r.summary.time_of_closure_s));
  EXPECT_EQ(std::stod(marks.at("start_x").at(0)), r.rows.front().train_W.x());
  EXPECT_EQ(std::stod(marks.at("tool0_y").at(0)), r.rows.front().actual_tool_W.y());
  const auto at_closure = std::find_if(r.rows.begin(), r.rows.end(), [&](const ArmRow& row) {
    return row.t_s >= r.summary.time_of_closure_s;
  });
  ASSERT_NE(at_closure, r.rows.end());
  EXPECT_EQ(std::stod(marks.at("grasp_x").at(0)), at_closure->actual_tool_W.x());
  EXPECT_EQ(std::stod(marks.at("grasp_y").at(0)), at_closure->actual_tool_W.y());

  // The error panel's host curve: its RMS over the packets after 2 s is the summary's figure.
  double sum2 = 0.0;
  int n = 0;
  for (const ArmRow& row : r.rows)
    if (row.sent && row.host_prediction_t_s >= 2.0 - 1e-9) {
      sum2 += row.host_prediction_error_mm * row.host_prediction_error_mm;
      ++n;
    }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(std::sqrt(sum2 / n), r.summary.host_prediction_rms_mm, 1e-9);
  // ... and over those sent while the schema was in TRACK (the state of the row before: a
  // cycle's packet is sent before its row), the summary's TRACK figure.
  double track2 = 0.0;
  int n_track = 0;
  for (std::size_t i = 1; i < r.rows.size(); ++i)
    if (r.rows[i].sent && r.rows[i].host_prediction_t_s >= 2.0 - 1e-9 &&
        r.rows[i - 1].state == "TRACK") {
      track2 += r.rows[i].host_prediction_error_mm * r.rows[i].host_prediction_error_mm;
      ++n_track;
    }
  ASSERT_GT(n_track, 10);
  ASSERT_LT(n_track, n);
  EXPECT_NEAR(std::sqrt(track2 / n_track), r.summary.host_prediction_track_rms_mm, 1e-9);

  if (!core::program_on_path("gnuplot")) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "gnuplot is not installed: the marks are checked, the plots are not drawn";
  }
  EXPECT_EQ(pngs.size(), 3u);
  // TRACK's shade (#9ecae1 at 45 % over white) fills a large part of every x/y/z/error panel;
  // the closure's dashed line and the four panels make the plot 1150 px tall.
  const cv::Mat xyz = cv::imread((dir / "setpoints_xyz.png").string());
  ASSERT_FALSE(xyz.empty());
  EXPECT_EQ(xyz.rows, 1150);
  EXPECT_GT(testing::pixels_near(xyz, 211, 231, 242, 6), 100000);
  // The XY plot's closure mark (#9467bd) is drawn.
  const cv::Mat xy = cv::imread((dir / "track_xy.png").string());
  ASSERT_FALSE(xy.empty());
  EXPECT_GT(testing::pixels_near(xy, 0x94, 0x67, 0xbd, 6), 20);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::sim
