#pragma once
// Stage 11's output and stage 12's host computation: histograms → centroid.
#include <cstdint>
#include <vector>

#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

/// One camera's pair of histograms: `x[b]` counts pixels of the X ramp-AND image with value b,
/// `y[b]` likewise for Y. Bin 0 holds every still pixel (and moving pixels of column / row 0).
struct Histograms {
  Histograms() = default;
  Histograms(const PipeParams& params, int width, int height)
      : x(static_cast<std::size_t>(params.bins_x(width)), 0u),
        y(static_cast<std::size_t>(params.bins_y(height)), 0u) {}
  std::vector<std::uint32_t> x;
  std::vector<std::uint32_t> y;
};

/// The centroid of the moving pixels (stage 12, Sec. IV of the paper).
/// `count` is Σ x[b] for b ≥ 1 (bin 0 is ignored, DESIGN §4 (i)); `valid` is false — "no
/// measurement" — when either histogram has nothing outside bin 0. Coordinates are in pixels
/// with the centre of the first column / row at 0 (OpenCV's convention).
struct Centroid {
  bool valid = false;
  std::int64_t count = 0;
  double cx_px = 0.0;
  double cy_px = 0.0;
};

Centroid centroid_from_histograms(const Histograms& h);

}  // namespace trackgrasp::pipe_emu
