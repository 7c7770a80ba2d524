// Procedural textures (textures.hpp).
#include "textures.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "trackgrasp/core/mix64.hpp"

namespace trackgrasp::render::detail {
namespace {

using core::mix64;

// A lattice value in [0, 1) for (seed, octave, i, j).
double lattice(std::uint32_t seed, int octave, int i, int j) {
  const std::uint64_t h =
      mix64((static_cast<std::uint64_t>(seed) << 32) ^
            mix64(static_cast<std::uint64_t>(octave) * 0x9E3779B97F4A7C15ULL ^
                  (static_cast<std::uint64_t>(i) << 20) ^ static_cast<std::uint64_t>(j)));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// The lattice values of one octave: cells x cells of them, wrapping (a periodic tile), made
// once per texture instead of four times per texel and octave.
class Lattice {
 public:
  Lattice(std::uint32_t seed, int octave, int cells)
      : cells_(cells), values_(static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells)) {
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) values_[index(i, j)] = lattice(seed, octave, i, j);
  }
  int cells() const { return cells_; }
  double at(int i, int j) const { return values_[index(wrap(i), wrap(j))]; }

 private:
  // i mod cells in [0, cells): a mask when cells is a power of two (two's complement).
  int wrap(int i) const { return mask_ >= 0 ? i & mask_ : ((i % cells_) + cells_) % cells_; }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(cells_) +
           static_cast<std::size_t>(i);
  }
  int cells_;
  int mask_ = (cells_ & (cells_ - 1)) == 0 ? cells_ - 1 : -1;  // −1: not a power of two
  std::vector<double> values_;
};

// Periodic value noise with the grid's cells across the tile, smoothstep-interpolated.
double value_noise(const Lattice& grid, double x, double y) {
  const int cells = grid.cells();
  const double fx = x * cells, fy = y * cells;
  const int i0 = static_cast<int>(std::floor(fx)), j0 = static_cast<int>(std::floor(fy));
  const double tx = fx - i0, ty = fy - j0;
  const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
  const double a = grid.at(i0, j0), b = grid.at(i0 + 1, j0);
  const double c = grid.at(i0, j0 + 1), d = grid.at(i0 + 1, j0 + 1);
  return (a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy;
}

// Fractal value noise: `octaves` octaves from base_cells cells, each twice the cells of the
// one before at 0.6 of its weight.
class Fractal {
 public:
  Fractal(std::uint32_t seed, int base_cells, int octaves) {
    octaves_.reserve(static_cast<std::size_t>(octaves));
    for (int o = 0, cells = base_cells; o < octaves; ++o, cells *= 2)
      octaves_.emplace_back(seed, o, cells);
  }
  double at(double x, double y) const {
    double sum = 0.0, norm = 0.0, w = 1.0;
    for (const Lattice& octave : octaves_) {
      sum += w * value_noise(octave, x, y);
      norm += w;
      w *= 0.6;
    }
    return sum / norm;  // in [0, 1], mean 0.5
  }

 private:
  std::vector<Lattice> octaves_;
};

std::uint8_t to_u8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0), 0L, 255L));
}

}  // namespace

GreyTexture table_texture(std::uint32_t seed, int size) {
  GreyTexture t{size, std::vector<std::uint8_t>(static_cast<std::size_t>(size) * size)};
  constexpr int kPlanks = 6;
  std::vector<Lattice> grain_lattice;  // one per plank: the grain's noise, 8 cells
  for (int plank = 0; plank < kPlanks; ++plank) grain_lattice.emplace_back(seed, 50 + plank, 8);
  const Fractal blotches(seed, 4, 5);
  for (int y = 0; y < size; ++y) {
    const double v = (y + 0.5) / size;
    const int plank = static_cast<int>(v * kPlanks);
    const double plank_shade = 0.85 + 0.3 * lattice(seed, 99, plank, 0);
    const double in_plank = v * kPlanks - plank;  // 0..1 across the plank
    const double seam = (in_plank < 0.04 || in_plank > 0.96) ? 0.55 : 1.0;
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size;
      // Grain: noise stretched along the plank (u) plus fractal blotches.
      const double grain = value_noise(grain_lattice[static_cast<std::size_t>(plank)], u, v * 6.0);
      const double n = blotches.at(u, v);
      t.texels[static_cast<std::size_t>(y) * size + x] =
          to_u8(std::min(1.0, (0.35 + 0.55 * n + 0.25 * grain) * plank_shade * seam * 0.85));
    }
  }
  return t;
}

GreyTexture train_texture(std::uint32_t seed, int size) {
  GreyTexture t{size, std::vector<std::uint8_t>(static_cast<std::size_t>(size) * size)};
  constexpr int kPanels = 4;
  const Fractal fine(seed, 8, 4);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const double pu = u * kPanels - std::floor(u * kPanels);
      const double pv = v * kPanels - std::floor(v * kPanels);
      const bool seam = pu < 0.06 || pv < 0.06;
      // Rivets: a dot near each panel corner.
      const double du = std::min(std::abs(pu - 0.16), std::abs(pu - 0.84));
      const double dv = std::min(std::abs(pv - 0.16), std::abs(pv - 0.84));
      const bool rivet = du * du + dv * dv < 0.004;
      const double n = fine.at(u, v);
      double g = 0.6 + 0.5 * n;
      if (seam) g *= 0.45;
      if (rivet) g = 1.0;
      t.texels[static_cast<std::size_t>(y) * size + x] = to_u8(std::min(1.0, g));
    }
  }
  return t;
}

}  // namespace trackgrasp::render::detail
