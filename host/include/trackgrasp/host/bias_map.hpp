#pragma once
// The rendered point's systematic error per place of the table: the host's bias calibration
// (HostParams::bias_synthesis, docs/render_vision.md) fills it from a
// synthetic lap, and each real measurement is corrected by the mean error around where the
// train is predicted. The error repeats lap after lap where the train passes (its shadow, the
// table it uncovers, the cameras' view of it), so a map of place, not time, is what holds it.
//
//     BiasMap map(table, 0.02);                              // host::TablePlane
//     map.add(put_W, measured_W - put_W);                   // the calibration, per sample
//     if (const auto b = map.at(prior_W)) m_W -= *b;         // each real measurement
//
// A square grid over the table, cells of `cell_m`; at() averages the 3 x 3 cells around a
// point (±1.5 cells), weighted by their sample counts, so a cell the lap crossed at a corner
// still has a value and one synthetic sample's noise is spread over its neighbours'.
// Fixed memory, sized at construction: add() and at() allocate nothing.
#include <cstdint>
#include <optional>
#include <vector>

#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::host {

/// The table as the host knows it (DESIGN §10: the table plane): its top's centre (W) and its
/// extent along x and y (m).
struct TablePlane {
  core::Vec3 centre_W = core::Vec3(0.9, 0.0, 0.0);
  double size_x_m = 1.3, size_y_m = 1.6;
};


class BiasMap {
 public:
  /// Samples fewer than this around a point: no value there.
  static constexpr int kMinSamples = 3;

  BiasMap(const TablePlane& table, double cell_m);
  /// One sample: the error `bias_W` of a point measured for a train at `p_W` (its x, y place
  /// the cell; off the table: ignored).
  void add(const core::Vec3& p_W, const core::Vec3& bias_W);
  /// The mean error around `p_W`, or nullopt where fewer than kMinSamples were added.
  std::optional<core::Vec3> at(const core::Vec3& p_W) const;
  std::uint64_t samples() const { return samples_; }

 private:
  /// The cell of p_W's x, y; false off the table.
  bool cell_of(const core::Vec3& p_W, int& ix, int& iy) const;

  double x0_m_, y0_m_, cell_m_;
  int nx_, ny_;
  std::vector<core::Vec3> sum_;
  std::vector<int> n_;
  std::uint64_t samples_ = 0;
};

}  // namespace trackgrasp::host
