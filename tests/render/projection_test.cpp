// The GL projection equals P = K [R | t] (DESIGN §5): small bright markers rendered all over the
// image, borders included, are found by sub-pixel centroid within a quarter pixel of P·X, in
// both cameras, with both GL backends, with and without multisampling.
#include "trackgrasp/render/projection.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "render_test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/render/default_rig.hpp"
#include "trackgrasp/render/renderer.hpp"

namespace trackgrasp::render {
namespace {

using testing::centroid;

constexpr double kPixelTol = 0.25;  // a quarter pixel (DESIGN §5, issue 3)
// Marker radius: 2.2 px with multisampling; without it a disc's edge is a staircase and a
// 2-px disc's centroid wanders by up to 0.28 px, so aliased frames get 6-px markers.
double marker_radius_px(int msaa) { return msaa > 0 ? 2.2 : 6.0; }

struct Placed {
  Marker marker;
  core::Vec2 expected_uv;
};

// A 6 x 6 grid of markers from border to border (centres radius + 0.9 px from the edges:
// the outermost discs reach the image's first and last pixel rows), at fractional pixel
// positions and depths from 1.0 to 2.2 m.
std::vector<Placed> marker_grid(const core::PinholeCamera& cam, bool with_distortion,
                                double radius_px) {
  std::vector<Placed> out;
  constexpr int kN = 6;
  const double frac[kN] = {0.1, 0.37, 0.5, 0.73, 0.91, 0.1};
  const double m = radius_px + 0.9;
  int k = 0;
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i, ++k) {
      const double u =
          m + (cam.width - 1 - 2 * m) * i / (kN - 1) + (i % (kN - 1) == 0 ? 0.0 : frac[j]);
      const double v =
          m + (cam.height - 1 - 2 * m) * j / (kN - 1) + (j % (kN - 1) == 0 ? 0.0 : frac[i]);
      const double Z = 1.0 + 0.3 * (k % 5);  // depth along the optical axis
      core::Vec3 origin;
      const core::Vec3 d = cam.ray_W(core::Vec2(u, v), origin, with_distortion);
      const double along = d.dot(cam.X_WC.linear().col(2));
      Placed p;
      p.marker.p_W = origin + d * (Z / along);
      p.marker.radius_m = radius_px * Z / cam.fx;
      p.marker.grey = 255;
      EXPECT_TRUE(cam.project(p.marker.p_W, p.expected_uv, with_distortion));
      out.push_back(p);
    }
  }
  return out;
}

// Renders camera `cam`'s markers alone on black and returns the worst centroid error; also
// checks the mean error vector (a half-pixel slip would show there first).
double worst_marker_error(Renderer& r, int cam, bool with_distortion, const std::string& what) {
  const core::PinholeCamera& c = r.rig().cameras[static_cast<std::size_t>(cam)];
  const double radius = marker_radius_px(r.params().msaa_samples);
  const int window = static_cast<int>(std::ceil(radius)) + 3;  // the disc plus black around it
  const std::vector<Placed> placed = marker_grid(c, with_distortion, radius);
  std::vector<Marker> markers;
  for (const auto& p : placed) markers.push_back(p.marker);
  r.set_markers(markers);
  const world::WorldParams w = world::default_world_params();
  const auto img = testing::render_camera(r, testing::state_at(w, 0), cam);
  double worst = 0.0;
  core::Vec2 mean = core::Vec2::Zero();
  for (const auto& p : placed) {
    const auto found = centroid(img.view(), p.expected_uv, window);
    EXPECT_TRUE(found.has_value()) << what << ": no marker near " << p.expected_uv.transpose();
    if (!found) continue;
    const double err = (*found - p.expected_uv).norm();
    mean += (*found - p.expected_uv) / static_cast<double>(placed.size());
    worst = std::max(worst, err);
    EXPECT_LT(err, kPixelTol) << what << " camera " << cam << ": marker expected at ("
                              << p.expected_uv.x() << ", " << p.expected_uv.y() << ") found at ("
                              << found->x() << ", " << found->y() << ")";
  }
  // A systematic offset: the mean over 36 markers of errors that are otherwise spread.
  EXPECT_LT(mean.norm(), 0.05) << what << " camera " << cam << ": mean error " << mean.transpose();
  std::printf(
      "[ projection ] %s camera %d: worst centroid error %.4f px, mean (%+.4f, %+.4f) px"
      " over %zu markers\n",
      what.c_str(), cam, worst, mean.x(), mean.y(), placed.size());
  return worst;
}

std::unique_ptr<Renderer> markers_only(const core::StereoRig& rig, GlBackend gl, int msaa,
                                       bool distort = false) {
  RenderParams p = testing::clean_params(gl, msaa);
  p.distort = distort;
  auto r = std::make_unique<Renderer>(world::default_world_params(), rig, p);
  SceneLayers none;
  none.floor = none.table = none.track = none.train = none.arm = none.gripper = false;
  none.shadows = false;
  r->set_layers(none);
  return r;
}

TEST(Projection, ClipMatrixPutsWorldPointsWherePPutsThem) {
  core::PinholeCamera cam;
  cam.width = 320;
  cam.height = 200;
  cam.fx = 410.0;
  cam.fy = 395.0;
  cam.cx = 170.3;
  cam.cy = 91.8;
  cam.X_WC = core::look_at(core::Vec3(1.5, 0.4, 0.9), core::Vec3(0.5, 0.0, 0.0));
  const core::Mat4 M = clip_from_world(cam, 0.05, 20.0);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uni(-0.6, 0.6);
  for (int k = 0; k < 1000; ++k) {
    const core::Vec3 p(0.5 + uni(rng), uni(rng), 0.3 * uni(rng));
    core::Vec2 uv;
    ASSERT_TRUE(cam.project(p, uv)) << "seed 12345, point " << k;
    const core::Vec2 gl_uv = pixel_from_clip(M, p, cam.width, cam.height);
    EXPECT_NEAR(gl_uv.x(), uv.x(), 1e-9) << "seed 12345, point " << k;
    EXPECT_NEAR(gl_uv.y(), uv.y(), 1e-9) << "seed 12345, point " << k;
  }
}

TEST(Projection, NearAndFarMapToTheEndsOfTheDepthRange) {
  core::PinholeCamera cam;
  const core::Mat4 M = clip_from_camera(cam, 0.1, 10.0);
  const Eigen::Vector4d n = M * Eigen::Vector4d(0.01, -0.02, 0.1, 1.0);
  const Eigen::Vector4d f = M * Eigen::Vector4d(0.3, 0.2, 10.0, 1.0);
  EXPECT_NEAR(n.z() / n.w(), -1.0, 1e-12);
  EXPECT_NEAR(f.z() / f.w(), 1.0, 1e-12);
  EXPECT_THROW(clip_from_camera(cam, 0.0, 1.0), core::Error);
  EXPECT_THROW(clip_from_camera(cam, 2.0, 1.0), core::Error);
}

struct BackendCase {
  GlBackend gl;
  int msaa;
};

class ProjectionOnBackend : public ::testing::TestWithParam<BackendCase> {};

TEST_P(ProjectionOnBackend, MarkersAppearWithinAQuarterPixelOfPInBothCameras) {
  const auto [gl, msaa] = GetParam();
  const auto r = markers_only(default_rig(world::default_world_params()), gl, msaa);
  const std::string what = std::string(gl_backend_name(gl)) + " msaa " + std::to_string(msaa);
  for (int cam = 0; cam < 2; ++cam) EXPECT_LT(worst_marker_error(*r, cam, false, what), kPixelTol);
}

INSTANTIATE_TEST_SUITE_P(Backends, ProjectionOnBackend,
                         ::testing::Values(BackendCase{GlBackend::kOsmesa, 4},
                                           BackendCase{GlBackend::kOsmesa, 0},
                                           BackendCase{GlBackend::kEgl, 4},
                                           BackendCase{GlBackend::kEgl, 0}),
                         [](const auto& info) {
                           return std::string(gl_backend_name(info.param.gl)) + "_msaa" +
                                  std::to_string(info.param.msaa);
                         });

TEST(Projection, OffCentrePrincipalPointNonSquarePixelsAndOddSizeStillMatchP) {
  core::StereoRig rig = default_rig(world::default_world_params());
  for (auto& cam : rig.cameras) {
    cam.width = 203;
    cam.height = 151;
    cam.fx = 260.0;
    cam.fy = 241.5;
    cam.cx = 90.7;
    cam.cy = 81.2;
  }
  rig.cameras[1].width = 160;  // the two cameras need not share a size
  rig.cameras[1].cx = 77.0;
  const auto r = markers_only(rig, GlBackend::kOsmesa, 4);
  for (int cam = 0; cam < 2; ++cam)
    EXPECT_LT(worst_marker_error(*r, cam, false, "off-centre K"), kPixelTol);
}

TEST(Projection, DistortedFramesPutMarkersWhereTheDistortedModelProjectsThem) {
  core::StereoRig rig = default_rig(world::default_world_params());
  rig.cameras[0].dist = {-0.25, 0.08, 0.001, -0.0015, 0.0};  // barrel
  rig.cameras[1].dist = {0.12, -0.02, 0.0, 0.0, 0.0};        // pincushion
  const auto r = markers_only(rig, GlBackend::kOsmesa, 4, /*distort=*/true);
  for (int cam = 0; cam < 2; ++cam)
    EXPECT_LT(worst_marker_error(*r, cam, true, "distorted"), kPixelTol);
}

}  // namespace
}  // namespace trackgrasp::render
