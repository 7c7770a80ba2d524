// The `render:` and `cameras:` sections of a scenario file (render/scenario.hpp).
#include "trackgrasp/render/scenario.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/camera_info.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"

namespace trackgrasp::render {
namespace {

class RenderScenario : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = trackgrasp::testing::make_scratch_dir("render_scenario"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& text, const std::string& name = "s.yml") {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // The error names the file and the dotted key.
  void expect_error(const std::string& yml, const std::string& key) {
    const auto file = write(yml);
    try {
      const RenderParams p = load_render_params(file);
      (void)load_rig(file, world::default_world_params(), p);
      FAIL() << "no error for:\n" << yml;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.source(), file.string()) << e.what();
      EXPECT_EQ(e.field(), key) << e.what();
    }
  }
  std::filesystem::path dir_;
};

TEST_F(RenderScenario, AFileWithoutTheSectionsGivesTheDefaultsAndTheDefaultRig) {
  const auto file = write("world:\n  track:\n    radius_m: 0.15\n");
  const RenderParams p = load_render_params(file);
  EXPECT_EQ(p.width, 256);
  EXPECT_EQ(p.gl, GlBackend::kOsmesa);
  EXPECT_EQ(p.sensor.noise_sigma_grey, 2.0);
  EXPECT_EQ(p.arm_q_rad, world::kHoverPoseQ);
  const auto w = world::default_world_params();
  const core::StereoRig rig = load_rig(file, w, p);
  const core::StereoRig def = default_rig(w);
  EXPECT_TRUE(rig.cameras[1].X_WC.isApprox(def.cameras[1].X_WC, 1e-15));
}

TEST_F(RenderScenario, EveryRenderKeyIsRead) {
  const auto file = write(
      "render:\n  width_px: 320\n  height_px: 240\n  gl: egl\n  msaa_samples: 4\n"
      "  distort: true\n  near_m: 0.1\n  far_m: 9\n  noise_sigma_grey: 1.5\n"
      "  gain_flicker: 0.02\n  seed: 1234\n  arm_q_rad: [0, 0.1, -0.2, 0.3, -0.4, 0.5]\n"
      "  jaw_opening_m: 0.07\n");
  const RenderParams p = load_render_params(file);
  EXPECT_EQ(p.width, 320);
  EXPECT_EQ(p.height, 240);
  EXPECT_EQ(p.gl, GlBackend::kEgl);
  EXPECT_EQ(p.msaa_samples, 4);
  EXPECT_TRUE(p.distort);
  EXPECT_EQ(p.near_m, 0.1);
  EXPECT_EQ(p.far_m, 9.0);
  EXPECT_EQ(p.sensor.noise_sigma_grey, 1.5);
  EXPECT_EQ(p.sensor.gain_flicker, 0.02);
  EXPECT_EQ(p.sensor.seed, 1234u);
  EXPECT_EQ(p.arm_q_rad[5], 0.5);
  EXPECT_EQ(p.jaw_opening_m, 0.07);
  const core::StereoRig rig = load_rig(file, world::default_world_params(), p);
  EXPECT_EQ(rig.cameras[0].width, 320);
  EXPECT_NEAR(rig.cameras[0].fx, 375.0, 1e-12);  // 300 px at 256 wide, scaled
}

TEST_F(RenderScenario, InlineCamerasTakeKDistortionAndALookAtPose) {
  const auto file = write(
      "cameras:\n"
      "  camera0: {K: [310, 305, 120, 130], D: [-0.1, 0.01, 0, 0, 0], eye_W: [1.7, -0.5, 1.0],"
      " target_W: [0.6, 0, 0]}\n"
      "  camera1: {K: [300, 300, 127.5, 127.5], eye_W: [1.7, 0.5, 1.0], target_W: [0.6, 0, 0],"
      " up_W: [0, 0, 1]}\n");
  const core::StereoRig rig = load_rig(file, world::default_world_params(), RenderParams{});
  EXPECT_EQ(rig.cameras[0].fx, 310.0);
  EXPECT_EQ(rig.cameras[0].cy, 130.0);
  EXPECT_EQ(rig.cameras[0].dist[0], -0.1);
  EXPECT_TRUE(rig.cameras[0].X_WC.translation().isApprox(core::Vec3(1.7, -0.5, 1.0)));
  EXPECT_NEAR(rig.T().norm(), 1.0, 1e-12);
}

TEST_F(RenderScenario, ARigFileIsFoundNextToTheScenario) {
  const auto w = world::default_world_params();
  core::StereoRig rig = default_rig(w, 200, 150);
  rig.cameras[1].fx = 333.0;
  core::write_rig(dir_ / "my_rig.yml", rig);
  const auto file = write("cameras:\n  rig_file: my_rig.yml\n");
  const core::StereoRig back = load_rig(file, w, RenderParams{});
  EXPECT_EQ(back.cameras[0].width, 200);
  EXPECT_NEAR(back.cameras[1].fx, 333.0, 1e-9);
}

TEST_F(RenderScenario, MalformedFieldsAreErrorsNamingFileAndDottedKey) {
  expect_error("render:\n  noise_sigma_grey: loud\n", "render.noise_sigma_grey");
  expect_error("render:\n  noise_sigma_grey: -1\n", "render.noise_sigma_grey");
  expect_error("render:\n  width_px: 2.5\n", "render.width_px");
  expect_error("render:\n  width_px: 100000\n", "render.width_px");
  expect_error("render:\n  gl: vulkan\n", "render.gl");
  expect_error("render:\n  distort: maybe\n", "render.distort");
  expect_error("render:\n  seed: '7'\n", "render.seed");
  expect_error("render:\n  arm_q_rad: [0, 1]\n", "render.arm_q_rad");
  expect_error("render:\n  arm_q_rad: [0, 1, 2, x, 4, 5]\n", "render.arm_q_rad[3]");
  expect_error("render:\n  colour: true\n", "render.colour");
  expect_error("render:\n  near_m: 1\n  far_m: 0.5\n", "render.far_m");
  expect_error("render: [1, 2]\n", "render");
  expect_error("cameras:\n  rig_file: nowhere.yml\n", "cameras.rig_file");
  expect_error("cameras:\n  camera0: {K: [1, 2, 3, 4], eye_W: [1, 0, 1], target_W: [0, 0, 0]}\n",
               "cameras");
  expect_error(
      "cameras:\n  camera0: {K: [300, 300, 1], eye_W: [1, 0, 1], target_W: [0, 0, 0]}\n"
      "  camera1: {K: [300, 300, 1, 1], eye_W: [1, 0, 1], target_W: [0, 0, 0]}\n",
      "cameras.camera0.K");
  expect_error(
      "cameras:\n  camera0: {K: [300, 300, 1, 1], eye_W: [1, 0, 1], target_W: [1, 0, 1]}\n"
      "  camera1: {K: [300, 300, 1, 1], eye_W: [1, 0, 1], target_W: [0, 0, 0]}\n",
      "cameras.camera0.target_W");
}

TEST_F(RenderScenario, AMissingOrBrokenFileIsAnErrorNamingIt) {
  const auto missing = dir_ / "absent.yml";
  try {
    load_render_params(missing);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), missing.string());
  }
  const auto broken = write("render: {width_px: 256\n");
  EXPECT_THROW(load_render_params(broken), core::Error);
}

// X_WC0 as the scenario's 16 numbers, row by row, 17 significant digits (read back exactly).
std::string pose_list(const core::Pose& X) {
  std::string s = "[";
  char buf[32];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", X.matrix()(r, c));
      s += (r + c == 0 ? "" : ", ") + std::string(buf);
    }
  return s + "]";
}

TEST_F(RenderScenario, ACameraInfoPairWithExtrinsicsAndX_WC0GivesTheRigTheyWereWrittenFrom) {
  const auto w = world::default_world_params();
  core::StereoRig rig = default_rig(w, 200, 150);
  rig.cameras[1].fx = 333.0;
  rig.cameras[0].dist = {-0.1, 0.02, 1e-3, -2e-4, 0.003};
  std::filesystem::create_directories(dir_ / "cal");
  core::write_stereo_files(core::stereo_files_beside(dir_ / "cal" / "rig.yml"), rig);
  const auto file = write(
      "cameras:\n  camera_info: [cal/rig.left.yaml, cal/rig.right.yaml]\n"
      "  extrinsics: cal/rig.extrinsics.yml\n  X_WC0: " +
      pose_list(rig.cameras[0].X_WC) + "\n");
  const core::StereoRig back = load_rig(file, w, RenderParams{});
  constexpr double kTol = 1e-12;  // the bound for the round trip
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.cameras[i].width, 200);
    EXPECT_EQ(back.cameras[i].height, 150);
    EXPECT_LT((back.cameras[i].K() - rig.cameras[i].K()).cwiseAbs().maxCoeff(), kTol);
    for (std::size_t k = 0; k < 5; ++k)
      EXPECT_NEAR(back.cameras[i].dist[k], rig.cameras[i].dist[k], kTol);
    EXPECT_LT((back.cameras[i].X_WC.matrix() - rig.cameras[i].X_WC.matrix()).cwiseAbs().maxCoeff(),
              kTol);
  }
  // Without X_WC0 camera 0 is the world frame.
  const auto origin = write(
      "cameras:\n  camera_info: [cal/rig.left.yaml, cal/rig.right.yaml]\n"
      "  extrinsics: cal/rig.extrinsics.yml\n",
      "origin.yml");
  EXPECT_TRUE(load_rig(origin, w, RenderParams{}).cameras[0].X_WC.isApprox(core::Pose::Identity()));
}

TEST_F(RenderScenario, CameraInfoKeysThatAreMissingMalformedOrMixedAreErrorsNamingTheKey) {
  core::write_stereo_files(core::stereo_files_beside(dir_ / "rig.yml"),
                           default_rig(world::default_world_params()));
  core::write_rig(dir_ / "rig.yml", default_rig(world::default_world_params()));
  const std::string pair = "  camera_info: [rig.left.yaml, rig.right.yaml]\n";
  const std::string ext = "  extrinsics: rig.extrinsics.yml\n";
  expect_error("cameras:\n" + pair, "cameras.extrinsics");
  expect_error("cameras:\n  camera_info: [rig.left.yaml]\n" + ext, "cameras.camera_info");
  expect_error("cameras:\n  camera_info: rig.left.yaml\n" + ext, "cameras.camera_info");
  expect_error("cameras:\n  camera_info: [rig.left.yaml, nope.yaml]\n" + ext,
               "cameras.camera_info[1]");
  expect_error("cameras:\n" + pair + "  extrinsics: nope.yml\n", "cameras.extrinsics");
  expect_error("cameras:\n" + pair + ext + "  X_WC0: [1, 0, 0]\n", "cameras.X_WC0");
  expect_error(
      "cameras:\n" + pair + ext + "  X_WC0: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
      "cameras.X_WC0");
  expect_error("cameras:\n" + pair + ext + "  rig_file: rig.yml\n", "cameras");
  expect_error("cameras:\n  rig_file: rig.yml\n" + ext, "cameras.extrinsics");
  expect_error("cameras:\n" + pair + ext + "  camera_inf: x\n", "cameras.camera_inf");
  // A bad file the pair names: the error names that file and its field.
  std::ofstream(dir_ / "bad.yaml") << "image_width: 256\n";
  const auto file = write("cameras:\n  camera_info: [bad.yaml, rig.right.yaml]\n" + ext);
  try {
    (void)load_rig(file, world::default_world_params(), RenderParams{});
    FAIL() << "a camera_info without its keys was accepted";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), (dir_ / "bad.yaml").string()) << e.what();
    EXPECT_EQ(e.field(), "image_height") << e.what();
  }
}

}  // namespace
}  // namespace trackgrasp::render
