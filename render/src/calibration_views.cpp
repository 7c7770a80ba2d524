// Chessboard poses and renders for a stereo calibration (calibration_views.hpp).
#include "trackgrasp/render/calibration_views.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {

bool board_in_view(const core::PinholeCamera& cam, const Chessboard& b) {
  const double s = b.square_m;
  const double x0 = -2 * s, x1 = (b.inner_cols + 1) * s, y0 = -2 * s, y1 = (b.inner_rows + 1) * s;
  const std::array<core::Vec3, 4> outline = {core::Vec3(x0, y0, 0), core::Vec3(x1, y0, 0),
                                             core::Vec3(x1, y1, 0), core::Vec3(x0, y1, 0)};
  for (const core::Vec3& p_B : outline) {
    core::Vec2 uv;
    if (!cam.project(b.X_WB * p_B, uv)) return false;
    if (uv.x() < 4 || uv.y() < 4 || uv.x() > cam.width - 5 || uv.y() > cam.height - 5) return false;
  }
  const core::Vec3 centre_W =
      b.X_WB * core::Vec3((b.inner_cols - 1) * s / 2, (b.inner_rows - 1) * s / 2, 0);
  const core::Vec3 to_board = (centre_W - cam.X_WC.translation()).normalized();
  return to_board.dot(b.X_WB.linear().col(2)) > std::cos(60.0 * std::numbers::pi / 180.0);
}

std::vector<Chessboard> calibration_boards(const core::StereoRig& rig, const core::Vec3& target_W,
                                           const CalibrationBoardSpec& spec) {
  if (spec.count < 1 || spec.count > 1000 || spec.inner_cols < 2 || spec.inner_rows < 2 ||
      !(spec.square_m > 0.0 && spec.square_m <= 1.0) ||
      !(spec.max_tilt_rad >= 0.0 && spec.max_tilt_rad < 0.5 * std::numbers::pi))
    throw core::Error("render", "calibration boards",
                      "expected 1..1000 boards of at least 2x2 inner corners, a square in (0, 1] "
                      "m and a tilt in [0, pi/2)");
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const core::Vec3 mid =
      0.5 * (rig.cameras[0].X_WC.translation() + rig.cameras[1].X_WC.translation());
  const core::Mat3 R_view = core::look_at(mid, target_W).linear();  // x right, y down, z away
  std::vector<Chessboard> boards;
  for (int tries = 0; static_cast<int>(boards.size()) < spec.count && tries < 20000; ++tries) {
    Chessboard b;
    b.inner_cols = spec.inner_cols;
    b.inner_rows = spec.inner_rows;
    b.square_m = spec.square_m;
    const core::Vec3 centre_W =
        target_W + R_view * core::Vec3(0.18 * u(rng), 0.10 * u(rng), 0.25 * u(rng));
    const core::Mat3 R0 = core::look_at(mid, centre_W).linear();
    const double tilt = spec.max_tilt_rad;
    const core::Mat3 R =
        R0 * Eigen::AngleAxisd(tilt * u(rng), core::Vec3::UnitX()).toRotationMatrix() *
        Eigen::AngleAxisd(tilt * u(rng), core::Vec3::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd(std::numbers::pi * u(rng), core::Vec3::UnitZ()).toRotationMatrix();
    const core::Vec3 centre_B((b.inner_cols - 1) * b.square_m / 2,
                              (b.inner_rows - 1) * b.square_m / 2, 0);
    b.X_WB = core::make_pose(R, centre_W - R * centre_B);
    if (board_in_view(rig.cameras[0], b) && board_in_view(rig.cameras[1], b)) boards.push_back(b);
  }
  return boards;
}

RenderedBoards render_boards(const world::WorldParams& world, const core::StereoRig& rig,
                             const RenderParams& params, const std::vector<Chessboard>& boards) {
  RenderedBoards v;
  Renderer renderer(world, rig, params);
  renderer.set_layers(SceneLayers::chessboard_only());
  const world::WorldState state = world::world_state_at(world, 0, world::ArmState{});
  const int w = rig.cameras[0].width, h = rig.cameras[0].height;
  for (std::size_t k = 0; k < boards.size(); ++k) {
    renderer.set_chessboard(boards[k]);
    v.left.emplace_back(w, h);
    v.right.emplace_back(rig.cameras[1].width, rig.cameras[1].height);
    renderer.render_stereo(state, static_cast<std::int64_t>(k), v.left.back().view(),
                           v.right.back().view());
  }
  return v;
}

}  // namespace trackgrasp::render
