// Track: any planar path by its curvature along arc length (world.hpp; DESIGN §11).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/world/world.hpp"

namespace trackgrasp::world {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCloseM = 1e-3;                 // a closed track's end meets its start
constexpr double kCloseRad = 0.1 * kPi / 180.0;  // ... and its heading
constexpr double kPanelM = 0.02;                 // clothoid quadrature panel
constexpr int kRandomSamples = 2048;             // pieces of a random track
constexpr int kRandomTries = 1000;

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw core::Error("world.track", field, expected);
}

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// ∫_0^u (cos θ, sin θ) dv with θ(v) = th0 + k0 v + ½ dk v²: closed form for a straight or
/// an arc, else 8-point Gauss–Legendre on panels of kPanelM.
void integrate_piece(double th0, double k0, double dk, double u, double& dx, double& dy) {
  if (dk == 0.0 && std::abs(k0) < 1e-12) {
    dx = u * std::cos(th0);
    dy = u * std::sin(th0);
    return;
  }
  if (dk == 0.0) {
    dx = (std::sin(th0 + k0 * u) - std::sin(th0)) / k0;
    dy = -(std::cos(th0 + k0 * u) - std::cos(th0)) / k0;
    return;
  }
  static constexpr std::array<double, 8> kX = {
      -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
      0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static constexpr std::array<double, 8> kW = {
      0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
      0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const int panels = std::max(1, static_cast<int>(std::ceil(u / kPanelM)));
  const double h = u / panels;
  dx = dy = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * h;
    for (std::size_t i = 0; i < kX.size(); ++i) {
      const double v = mid + 0.5 * h * kX[i];
      const double th = th0 + k0 * v + 0.5 * dk * v * v;
      dx += 0.5 * h * kW[i] * std::cos(th);
      dy += 0.5 * h * kW[i] * std::sin(th);
    }
  }
}

}  // namespace

Track::Track(const TrackParams& params) : params_(params) {
  require(params.centre_W.allFinite(), "centre_W", "a finite position");
  require(std::isfinite(params.yaw_rad), "yaw_rad", "a finite angle");
  require(std::isfinite(params.long_axis_yaw0_rad), "long_axis_yaw0_rad", "a finite angle");
  const double yaw = params.long_axis_yaw0_rad + params.yaw_rad;
  cos_yaw_ = std::cos(yaw);
  sin_yaw_ = std::sin(yaw);
  z_m_ = params.centre_W.z();
  switch (params.kind) {
    case TrackKind::kStadium:
      require(std::isfinite(params.radius_m) && params.radius_m > 0.0, "radius_m",
              "a positive finite radius");
      require(std::isfinite(params.straight_m) && params.straight_m >= 0.0, "straight_m",
              "a finite length >= 0");
      length_m_ = 2.0 * params.straight_m + 2.0 * kPi * params.radius_m;
      break;
    case TrackKind::kSegments:
      build_segments();
      break;
    case TrackKind::kRandom:
      build_random();
      break;
  }
}

void Track::build_segments() {
  const TrackParams& p = params_;
  require(p.start_W.allFinite(), "start_W", "a finite position");
  require(std::isfinite(p.start_heading_rad), "start_heading_rad", "a finite angle");
  require(!p.segments.empty(), "segments", "at least one segment");
  z_m_ = p.start_W.z();
  closed_ = p.closed;
  double x = p.start_W.x(), y = p.start_W.y(), th = p.start_heading_rad, s = 0.0;
  for (std::size_t i = 0; i < p.segments.size(); ++i) {
    const TrackSegment& g = p.segments[i];
    const std::string key = "segments[" + std::to_string(i) + "]";
    require(std::isfinite(g.length_m) && g.length_m > 0.0 && g.length_m <= 100.0, key + ".length_m",
            "a length in (0, 100] m");
    const double k1 = g.curvature_end_1pm.value_or(g.curvature_1pm);
    require(std::isfinite(g.curvature_1pm) && std::abs(g.curvature_1pm) <= 1000.0 &&
                std::isfinite(k1) && std::abs(k1) <= 1000.0,
            key + ".curvature_1pm", "a curvature within ±1000 1/m");
    const Piece piece{
        s, g.length_m, x, y, th, g.curvature_1pm, (k1 - g.curvature_1pm) / g.length_m};
    pieces_.push_back(piece);
    double dx = 0.0, dy = 0.0;
    integrate_piece(th, piece.k0, piece.dk, piece.len, dx, dy);
    x += dx;
    y += dy;
    th += piece.k0 * piece.len + 0.5 * piece.dk * piece.len * piece.len;
    s += piece.len;
  }
  length_m_ = s;
  if (!closed_) return;
  const double miss_m = std::hypot(x - p.start_W.x(), y - p.start_W.y());
  const double miss_rad = std::abs(wrap_angle(th - p.start_heading_rad));
  if (miss_m > kCloseM || miss_rad > kCloseRad)
    throw core::Error("world.track", "segments",
                      "a closed track whose end meets its start within 1 mm and 0.1° (it misses "
                      "by " +
                          std::to_string(1e3 * miss_m) + " mm and " +
                          std::to_string(miss_rad * 180.0 / kPi) + "°; or closed: false)");
}

double Track::wrap(double s_m) const {
  if (!std::isfinite(s_m)) throw core::Error("world.track", "s_m", "a finite arc length");
  if (!closed_) return std::clamp(s_m, 0.0, length_m_);
  double s = std::fmod(s_m, length_m_);
  if (s < 0.0) s += length_m_;
  // fmod of a tiny negative number plus the length can round up to the length itself.
  if (s >= length_m_) s = 0.0;
  return s;
}

TrackPoint Track::at(double s_m) const {
  const double s = wrap(s_m);
  return params_.kind == TrackKind::kStadium ? stadium_at(s) : piece_at(s);
}

TrackPoint Track::piece_at(double s) const {
  // The last piece whose start is at or before s.
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                                   [](double v, const Piece& p) { return v < p.s0; });
  const Piece& p = *(it == pieces_.begin() ? it : it - 1);
  const double u = std::clamp(s - p.s0, 0.0, p.len);
  double dx = 0.0, dy = 0.0;
  integrate_piece(p.th0, p.k0, p.dk, u, dx, dy);
  TrackPoint tp;
  tp.p_W = Vec3(p.x0 + dx, p.y0 + dy, z_m_);
  tp.heading_rad = wrap_angle(p.th0 + p.k0 * u + 0.5 * p.dk * u * u);
  tp.curvature_1pm = p.k0 + p.dk * u;
  return tp;
}

TrackPoint Track::stadium_at(double s) const {
  const double half = 0.5 * params_.straight_m;
  const double r = params_.radius_m;
  const double straight = params_.straight_m;
  const double bend = kPi * r;

  // Position (x, y) and heading in K; the four pieces in the order s meets them.
  double x = 0.0, y = 0.0, heading_K = 0.0, curvature = 0.0;
  if (s < straight) {  // first straight, y_K = −r, heading +x_K
    x = -half + s;
    y = -r;
    heading_K = 0.0;
  } else if (s < straight + bend) {  // bend about (+half, 0), from −y_K round to +y_K
    const double phi = (s - straight) / r;
    x = half + r * std::sin(phi);
    y = -r * std::cos(phi);
    heading_K = phi;
    curvature = 1.0 / r;
  } else if (s < 2.0 * straight + bend) {  // second straight, y_K = +r, heading −x_K
    x = half - (s - straight - bend);
    y = r;
    heading_K = kPi;
  } else {  // bend about (−half, 0), from +y_K round to −y_K
    const double phi = (s - 2.0 * straight - bend) / r;
    x = -half - r * std::sin(phi);
    y = r * std::cos(phi);
    heading_K = kPi + phi;
    curvature = 1.0 / r;
  }

  TrackPoint tp;
  tp.p_W = params_.centre_W + Vec3(cos_yaw_ * x - sin_yaw_ * y, sin_yaw_ * x + cos_yaw_ * y, 0.0);
  const double heading_W = heading_K + params_.long_axis_yaw0_rad + params_.yaw_rad;
  tp.heading_rad = std::atan2(std::sin(heading_W), std::cos(heading_W));
  tp.curvature_1pm = curvature;
  return tp;
}

namespace {

/// A drawn closed curve: an ellipse (semi-axes a across, b along) times 1 + Σ harmonics.
struct RandomCurve {
  double a = 0.2, b = 0.3;
  std::array<double, 3> cos_k{}, sin_k{};  // harmonics 2, 3, 4 of the radius factor
  /// Point and its first two derivatives in the curve's own frame at parameter φ.
  void eval(double phi, double& x, double& y, double& dx, double& dy, double& ddx,
            double& ddy) const {
    double f = 1.0, df = 0.0, ddf = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const double k = static_cast<double>(i + 2);
      const double c = std::cos(k * phi), s = std::sin(k * phi);
      f += cos_k[i] * c + sin_k[i] * s;
      df += k * (-cos_k[i] * s + sin_k[i] * c);
      ddf += -k * k * (cos_k[i] * c + sin_k[i] * s);
    }
    const double ex = a * std::cos(phi), ey = b * std::sin(phi);
    const double dex = -a * std::sin(phi), dey = b * std::cos(phi);
    x = f * ex;
    y = f * ey;
    dx = df * ex + f * dex;
    dy = df * ey + f * dey;
    ddx = ddf * ex + 2.0 * df * dex - f * ex;
    ddy = ddf * ey + 2.0 * df * dey - f * ey;
  }
};

/// Dense samples of the curve over φ ∈ [0, 2π): arc length, point, heading, curvature.
struct CurveSamples {
  std::vector<double> s, x, y, th, k;
};

CurveSamples sample_curve(const RandomCurve& c, int n) {
  CurveSamples out;
  double s = 0.0, prev_x = 0.0, prev_y = 0.0, th_unwrapped = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    double x, y, dx, dy, ddx, ddy;
    c.eval(phi, x, y, dx, dy, ddx, ddy);
    if (i > 0) s += std::hypot(x - prev_x, y - prev_y);
    const double th = std::atan2(dy, dx);
    th_unwrapped = i == 0 ? th : th_unwrapped + wrap_angle(th - out.th.back());
    out.s.push_back(s);
    out.x.push_back(x);
    out.y.push_back(y);
    out.th.push_back(th_unwrapped);
    out.k.push_back((dx * ddy - dy * ddx) / std::pow(dx * dx + dy * dy, 1.5));
    prev_x = x;
    prev_y = y;
  }
  return out;
}

}  // namespace

void Track::build_random() {
  const RandomTrackParams& r = params_.random;
  require(r.length_m >= 0.5 && r.length_m <= 3.0, "random.length_m", "a length in [0.5, 3] m");
  require(r.max_curvature_1pm >= 2.0 && r.max_curvature_1pm <= 50.0, "random.max_curvature_1pm",
          "a curvature in [2, 50] 1/m");
  // No closed curve of length L bends less than a circle's 2π / L.
  require(2.0 * kPi / r.length_m <= r.max_curvature_1pm, "random.max_curvature_1pm",
          "at least 2π / length_m (a circle's curvature)");
  std::mt19937_64 rng(r.seed);
  std::uniform_real_distribution<double> aspect(1.2, 1.8), harmonic(-0.06, 0.06);
  constexpr int kDense = 8 * kRandomSamples;
  for (int attempt = 0; attempt < kRandomTries; ++attempt) {
    RandomCurve c;
    c.a = 1.0;
    c.b = aspect(rng);
    for (std::size_t i = 0; i < 3; ++i) {
      c.cos_k[i] = harmonic(rng);
      c.sin_k[i] = harmonic(rng);
    }
    CurveSamples d = sample_curve(c, kDense);
    const double scale = r.length_m / d.s.back();  // to the asked length
    const double k_max = *std::max_element(
        d.k.begin(), d.k.end(), [](double u, double v) { return std::abs(u) < std::abs(v); });
    const double k_min = *std::min_element(d.k.begin(), d.k.end());
    if (std::abs(k_max) / scale > r.max_curvature_1pm || k_min <= 0.0) continue;  // convex only
    // Resampled evenly in arc length: piece i from sample i to i + 1, curvature linear.
    pieces_.clear();
    const double step = d.s.back() / kRandomSamples;
    std::size_t j = 0;
    for (int i = 0; i < kRandomSamples; ++i) {
      const double si = i * step;
      while (j + 1 < d.s.size() && d.s[j + 1] <= si) ++j;
      const double t = (si - d.s[j]) / (d.s[j + 1] - d.s[j]);
      const auto lerp = [&](const std::vector<double>& v) { return v[j] + t * (v[j + 1] - v[j]); };
      // The curve's frame in W: x along the line from axis 1 (W x) turned by yaw_rad — the
      // ellipse's long axis (its y) then lies ⟂ that line, as the stadium's does.
      const double cx = scale * lerp(d.x), cy = scale * lerp(d.y);
      const double cw = std::cos(params_.yaw_rad), sw = std::sin(params_.yaw_rad);
      pieces_.push_back({si * scale, step * scale, params_.centre_W.x() + cw * cx - sw * cy,
                         params_.centre_W.y() + sw * cx + cw * cy, lerp(d.th) + params_.yaw_rad,
                         lerp(d.k) / scale, 0.0});
    }
    // Out of the region (the tool's reach over the table): the next draw. 1 mm to spare
    // covers the clothoid between the pieces' starts (0.8 mm apart) and rounding.
    constexpr double kRegionMarginM = 1e-3;
    if (!std::all_of(pieces_.begin(), pieces_.end(),
                     [&](const Piece& q) { return r.region.contains(q.x0, q.y0, kRegionMarginM); }))
      continue;
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      const double k_next = pieces_[(i + 1) % pieces_.size()].k0;
      pieces_[i].dk = (k_next - pieces_[i].k0) / pieces_[i].len;
    }
    length_m_ = r.length_m;
    closed_ = true;
    return;
  }
  throw core::Error("world.track", "random.max_curvature_1pm",
                    "a bound a drawn track of this length can meet inside the tool's reach over "
                    "the table (none in 1000 draws)");
}

}  // namespace trackgrasp::world
