#include "trackgrasp/pipe_emu/histogram.hpp"

namespace trackgrasp::pipe_emu {
namespace {
struct Moments {
  std::int64_t n = 0;
  double sum = 0.0;
};
// Stage 12: the host reads the bins out and takes their mean; bin 0 (still pixels) is skipped.
Moments moments(const std::vector<std::uint32_t>& bins) {
  Moments m;
  for (std::size_t b = 1; b < bins.size(); ++b) {
    m.n += bins[b];
    m.sum += static_cast<double>(b) * static_cast<double>(bins[b]);
  }
  return m;
}
}  // namespace

Centroid centroid_from_histograms(const Histograms& h) {
  const Moments mx = moments(h.x);
  const Moments my = moments(h.y);
  Centroid c;
  c.count = mx.n;
  if (mx.n == 0 || my.n == 0) return c;  // "no measurement": nothing moved off bin 0
  c.valid = true;
  c.cx_px = mx.sum / static_cast<double>(mx.n);
  c.cy_px = my.sum / static_cast<double>(my.n);
  return c;
}

}  // namespace trackgrasp::pipe_emu
