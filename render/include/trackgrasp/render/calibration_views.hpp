#pragma once
// Chessboard poses for a rendered stereo calibration (render/README.md, "Chessboard"): boards
// that both cameras of a rig see whole, scattered around a target point, and the boards
// rendered through the rig with the sensor model.
//
//     const auto boards = calibration_boards(rig, world.track.centre_W, {.count = 15});
//     const RenderedBoards views = render_boards(world, rig, render_params, boards);
//     // views.left[k], views.right[k]: board k as both cameras see it (sensor noise included)
#include <cstdint>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/render_params.hpp"
#include "trackgrasp/render/renderer.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::render {

struct CalibrationBoardSpec {
  int count = 15;      // boards wanted, [1, 1000]
  int inner_cols = 9;  // the board's inner corners
  int inner_rows = 6;
  double square_m = 0.06;     // (0, 1]: the 12 x 9 squares with the margin are 0.72 x 0.54 m
  std::uint32_t seed = 2024;  // the poses' random source
  double max_tilt_rad = 0.6;  // about both in-plane axes, each way
};

/// Whether the whole board, its margin included, lies inside the camera's image with 4 px to
/// spare and faces the camera at less than 60°.
bool board_in_view(const core::PinholeCamera& cam, const Chessboard& board);

/// Up to spec.count boards around target_W (where both cameras look): offsets of ±0.18 m
/// across the view, ±0.1 m up and down, ±0.25 m in depth, tilted up to max_tilt_rad about both
/// in-plane axes, rolled anywhere; kept when both cameras see the whole board (20,000 tries
/// at most, so fewer may come back). Deterministic in spec.seed.
std::vector<Chessboard> calibration_boards(const core::StereoRig& rig, const core::Vec3& target_W,
                                           const CalibrationBoardSpec& spec);

struct RenderedBoards {
  std::vector<core::Plane<std::uint8_t>> left, right;  // one pair per board, in order
};

/// Each board alone (SceneLayers::chessboard_only) through both cameras of `rig` with the
/// renderer's params (its sensor model included; board k is sensor frame k).
RenderedBoards render_boards(const world::WorldParams& world, const core::StereoRig& rig,
                             const RenderParams& params, const std::vector<Chessboard>& boards);

}  // namespace trackgrasp::render
