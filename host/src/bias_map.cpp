// The rendered point's error per place (bias_map.hpp).
#include "trackgrasp/host/bias_map.hpp"

#include <algorithm>
#include <cmath>

namespace trackgrasp::host {

BiasMap::BiasMap(const TablePlane& table, double cell_m)
    : x0_m_(table.centre_W.x() - 0.5 * table.size_x_m),
      y0_m_(table.centre_W.y() - 0.5 * table.size_y_m),
      cell_m_(cell_m),
      nx_(std::max(1, static_cast<int>(std::ceil(table.size_x_m / cell_m)))),
      ny_(std::max(1, static_cast<int>(std::ceil(table.size_y_m / cell_m)))),
      sum_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), core::Vec3::Zero()),
      n_(sum_.size(), 0) {}

bool BiasMap::cell_of(const core::Vec3& p_W, int& ix, int& iy) const {
  const double fx = std::floor((p_W.x() - x0_m_) / cell_m_);
  const double fy = std::floor((p_W.y() - y0_m_) / cell_m_);
  if (!(fx >= 0.0 && fx < nx_ && fy >= 0.0 && fy < ny_)) return false;  // NaN: off as well
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

void BiasMap::add(const core::Vec3& p_W, const core::Vec3& bias_W) {
  int ix = 0, iy = 0;
  if (!bias_W.allFinite() || !cell_of(p_W, ix, iy)) return;
  const std::size_t i =
      static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix);
  sum_[i] += bias_W;
  ++n_[i];
  ++samples_;
}

std::optional<core::Vec3> BiasMap::at(const core::Vec3& p_W) const {
  int ix = 0, iy = 0;
  if (!cell_of(p_W, ix, iy)) return std::nullopt;
  core::Vec3 sum = core::Vec3::Zero();
  int n = 0;
  for (int y = std::max(0, iy - 1); y <= std::min(ny_ - 1, iy + 1); ++y)
    for (int x = std::max(0, ix - 1); x <= std::min(nx_ - 1, ix + 1); ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
      sum += sum_[i];
      n += n_[i];
    }
  if (n < kMinSamples) return std::nullopt;
  return core::Vec3(sum / n);
}

}  // namespace trackgrasp::host
