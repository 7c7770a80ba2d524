// `trackgrasp render` end to end: the built binary, run as a user would.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/pipe_emu/frame_source.hpp"

namespace trackgrasp {
namespace {

namespace fs = std::filesystem;
using testing::run_command;

int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> n;
  for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("render_cli"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path out() const { return dir_ / "out"; }
  fs::path scenario(const std::string& text) const {
    const fs::path p = dir_ / "scenario.yml";
    std::ofstream(p) << text;
    return p;
  }
  testing::CommandResult render(std::vector<std::string> args) const {
    args.insert(args.begin(), {TRACKGRASP_CLI, "render"});
    return run_command(args);
  }
  // A failed command says why in one line naming `culprit`, exits non-zero and writes nothing.
  void expect_clean_failure(std::vector<std::string> args, const std::string& culprit) {
    const auto r = render(std::move(args));
    SCOPED_TRACE(r.err);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(count_lines(r.err), 1) << "expected a one-line reason";
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "the error should name " << culprit;
    EXPECT_FALSE(fs::exists(out())) << "a failed run left output behind";
  }
  fs::path dir_;
};

TEST_F(RenderCli, WritesAPngPerCameraPerCycleTheGroundTruthAndTheRig) {
  const auto r = render({"--cycles", "3", "--out", out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(out()),
            (std::vector<std::string>{
                "cam0_000000.png", "cam0_000001.png", "cam0_000002.png", "cam1_000000.png",
                "cam1_000001.png", "cam1_000002.png", "ground_truth.csv", "rig.extrinsics.yml",
                "rig.intrinsics.yml", "rig.left.yaml", "rig.right.yaml", "rig.yml"}))
      << "and no temporary left behind";
  std::ifstream csv(out() / "ground_truth.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "cycle,t_s,train_x_m,train_y_m,train_z_m,train_heading_rad,q1_rad,q2_rad,q3_rad,"
            "q4_rad,q5_rad,q6_rad");
  int rows = 0;
  while (std::getline(csv, row)) {
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 11) << row;
    EXPECT_EQ(row.substr(0, row.find(',')), std::to_string(rows));
    ++rows;
  }
  EXPECT_EQ(rows, 3);
  EXPECT_NE(r.out.find("llvmpipe"), std::string::npos) << "the GL renderer is reported";
}

TEST_F(RenderCli, TheSameScenarioGivesByteIdenticalFramesOnEveryRun) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(render({"--cycles", "2", "--out", a.string(), "--camera", "1"}).exit_code, 0);
  ASSERT_EQ(render({"--cycles", "2", "--out", b.string(), "--camera", "1"}).exit_code, 0);
  EXPECT_EQ(names_in(a),
            (std::vector<std::string>{"cam1_000000.png", "cam1_000001.png", "ground_truth.csv",
                                      "rig.extrinsics.yml", "rig.intrinsics.yml", "rig.left.yaml",
                                      "rig.right.yaml", "rig.yml"}));
  for (const char* f : {"cam1_000000.png", "cam1_000001.png", "ground_truth.csv"})
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
}

TEST_F(RenderCli, VideoHoldsEveryCycleAndEglRendersToo) {
  const auto r = render({"--cycles", "12", "--out", out().string(), "--video", "--gl", "egl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(out()),
            (std::vector<std::string>{"cam0.avi", "cam1.avi", "ground_truth.csv",
                                      "rig.extrinsics.yml", "rig.intrinsics.yml", "rig.left.yaml",
                                      "rig.right.yaml", "rig.yml"}));
  for (const char* f : {"cam0.avi", "cam1.avi"}) {
    auto video = pipe_emu::open_video(out() / f);
    core::Plane<std::uint8_t> frame(256, 256);
    int frames = 0;
    while (video->next(frame.view())) ++frames;
    EXPECT_EQ(frames, 12) << f;
  }
}

TEST_F(RenderCli, AScenarioFileSetsSizeNoiseAndCameras) {
  const fs::path s = scenario(
      "render:\n  width_px: 128\n  height_px: 96\n  noise_sigma_grey: 0\n  gain_flicker: 0\n");
  const auto r =
      render({"--scenario", s.string(), "--cycles", "1", "--out", out().string(), "--camera", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto frames = pipe_emu::open_frames((out() / "cam0_*.png").string());
  core::Plane<std::uint8_t> frame(128, 96);
  EXPECT_TRUE(frames->next(frame.view()));
  EXPECT_NE(r.out.find("128x96"), std::string::npos) << r.out;
}

TEST_F(RenderCli, ItsCameraInfoPairAsAScenarioRendersTheSameRigAndFrames) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(render({"--cycles", "1", "--out", a.string(), "--camera", "0"}).exit_code, 0);
  const core::StereoRig rig = core::read_rig(a / "rig.yml");
  std::string X = "[";
  char buf[32];
  for (int k = 0; k < 16; ++k) {  // X_WC0 row by row, 17 significant digits
    std::snprintf(buf, sizeof buf, "%.17g", rig.cameras[0].X_WC.matrix()(k / 4, k % 4));
    X += (k ? ", " : "") + std::string(buf);
  }
  const fs::path s = scenario(
      "cameras:\n  camera_info: [a/rig.left.yaml, a/rig.right.yaml]\n"
      "  extrinsics: a/rig.extrinsics.yml\n  X_WC0: " +
      X + "]\n");
  const auto r =
      render({"--scenario", s.string(), "--cycles", "1", "--out", b.string(), "--camera", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::StereoRig back = core::read_rig(b / "rig.yml");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT((back.cameras[i].K() - rig.cameras[i].K()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((back.cameras[i].X_WC.matrix() - rig.cameras[i].X_WC.matrix()).cwiseAbs().maxCoeff(),
              1e-12);
  }
  EXPECT_EQ(slurp(a / "cam0_000000.png"), slurp(b / "cam0_000000.png"));
  // A camera_info the scenario names that is broken: one line naming that file and the field.
  std::string left = slurp(a / "rig.left.yaml");
  left.replace(left.find("plumb_bob"), 9, "equidistant");
  std::ofstream(a / "rig.left.yaml", std::ios::trunc) << left;
  fs::remove_all(out());
  expect_clean_failure({"--scenario", s.string(), "--cycles", "1", "--out", out().string()},
                       (a / "rig.left.yaml").string());
}

TEST_F(RenderCli, AMissingScenarioIsAnErrorNamingIt) {
  const std::string missing = (dir_ / "no_such.yml").string();
  expect_clean_failure({"--scenario", missing, "--cycles", "2", "--out", out().string()}, missing);
}

TEST_F(RenderCli, AMalformedFieldIsAnErrorNamingFileAndKey) {
  const fs::path s = scenario("render:\n  noise_sigma_grey: loud\n");
  expect_clean_failure({"--scenario", s.string(), "--cycles", "2", "--out", out().string()},
                       "render.noise_sigma_grey");
  const fs::path w = scenario("world:\n  track:\n    radius_m: -1\n");
  expect_clean_failure({"--scenario", w.string(), "--cycles", "2", "--out", out().string()},
                       "world.track.radius_m");
  const fs::path c = scenario("cameras:\n  camera0: {K: [300, 300, 1]}\n");
  expect_clean_failure({"--scenario", c.string(), "--cycles", "2", "--out", out().string()},
                       c.string());
}

TEST_F(RenderCli, BadFlagsAreErrorsNamingTheFlag) {
  expect_clean_failure({"--cycles", "0", "--out", out().string()}, "--cycles");
  expect_clean_failure({"--cycles", "ten", "--out", out().string()}, "--cycles");
  expect_clean_failure({"--out", out().string()}, "--cycles");
  expect_clean_failure({"--cycles", "2"}, "--out");
  expect_clean_failure({"--cycles", "2", "--out", out().string(), "--camera", "2"}, "--camera");
  expect_clean_failure({"--cycles", "2", "--out", out().string(), "--gl", "vulkan"}, "--gl");
  expect_clean_failure({"--cycles", "2", "--out", out().string(), "--msaa", "99"}, "--msaa");
  std::ofstream(out()) << "a file";  // --out names a file, not a folder
  const auto r = render({"--cycles", "2", "--out", out().string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out()), "a file");
}

TEST_F(RenderCli, HelpShowsAnExample) {
  const auto r = render({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("trackgrasp render --cycles"), std::string::npos) << r.out;
}

TEST_F(RenderCli, BenchRenderHasHelpAndRefusesAJsonPathItCannotWriteBeforeMeasuring) {
  const auto help = run_command({TRACKGRASP_CLI, "bench", "render", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("trackgrasp bench render --json"), std::string::npos) << help.out;
  const std::string bad = (dir_ / "no_such_folder" / "r.json").string();
  const auto r = run_command({TRACKGRASP_CLI, "bench", "render", "--json", bad});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--json"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("bench render:"), std::string::npos) << "it measured before failing";
}

}  // namespace
}  // namespace trackgrasp
