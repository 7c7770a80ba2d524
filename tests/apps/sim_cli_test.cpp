// `trackgrasp sim` end to end, and bad input that must leave no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_support.hpp"
#include "trackgrasp/core/build_info.hpp"
#include "trackgrasp/core/sha256.hpp"
#include "trackgrasp/core/subprocess.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

TEST(SimCli, RunsTheDefaultScenarioAndWritesItsFiles) {
  const auto dir = testing::make_scratch_dir("sim_cli");
  const auto out = dir / "run";
  const auto r =
      run_command({TRACKGRASP_CLI, "sim", "--set", "duration=16", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mode model, filter best, seed 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("SUCCESS"), std::string::npos) << r.out;
  for (const char* f : {"summary.json", "timeseries.csv", "transitions.csv", "timing.json",
                        "scenario_resolved.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j.at("success").get<bool>());
  EXPECT_TRUE(j.at("lifted").get<bool>());
  EXPECT_LT(std::abs(j.at("closure_cross_mm").get<double>()), 10.0);
  EXPECT_TRUE(j.at("track").contains("cross_rms_mm"));
  // Provenance: the build, the overrides, and the sha256 of scenario_resolved.yaml's document
  // (the file after its one comment line).
  const auto& p = j.at("provenance");
  EXPECT_EQ(p.at("version").get<std::string>(), std::string(core::version()));
  EXPECT_EQ(p.at("commit").get<std::string>(), std::string(core::git_commit()));
  EXPECT_EQ(p.at("overrides"), nlohmann::json::array({"duration=16"}));
  std::string resolved = testing::read_file_bytes(out / "scenario_resolved.yaml");
  resolved.erase(0, resolved.find('\n') + 1);
  EXPECT_EQ(p.at("scenario_sha256").get<std::string>(), core::sha256_hex(resolved));
  std::filesystem::remove_all(dir);
}

TEST(SimCli, BadOverridesFailNamingTheKeyAndWriteNothing) {
  const auto dir = testing::make_scratch_dir("sim_cli_bad");
  const auto out = dir / "run";
  for (const char* set : {"sim.filtr=best", "speed=-", "world.train.width_m=-0.1"}) {
    const auto r = run_command({TRACKGRASP_CLI, "sim", "--set", set, "--out", out.string()});
    EXPECT_NE(r.exit_code, 0) << set;
    EXPECT_FALSE(r.err.empty()) << set;
    EXPECT_FALSE(std::filesystem::exists(out)) << set;
  }
  const auto r = run_command(
      {TRACKGRASP_CLI, "sim", "--scenario", (dir / "none.yaml").string(), "--out", out.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("none.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

// --params: the set's keys are the run's first overrides (a --set after them wins), listed in
// the provenance; a set that is not a map of keys, or names a key no scenario has, fails in one
// line naming it, writing nothing.
TEST(SimCli, AParameterSetGoesBeforeTheSetItemsAndABadOneFailsNamingItsFile) {
  const auto dir = testing::make_scratch_dir("sim_cli_params");
  const auto out = dir / "run";
  const auto set = dir / "set.yaml";
  std::ofstream(set) << "control:\n  grasp:\n    min_track_m: 0\n    stable_steps: 30\n";
  auto r =
      run_command({TRACKGRASP_CLI, "sim", "--params", set.string(), "--set",
                   "control.grasp.stable_steps=20", "--set", "duration=1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("provenance").at("overrides"),
            nlohmann::json::array({"control.grasp.min_track_m=0", "control.grasp.stable_steps=30",
                                   "control.grasp.stable_steps=20", "duration=1"}));
  const std::string resolved = testing::read_file_bytes(out / "scenario_resolved.yaml");
  EXPECT_NE(resolved.find("stable_steps: 20"), std::string::npos);
  std::filesystem::remove_all(out);
  std::ofstream(set) << "- 1\n- 2\n";
  r = run_command({TRACKGRASP_CLI, "sim", "--params", set.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(set.string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // A key no scenario has: the set's file and the key are named, not the scenario.
  std::ofstream(set) << "control:\n  grasp:\n    min_track_mm: 0\n";
  r = run_command({TRACKGRASP_CLI, "sim", "--params", set.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("trackgrasp: " + set.string() + ": control.grasp.min_track_mm"), 0u)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove_all(dir);
}

TEST(SimCli, VideoHasOneFramePerVisionCycleOfBothViews) {
  const auto dir = testing::make_scratch_dir("sim_cli_video");
  const auto out = dir / "run";
  const auto r =
      run_command({TRACKGRASP_CLI, "sim", "--video", "--set", "duration=1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::VideoCapture v((out / "video.avi").string());
  ASSERT_TRUE(v.isOpened());
  EXPECT_EQ(v.get(cv::CAP_PROP_FRAME_COUNT), 61);   // t = 0 .. 1 s at 60 Hz
  EXPECT_EQ(v.get(cv::CAP_PROP_FRAME_WIDTH), 512);  // both 256-px cameras side by side
  cv::Mat f;
  ASSERT_TRUE(v.read(f));
  EXPECT_GT(cv::mean(f)[0], 10.0);  // a rendered scene, not black
  for (const auto& e : std::filesystem::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

TEST(SimCli, SnapshotsAreBothViewsAtTheFirstCycleOfEveryStateTheRunEntered) {
  const auto dir = testing::make_scratch_dir("sim_cli_snapshots");
  const auto out = dir / "run";
  // 2 s: ACQUIRE, then TRACK from the first valid prediction (0.76 s); nothing later.
  const auto r = run_command(
      {TRACKGRASP_CLI, "sim", "--snapshots", "--set", "duration=2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat a = cv::imread((out / "snapshot_00_ACQUIRE.png").string());
  const cv::Mat b = cv::imread((out / "snapshot_01_TRACK.png").string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a.cols, 512);  // both 256-px cameras side by side
  EXPECT_EQ(a.rows, 256);
  EXPECT_GT(cv::mean(a)[0], 10.0);              // a rendered scene, not black
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0.0);  // two instants, two images
  // The legend and the header sit on dark bands (15 px) that keep their white text readable on
  // the table: each band's median is dark, its text white, and the scene between is brighter.
  cv::Mat grey;
  cv::cvtColor(b, grey, cv::COLOR_BGR2GRAY);
  const auto median = [](const cv::Mat& m) {
    std::vector<std::uint8_t> v(m.begin<std::uint8_t>(), m.end<std::uint8_t>());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return static_cast<int>(v[v.size() / 2]);
  };
  for (const cv::Rect band : {cv::Rect(0, 0, 512, 15), cv::Rect(0, 241, 512, 15)}) {
    double hi = 0;
    cv::minMaxLoc(grey(band), nullptr, &hi);
    EXPECT_LT(median(grey(band)), 60) << band;
    EXPECT_GE(hi, 250.0) << band;
  }
  EXPECT_GT(median(grey(cv::Rect(0, 200, 512, 40))), 2 * median(grey(cv::Rect(0, 241, 512, 15))));
  int snapshots = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
    snapshots += e.path().filename().string().rfind("snapshot_", 0) == 0;
  }
  EXPECT_EQ(snapshots, 2);
  std::filesystem::remove_all(dir);
}

TEST(SimCli, AnOutputDirectoryWithQuotesCannotInjectGnuplotCommands) {
  // The plots run gnuplot with an -e expression; the output directory is the user's and may
  // hold quotes. One that would close the expression's string and call gnuplot's `system`:
  // nothing may run, and the plots still come out (they are named inside the directory).
  if (!core::program_on_path("gnuplot")) {
    GTEST_SKIP() << "gnuplot is not installed, so no plot runs and there is nothing to inject into";
  }
  const auto dir = testing::make_scratch_dir("sim_cli_quotes");
  const auto pwned = dir / "PWNED";
  const auto out = dir / ("run'; system('touch " + pwned.string() + "'); x='");
  const auto r = run_command({TRACKGRASP_CLI, "sim", "--set", "duration=1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(pwned));
  for (const char* png : {"arc_length.png", "setpoints_xyz.png", "track_xy.png"})
    EXPECT_GT(std::filesystem::file_size(out / png), 1000u) << png;
  std::filesystem::remove_all(dir);
}

TEST(SimCli, ViewNeedsADisplayAndRunsUnderXvfb) {
  const auto dir = testing::make_scratch_dir("sim_cli_view");
  const auto out = dir / "run";
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  ::unsetenv("DISPLAY");
  const auto none = run_command({TRACKGRASP_CLI, "sim", "--view", "--out", out.string()});
  if (!saved.empty()) ::setenv("DISPLAY", saved.c_str(), 1);
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.err.find("xvfb-run"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  if (!core::program_on_path("xvfb-run")) {
    GTEST_SKIP() << "xvfb-run is not installed, so the --view run under Xvfb is not checked";
  }
  const auto r = run_command({"xvfb-run", "-a", TRACKGRASP_CLI, "sim", "--view", "--set",
                              "duration=2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST(SimCli, RenderModeDumpsThePipeStagesOfTheCyclesAsked) {
  const auto dir = testing::make_scratch_dir("sim_cli_dump");
  const auto r = run_command({TRACKGRASP_CLI, "sim", "--set", "mode=render", "--set",
                              "duration=0.8", "--dump", (dir / "dump").string(), "--dump-cycles",
                              "30:31", "--out", (dir / "run").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mode render"), std::string::npos) << r.out;
  for (const char* c : {"cycle_000030", "cycle_000031"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "dump" / c / "contact_sheet.png")) << c;
    EXPECT_TRUE(std::filesystem::exists(dir / "dump" / c / "cam1_histograms.csv")) << c;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "dump" / "cycle_000032"));
  // The model mode has no PIPE: refused before anything is written.
  const auto m = run_command(
      {TRACKGRASP_CLI, "sim", "--dump", (dir / "d2").string(), "--out", (dir / "run2").string()});
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.err.find("render mode"), std::string::npos) << m.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "run2"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp
