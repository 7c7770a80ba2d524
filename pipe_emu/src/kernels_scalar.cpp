// Scalar reference kernels: the definition of every PIPE stage (see kernels.hpp).
// Written for clarity, pixel by pixel, straight from the formulas; the SIMD and fused
// schedules are tested against these.
#include <algorithm>
#include <cstdlib>

#include "trackgrasp/pipe_emu/kernels.hpp"

namespace trackgrasp::pipe_emu {

KernelScratch::KernelScratch(int max_width)
    : max_width_(max_width), rows_(max_width + 2 * kPad, kRows) {}

NormalFlowLut::NormalFlowLut(int gain, int it_floor)
    : gain_(gain), table_(new std::uint8_t[65536]) {
  // Sec. IV (the paper's two-input LUT): address = It·256 + D, content = normal flow K·It/D.
  for (int it = 0; it < 256; ++it)
    for (int d = 0; d < 256; ++d) table_[it * 256 + d] = normal_flow_value(gain, it, d, it_floor);
}

namespace scalar {
namespace {

// A pixel of `in` at (x, y), where coordinates outside the image follow `border`.
int sample(ConstImageView<std::uint8_t> in, int x, int y, Border border) {
  if (x < 0 || x >= in.width || y < 0 || y >= in.height) {
    if (border == Border::kZero) return 0;
    x = std::clamp(x, 0, in.width - 1);
    y = std::clamp(y, 0, in.height - 1);
  }
  return in.row(y)[x];
}

// Outside the image every mask pixel is clear (DESIGN §4, stage 9).
bool set_at(ConstImageView<std::uint8_t> m, int x, int y) {
  if (x < 0 || x >= m.width || y < 0 || y >= m.height) return false;
  return m.row(y)[x] != 0;
}

template <typename T>
void histogram_impl(ConstImageView<T> img, std::span<std::uint32_t> bins, int bin_bits) {
  std::fill(bins.begin(), bins.end(), 0u);
  for (int y = 0; y < img.height; ++y) {
    const T* row = img.row(y);
    for (int x = 0; x < img.width; ++x)
      if (row[x] < bins.size()) ++bins[row[x]];
  }
  if (bin_bits < 32) {
    const std::uint32_t mask = (1u << bin_bits) - 1u;  // the hardware's bins wrap
    for (auto& b : bins) b &= mask;
  }
}

}  // namespace

void digitize(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out) {
  core::copy_pixels(in, out);
}

void smooth(ConstImageView<std::uint8_t> in, ImageView<std::uint8_t> out, SmoothKernel kernel,
            Border border, KernelScratch& /*scratch*/) {
  static constexpr int kB3[3] = {1, 2, 1};
  static constexpr int kB5[5] = {1, 4, 6, 4, 1};
  const bool five = kernel == SmoothKernel::kBinomial5x5;
  const int r = five ? 2 : 1;
  const int* b = five ? kB5 : kB3;
  const int shift = five ? 8 : 4;  // the weights sum to 256 or 16
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      int sum = 0;
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) sum += b[i + r] * b[j + r] * sample(in, x + i, y + j, border);
      out.row(y)[x] = static_cast<std::uint8_t>((sum + (1 << (shift - 1))) >> shift);
    }
  }
}

void temporal(ConstImageView<std::uint8_t> a, ConstImageView<std::uint8_t> b,
              ImageView<std::uint8_t> out) {
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      out.row(y)[x] = static_cast<std::uint8_t>(std::abs(a.row(y)[x] - b.row(y)[x]));
}

void gradients(ConstImageView<std::uint8_t> in, ImageView<std::int16_t> ix,
               ImageView<std::int16_t> iy, int shift, Border border, KernelScratch& /*scratch*/) {
  static constexpr int kS[3] = {1, 2, 1};
  auto reduce = [shift](int g) {
    const int mag = std::min(255, std::abs(g) >> shift);
    return static_cast<std::int16_t>(g < 0 ? -mag : mag);
  };
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      int gx = 0, gy = 0;
      for (int j = -1; j <= 1; ++j) {
        gx += kS[j + 1] * (sample(in, x + 1, y + j, border) - sample(in, x - 1, y + j, border));
        gy += kS[j + 1] * (sample(in, x + j, y + 1, border) - sample(in, x + j, y - 1, border));
      }
      ix.row(y)[x] = reduce(gx);
      iy.row(y)[x] = reduce(gy);
    }
  }
}

void denominator(ConstImageView<std::int16_t> ix, ConstImageView<std::int16_t> iy,
                 ImageView<std::uint8_t> d) {
  for (int y = 0; y < ix.height; ++y)
    for (int x = 0; x < ix.width; ++x)
      d.row(y)[x] = static_cast<std::uint8_t>(
          std::min(255, std::abs(int{ix.row(y)[x]}) + std::abs(int{iy.row(y)[x]})));
}

void lut(ConstImageView<std::uint8_t> it, ConstImageView<std::uint8_t> d,
         const NormalFlowLut& table, ImageView<std::uint8_t> v) {
  for (int y = 0; y < it.height; ++y)
    for (int x = 0; x < it.width; ++x) v.row(y)[x] = table(it.row(y)[x], d.row(y)[x]);
}

void threshold(ConstImageView<std::uint8_t> v, int t, ImageView<std::uint8_t> m) {
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) m.row(y)[x] = v.row(y)[x] >= t ? 255 : 0;
}

void isolated(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> out,
              KernelScratch& /*scratch*/) {
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      bool neighbour = false;
      for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i)
          if ((i != 0 || j != 0) && set_at(m, x + i, y + j)) neighbour = true;
      out.row(y)[x] = (set_at(m, x, y) && neighbour) ? 255 : 0;
    }
  }
}

void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint8_t> xo,
              ImageView<std::uint8_t> yo) {
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      xo.row(y)[x] = static_cast<std::uint8_t>(m.row(y)[x] & x);
      yo.row(y)[x] = static_cast<std::uint8_t>(m.row(y)[x] & y);
    }
  }
}

void ramp_and(ConstImageView<std::uint8_t> m, ImageView<std::uint16_t> xo,
              ImageView<std::uint16_t> yo) {
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const unsigned wide = m.row(y)[x] * 0x0101u;
      xo.row(y)[x] = static_cast<std::uint16_t>(wide & static_cast<unsigned>(x));
      yo.row(y)[x] = static_cast<std::uint16_t>(wide & static_cast<unsigned>(y));
    }
  }
}

void histogram(ConstImageView<std::uint8_t> img, std::span<std::uint32_t> bins, int bin_bits) {
  histogram_impl(img, bins, bin_bits);
}
void histogram(ConstImageView<std::uint16_t> img, std::span<std::uint32_t> bins, int bin_bits) {
  histogram_impl(img, bins, bin_bits);
}

}  // namespace scalar
}  // namespace trackgrasp::pipe_emu
