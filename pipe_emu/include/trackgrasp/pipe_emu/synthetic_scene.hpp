#pragma once
// The built-in synthetic scene: a textured block moving over a textured background.
//
// It lets `trackgrasp pipe` run with no input file and gives the tests a scene whose truth is
// known. Both textures are bilinear value noise (a lattice of hashed grey levels), so spatial
// gradients exist everywhere and the block's texture moves with sub-pixel precision.
//
// Motion: the block's top-left corner is p(n) = p0 + v · max(0, n − motion_start), reflected
// at the image borders (minus a margin) so the block bounces and stays in view. Frames up to
// and including `motion_start` are therefore identical; frame motion_start + 1 is the first
// that differs. Pixel centres are at integer coordinates (pixel (x, y) covers x ± 0.5).
#include <cstdint>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::pipe_emu {

struct SyntheticSceneParams {
  int width = 256;
  int height = 256;
  std::uint32_t seed = 1;     // textures (background and block differ by seed)
  double block_x0_px = 60.0;  // top-left corner at motion_start
  double block_y0_px = 90.0;
  int block_width_px = 48;
  int block_height_px = 32;
  double vx_px_per_cycle = 2.0;  // velocity in pixels per 1/60 s cycle
  double vy_px_per_cycle = 1.0;
  core::Cycles motion_start = 0;
  int margin_px = 2;           // the block bounces this far from the border
  int background_cell_px = 5;  // texture lattice spacing
  int block_cell_px = 3;
};

/// Camera `camera` of the built-in default scene for a width x height image: different
/// textures and velocities per camera, sizes scaled with the image.
SyntheticSceneParams default_synthetic_scene(int width, int height, int camera);

class SyntheticScene {
 public:
  explicit SyntheticScene(const SyntheticSceneParams& params);  // renders the background once
  const SyntheticSceneParams& params() const { return params_; }
  /// Draws the frame captured at `cycle` into `out` (width x height).
  void render(core::Cycles cycle, core::ImageView<std::uint8_t> out) const;
  /// Top-left corner of the block at a (possibly fractional) cycle.
  void block_corner(double cycle, double& x_px, double& y_px) const;
  /// Centre of the block at a (possibly fractional) cycle.
  void block_centre(double cycle, double& x_px, double& y_px) const;

 private:
  SyntheticSceneParams params_;
  core::Plane<std::uint8_t> background_;
};

}  // namespace trackgrasp::pipe_emu
