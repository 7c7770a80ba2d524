#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::pipe_emu {
namespace {

// A well-mixed 32-bit hash of a lattice point (a splitmix64 finaliser).
std::uint32_t hash3(std::uint32_t seed, std::int64_t i, std::int64_t j) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 40) ^
                    (static_cast<std::uint64_t>(i) << 20) ^ static_cast<std::uint64_t>(j) ^
                    0x9E3779B97F4A7C15ull;
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<std::uint32_t>(z ^ (z >> 31));
}

// Bilinear value noise in [lo, hi] at (u, v), lattice spacing `cell`.
double value_noise(std::uint32_t seed, double u, double v, int cell, double lo, double hi) {
  const double fu = u / cell, fv = v / cell;
  const double iu = std::floor(fu), iv = std::floor(fv);
  const double a = fu - iu, b = fv - iv;
  const auto g = [&](std::int64_t i, std::int64_t j) {
    return lo + (hi - lo) * static_cast<double>(hash3(seed, i, j) & 0xFFFF) / 65535.0;
  };
  const auto i0 = static_cast<std::int64_t>(iu), j0 = static_cast<std::int64_t>(iv);
  return (1 - a) * (1 - b) * g(i0, j0) + a * (1 - b) * g(i0 + 1, j0) + (1 - a) * b * g(i0, j0 + 1) +
         a * b * g(i0 + 1, j0 + 1);
}

// Reflects x into [lo, hi] (a triangle wave): the block bounces off the borders.
double reflect(double x, double lo, double hi) {
  const double span = hi - lo;
  if (span <= 0) return lo;
  double t = std::fmod(x - lo, 2 * span);
  if (t < 0) t += 2 * span;
  return lo + (t <= span ? t : 2 * span - t);
}

std::uint8_t to_u8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

SyntheticSceneParams default_synthetic_scene(int width, int height, int camera) {
  SyntheticSceneParams p;
  p.width = width;
  p.height = height;
  p.seed = 1 + 7919u * static_cast<std::uint32_t>(camera);
  const double sx = width / 256.0, sy = height / 256.0;
  p.block_width_px = std::max(4, static_cast<int>(std::lround(48 * sx)));
  p.block_height_px = std::max(4, static_cast<int>(std::lround(32 * sy)));
  p.block_x0_px = (camera % 2 == 0 ? 60.0 : 150.0) * sx;
  p.block_y0_px = (camera % 2 == 0 ? 90.0 : 120.0) * sy;
  // About the paper's train: 10-30 cm/s seen at roughly 1 px/mm is 2-5 px per cycle.
  p.vx_px_per_cycle = (camera % 2 == 0 ? 2.5 : -2.0) * sx;
  p.vy_px_per_cycle = (camera % 2 == 0 ? 1.0 : 1.5) * sy;
  return p;
}

SyntheticScene::SyntheticScene(const SyntheticSceneParams& params)
    : params_(params), background_(params.width, params.height) {
  if (params.width < 1 || params.height < 1)
    throw core::Error("synthetic scene", "size", "expected ≥ 1x1");
  if (params.block_width_px < 1 || params.block_height_px < 1)
    throw core::Error("synthetic scene", "block size", "expected ≥ 1 px");
  for (int y = 0; y < params.height; ++y)
    for (int x = 0; x < params.width; ++x)
      background_.row(y)[x] =
          to_u8(value_noise(params.seed, x, y, params.background_cell_px, 40, 200));
}

void SyntheticScene::block_corner(double cycle, double& x_px, double& y_px) const {
  const double t = std::max(0.0, cycle - static_cast<double>(params_.motion_start));
  const double m = params_.margin_px;
  x_px = reflect(params_.block_x0_px + params_.vx_px_per_cycle * t, m,
                 params_.width - m - params_.block_width_px);
  y_px = reflect(params_.block_y0_px + params_.vy_px_per_cycle * t, m,
                 params_.height - m - params_.block_height_px);
}

void SyntheticScene::block_centre(double cycle, double& x_px, double& y_px) const {
  block_corner(cycle, x_px, y_px);
  // The block covers pixel centres in [x0, x0 + w): its centre is x0 + (w − 1) / 2 in
  // pixel-centre coordinates when x0 is whole.
  x_px += 0.5 * (params_.block_width_px - 1);
  y_px += 0.5 * (params_.block_height_px - 1);
}

void SyntheticScene::render(core::Cycles cycle, core::ImageView<std::uint8_t> out) const {
  core::copy_pixels(background_.cview(), out);
  double bx, by;
  block_corner(static_cast<double>(cycle), bx, by);
  const int x_begin = std::max(0, static_cast<int>(std::ceil(bx)));
  const int y_begin = std::max(0, static_cast<int>(std::ceil(by)));
  const int x_end =
      std::min(params_.width, static_cast<int>(std::ceil(bx + params_.block_width_px)));
  const int y_end =
      std::min(params_.height, static_cast<int>(std::ceil(by + params_.block_height_px)));
  const std::uint32_t block_seed = params_.seed ^ 0xB10C5EEDu;
  for (int y = y_begin; y < y_end; ++y)
    for (int x = x_begin; x < x_end; ++x)
      out.row(y)[x] = to_u8(value_noise(block_seed, x - bx, y - by, params_.block_cell_px, 0, 255));
}

}  // namespace trackgrasp::pipe_emu
