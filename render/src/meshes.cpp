// Scene meshes (meshes.hpp).
#include "meshes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace trackgrasp::render::detail {

using core::Pose;
using core::Vec2;
using core::Vec3;

namespace {
constexpr double kPi = std::numbers::pi;

// A rotation whose z axis is `z` (unit).
core::Mat3 frame_with_z(const Vec3& z) {
  const Vec3 helper = std::abs(z.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  const Vec3 x = helper.cross(z).normalized();
  core::Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}
}  // namespace

void MeshBuilder::vertex(const Vec3& p, const Vec3& n, const Vec2& uv, double albedo) {
  v_.push_back(
      Vertex{{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
             {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())},
             {static_cast<float>(uv.x()), static_cast<float>(uv.y())},
             static_cast<float>(albedo)});
}

void MeshBuilder::quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& n,
                       double albedo, const Vec2& uva, const Vec2& uvb, const Vec2& uvc,
                       const Vec2& uvd) {
  vertex(a, n, uva, albedo);
  vertex(b, n, uvb, albedo);
  vertex(c, n, uvc, albedo);
  vertex(a, n, uva, albedo);
  vertex(c, n, uvc, albedo);
  vertex(d, n, uvd, albedo);
}

void MeshBuilder::box(const Pose& X, const Vec3& lo, const Vec3& hi, double albedo,
                      unsigned faces) {
  // Six faces; for each, the axis it faces along (k), its sign and the two in-plane axes.
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (int s = 0; s < 2; ++s) {
      if ((faces & (1u << (2 * k + s))) == 0) continue;
      Vec3 n_local = Vec3::Zero();
      n_local[k] = s == 0 ? -1.0 : 1.0;
      const double ck = s == 0 ? lo[k] : hi[k];
      std::array<Vec3, 4> c;
      const double ci[4] = {lo[i], hi[i], hi[i], lo[i]};
      const double cj[4] = {lo[j], lo[j], hi[j], hi[j]};
      for (int q = 0; q < 4; ++q) {
        c[q][k] = ck;
        c[q][i] = ci[q];
        c[q][j] = cj[q];
      }
      if (s == 0) std::swap(c[1], c[3]);  // counter-clockwise seen from outside (culling)
      const Vec3 n = X.linear() * n_local;
      // Texture: the face's two in-plane coordinates in the mesh frame.
      const Vec3 ti = X.linear().col(i), tj = X.linear().col(j);
      std::array<Vec3, 4> w;
      std::array<Vec2, 4> uv;
      for (int q = 0; q < 4; ++q) {
        w[q] = X * c[q];
        uv[q] = Vec2(w[q].dot(ti), w[q].dot(tj));
      }
      quad(w[0], w[1], w[2], w[3], n, albedo, uv[0], uv[1], uv[2], uv[3]);
    }
  }
}

void MeshBuilder::cylinder(const Pose& X, double r, double z0, double z1, int segments,
                           double albedo, bool cap0, bool cap1) {
  const Vec3 axis = X.linear().col(2);
  for (int k = 0; k < segments; ++k) {
    const double a0 = 2.0 * kPi * k / segments, a1 = 2.0 * kPi * (k + 1) / segments;
    const Vec3 d0(std::cos(a0), std::sin(a0), 0.0), d1(std::cos(a1), std::sin(a1), 0.0);
    const Vec3 p00 = X * Vec3(r * d0.x(), r * d0.y(), z0),
               p01 = X * Vec3(r * d0.x(), r * d0.y(), z1);
    const Vec3 p10 = X * Vec3(r * d1.x(), r * d1.y(), z0),
               p11 = X * Vec3(r * d1.x(), r * d1.y(), z1);
    const Vec3 n0 = X.linear() * d0, n1 = X.linear() * d1;
    const Vec2 uv00(a0 * r, z0), uv01(a0 * r, z1), uv10(a1 * r, z0), uv11(a1 * r, z1);
    // Side (smooth normals).
    vertex(p00, n0, uv00, albedo);
    vertex(p10, n1, uv10, albedo);
    vertex(p11, n1, uv11, albedo);
    vertex(p00, n0, uv00, albedo);
    vertex(p11, n1, uv11, albedo);
    vertex(p01, n0, uv01, albedo);
    // Caps.
    const Vec3 c0 = X * Vec3(0, 0, z0), c1 = X * Vec3(0, 0, z1);
    if (cap0) {
      vertex(c0, -axis, Vec2(0, 0), albedo);
      vertex(p10, -axis, Vec2(r * d1.x(), r * d1.y()), albedo);
      vertex(p00, -axis, Vec2(r * d0.x(), r * d0.y()), albedo);
    }
    if (cap1) {
      vertex(c1, axis, Vec2(0, 0), albedo);
      vertex(p01, axis, Vec2(r * d0.x(), r * d0.y()), albedo);
      vertex(p11, axis, Vec2(r * d1.x(), r * d1.y()), albedo);
    }
  }
}

void MeshBuilder::cylinder_between(const Vec3& a, const Vec3& b, double r, int segments,
                                   double albedo) {
  const Vec3 d = b - a;
  const double len = d.norm();
  if (len < 1e-6) return;
  cylinder(core::make_pose(frame_with_z(d / len), a), r, 0.0, len, segments, albedo, false, false);
}

void MeshBuilder::sphere(const Vec3& c, double r, int rings, int segments, double albedo) {
  const auto at = [&](int ring, int seg) {
    const double th = kPi * ring / rings, ph = 2.0 * kPi * seg / segments;
    return Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int i = 0; i < rings; ++i) {
    for (int k = 0; k < segments; ++k) {
      const Vec3 a = at(i, k), b = at(i + 1, k), cc = at(i + 1, k + 1), d = at(i, k + 1);
      const Vec2 z(0, 0);
      vertex(c + r * a, a, z, albedo);
      vertex(c + r * b, b, z, albedo);
      vertex(c + r * cc, cc, z, albedo);
      vertex(c + r * a, a, z, albedo);
      vertex(c + r * cc, cc, z, albedo);
      vertex(c + r * d, d, z, albedo);
    }
  }
}

void build_floor(MeshBuilder& m, const world::WorldParams& w) {
  const double z = w.X_WS.translation().z() - kPedestalHeightM;
  const Vec3 c = w.table.centre_W;
  const double h = 4.0;  // a 8 m x 8 m floor: the cameras' views end on it, not on black
  const Vec3 a(c.x() - h, c.y() - h, z), b(c.x() + h, c.y() - h, z), cc(c.x() + h, c.y() + h, z),
      d(c.x() - h, c.y() + h, z);
  m.quad(a, b, cc, d, Vec3(0, 0, 1), 0.45, a.head<2>(), b.head<2>(), cc.head<2>(), d.head<2>());
}

void build_table(MeshBuilder& m, const world::WorldParams& w) {
  const auto& t = w.table;
  const Vec3 c = t.centre_W;
  const double hx = 0.5 * t.size_x_m, hy = 0.5 * t.size_y_m;
  const Vec3 a(c.x() - hx, c.y() - hy, c.z()), b(c.x() + hx, c.y() - hy, c.z()),
      cc(c.x() + hx, c.y() + hy, c.z()), d(c.x() - hx, c.y() + hy, c.z());
  m.quad(a, b, cc, d, Vec3(0, 0, 1), 0.9, a.head<2>(), b.head<2>(), cc.head<2>(), d.head<2>());
  // The edge band (4 cm thick) so the table reads as a slab against the floor.
  const Vec3 down(0, 0, -0.04);
  const std::array<Vec3, 4> corner = {a, b, cc, d};
  for (int k = 0; k < 4; ++k) {
    const Vec3 p = corner[k], q = corner[(k + 1) % 4];
    const Vec3 n = (q - p).cross(Vec3(0, 0, 1)).normalized();
    const double len = (q - p).norm();
    m.quad(p + down, q + down, q, p, n, 0.55, Vec2(0, 0), Vec2(len, 0), Vec2(len, 0.04),
           Vec2(0, 0.04));
  }
}

/// Where the rails' strips break: the stadium at the ends of its straights and every 3 cm of
/// its bends; any other path every 2 cm (chord error under 0.5 mm up to 8 1/m). Closed tracks
/// end at their length (= the start), open ones at their end.
std::vector<double> rail_samples(const world::Track& track) {
  std::vector<double> samples;
  const double length = track.length_m();
  if (track.params().kind != world::TrackKind::kStadium) {
    const int n = std::max(1, static_cast<int>(std::ceil(length / 0.02)));
    for (int k = 0; k <= n; ++k) samples.push_back(length * k / n);
    return samples;
  }
  const double S = track.params().straight_m, B = std::numbers::pi * track.params().radius_m;
  const double breaks[5] = {0.0, S, S + B, 2 * S + B, 2 * S + 2 * B};
  for (int seg = 0; seg < 4; ++seg) {
    const double a = breaks[seg], b = breaks[seg + 1];
    const int n = seg % 2 == 0 ? 1 : std::max(1, static_cast<int>(std::ceil((b - a) / 0.03)));
    for (int k = 0; k < n; ++k) samples.push_back(a + (b - a) * k / n);
  }
  samples.push_back(length);
  return samples;
}

void build_track(MeshBuilder& m, const world::WorldParams& w, MeshBuilder& rails) {
  const world::Track track(w.track);
  const double table_z = w.table.centre_W.z();
  const double rail_top = std::max(track.rail_top_z_m(), table_z + 0.002);
  const double tie_top = std::min(table_z + 0.004, rail_top - 0.001);
  const double gauge = 0.032;  // between the rails' centres (O scale for a 5 cm wide loco)
  const double rail_half_width = 0.0015;
  const double tie_pitch = 0.03, tie_len = 0.065, tie_half_along = 0.004;
  const double length = track.length_m();
  const auto pose_at = [&](double s, double z) {
    const world::TrackPoint tp = track.at(s);
    const double c = std::cos(tp.heading_rad), sn = std::sin(tp.heading_rad);
    core::Mat3 R;
    R << c, -sn, 0, sn, c, 0, 0, 0, 1;
    return core::make_pose(R, Vec3(tp.p_W.x(), tp.p_W.y(), z));
  };
  // Ties: top and the two faces across the track (their 4 mm ends show less than a pixel).
  const int ties = static_cast<int>(std::lround(length / tie_pitch));
  for (int k = 0; k < ties; ++k) {
    const double s = length * k / ties;
    m.box(pose_at(s, table_z), Vec3(-tie_half_along, -0.5 * tie_len, 0.0),
          Vec3(tie_half_along, 0.5 * tie_len, tie_top - table_z), 0.45,
          MeshBuilder::kPlusZ | MeshBuilder::kMinusX | MeshBuilder::kPlusX);
  }
  // Rails: continuous strips (top, inner and outer side) through samples along the path.
  const std::vector<double> samples = rail_samples(track);
  for (const double side : {-0.5 * gauge, 0.5 * gauge}) {
    for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
      const Pose A = pose_at(samples[k], 0.0), Bp = pose_at(samples[k + 1], 0.0);
      const Vec3 na = A.linear().col(1), nb = Bp.linear().col(1);  // left of the heading
      const auto at = [&](const Pose& X, const Vec3& n, double off, double z) {
        Vec3 p = X.translation() + n * (side + off);
        p.z() = z;
        return p;
      };
      const double h = rail_half_width;
      const Vec3 a_in = at(A, na, -h, rail_top), b_in = at(Bp, nb, -h, rail_top);
      const Vec3 a_out = at(A, na, h, rail_top), b_out = at(Bp, nb, h, rail_top);
      const Vec3 a_in0 = at(A, na, -h, tie_top), b_in0 = at(Bp, nb, -h, tie_top);
      const Vec3 a_out0 = at(A, na, h, tie_top), b_out0 = at(Bp, nb, h, tie_top);
      const double sa = samples[k], sb = samples[k + 1];
      const Vec3 n_mid = (na + nb).normalized();
      rails.quad(a_in, b_in, b_out, a_out, Vec3(0, 0, 1), 0.85, Vec2(sa, 0), Vec2(sb, 0),
                 Vec2(sb, 0.003), Vec2(sa, 0.003));
      rails.quad(b_out0, a_out0, a_out, b_out, n_mid, 0.7, Vec2(sb, 0), Vec2(sa, 0),
                 Vec2(sa, 0.006), Vec2(sb, 0.006));
      rails.quad(a_in0, b_in0, b_in, a_in, -n_mid, 0.7, Vec2(sa, 0), Vec2(sb, 0), Vec2(sb, 0.006),
                 Vec2(sa, 0.006));
    }
  }
}

void build_train(MeshBuilder& m, const world::TrainParams& p) {
  using F = MeshBuilder::Face;
  const double L = p.length_m, Wd = p.width_m, H = p.height_m;
  const Pose I = Pose::Identity();
  const auto box = [&](double x0, double x1, double y0, double y1, double z0, double z1,
                       double albedo, unsigned faces = MeshBuilder::kNoBottom) {
    m.box(I, Vec3(x0, y0, z0), Vec3(x1, y1, z1), albedo, faces);
  };
  const double hw = 0.5 * Wd;
  // Wheels: three axles, a wheel on each side (axis along y), capped on the outside only.
  core::Mat3 R_y;  // local z → train y
  R_y << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const double wr = 0.18 * H;
  for (const double x : {-0.3 * L, 0.0, 0.3 * L})
    for (const double y : {-0.4 * Wd, 0.4 * Wd})
      m.cylinder(core::make_pose(R_y, Vec3(x, y, wr)), wr, -0.003, 0.003, 8, 0.15, y > 0, y < 0);
  // Frame, and a bright running-board stripe along each side.
  box(-0.5 * L, 0.5 * L, -hw, hw, 0.23 * H, 0.4 * H, 0.3);
  box(-0.48 * L, 0.48 * L, hw, hw + 0.0012, 0.29 * H, 0.35 * H, 0.95, F::kPlusY);
  box(-0.48 * L, 0.48 * L, -hw - 0.0012, -hw, 0.29 * H, 0.35 * H, 0.95, F::kMinusY);
  // Boiler (along x) with three bright bands, smokebox, chimney and dome.
  core::Mat3 R_x;  // local z → train x
  R_x << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const double br = 0.27 * H, bz = 0.4 * H + br;
  const Pose X_boiler = core::make_pose(R_x, Vec3(0, 0, bz));
  m.cylinder(X_boiler, br, -0.14 * L, 0.44 * L, 12, 0.55, false, false);
  for (const double x : {0.0, 0.14 * L, 0.28 * L})
    m.cylinder(X_boiler, br + 0.0008, x, x + 0.004, 12, 0.95, false, false);
  m.cylinder(X_boiler, br + 0.001, 0.44 * L, 0.5 * L, 12, 0.18, false, true);
  m.cylinder(core::make_pose(core::Mat3::Identity(), Vec3(0.4 * L, 0, 0)), 0.1 * Wd,
             bz + br - 0.003, H, 8, 0.12, false, true);
  m.cylinder(core::make_pose(core::Mat3::Identity(), Vec3(0.12 * L, 0, 0)), 0.14 * Wd,
             bz + br - 0.003, 0.92 * H, 8, 0.7, false, true);
  // Cab: body, roof, a window and a bright stripe on each side, two front windows.
  box(-0.5 * L, -0.14 * L, -hw, hw, 0.4 * H, 0.93 * H, 0.78);
  box(-0.52 * L, -0.12 * L, -1.1 * hw, 1.1 * hw, 0.93 * H, H, 0.28, MeshBuilder::kAllFaces);
  for (const double sgn : {-1.0, 1.0}) {
    const double y0 = sgn > 0 ? hw : -hw - 0.0006, y1 = sgn > 0 ? hw + 0.0006 : -hw;
    const unsigned face = sgn > 0 ? F::kPlusY : F::kMinusY;
    box(-0.42 * L, -0.24 * L, y0, y1, 0.62 * H, 0.84 * H, 0.06, face);
    box(-0.5 * L, -0.14 * L, y0, y1, 0.45 * H, 0.52 * H, 0.97, face);
  }
  for (const double y : {-0.55 * hw, 0.55 * hw})
    box(-0.14 * L, -0.14 * L + 0.0006, y - 0.25 * hw, y + 0.25 * hw, 0.7 * H, 0.86 * H, 0.06,
        F::kPlusX);
  // Buffer beam with two buffers at the front.
  box(0.5 * L, 0.53 * L, -hw, hw, 0.2 * H, 0.38 * H, 0.5);
  for (const double y : {-0.6 * hw, 0.6 * hw})
    m.cylinder(core::make_pose(R_x, Vec3(0, y, 0.29 * H)), 0.06 * Wd, 0.53 * L, 0.56 * L, 6, 0.1,
               false, true);
}

void build_train_shadow_proxy(MeshBuilder& m, const world::TrainParams& p) {
  const double L = p.length_m, Wd = p.width_m, H = p.height_m;
  const double hw = 0.5 * Wd, br = 0.27 * H, bz = 0.4 * H + br;
  const Pose I = Pose::Identity();
  // Only the outline matters once flattened: frame + boiler, cab, chimney.
  m.box(I, Vec3(-0.5 * L, -hw, 0.0), Vec3(0.53 * L, hw, 0.4 * H), 1.0, MeshBuilder::kAllFaces);
  m.box(I, Vec3(-0.14 * L, -br, 0.4 * H), Vec3(0.5 * L, br, bz + br), 1.0, MeshBuilder::kAllFaces);
  m.box(I, Vec3(-0.52 * L, -1.1 * hw, 0.4 * H), Vec3(-0.12 * L, 1.1 * hw, H), 1.0,
        MeshBuilder::kAllFaces);
  m.box(I, Vec3(0.4 * L - 0.1 * Wd, -0.1 * Wd, bz), Vec3(0.4 * L + 0.1 * Wd, 0.1 * Wd, H), 1.0,
        MeshBuilder::kAllFaces);
}

void build_arm(MeshBuilder& m, const world::ArmState& arm, int segments,
               std::array<std::size_t, 7>* link_ends) {
  const std::array<double, 7>& kRadius = world::kArmLinkRadiusM;
  constexpr double kDrum = world::kArmJointDrumExtraM;
  constexpr double kAlbedo = 0.82;  // the PUMA's cream paint
  const Pose& X_WS = arm.X_WL[0];
  // Pedestal: from the shoulder down its length along −z_S.
  m.cylinder(X_WS, kRadius[0], -kPedestalHeightM, -0.05, segments + 4, 0.6, false, true);
  if (link_ends) (*link_ends)[0] = m.size();
  for (std::size_t i = 1; i <= 6; ++i) {
    const Pose& A = arm.X_WL[i - 1];
    const Pose& B = arm.X_WL[i];
    const Vec3 p0 = A.translation(), p1 = B.translation(), z = A.linear().col(2);
    const Vec3 mid = p0 + (p1 - p0).dot(z) * z;  // the end of the d offset (along z_{i−1})
    const double r = kRadius[i];
    // The joint's drum on its axis z_{i−1}.
    m.cylinder(core::make_pose(frame_with_z(z), p0), r + kDrum, -(r + kDrum), r + kDrum, segments,
               0.7);
    m.cylinder_between(p0, mid, r, segments, kAlbedo);
    m.cylinder_between(mid, p1, r, segments, kAlbedo);
    if (link_ends) (*link_ends)[i] = m.size();
  }
}

void build_gripper(MeshBuilder& m, const world::ArmState& arm) {
  const Pose& X_WT = arm.X_WT;
  const double half = 0.5 * arm.jaw_opening_m;
  const double palm_z0 = -kFingerLengthM - world::kPalmDepthM, palm_z1 = -kFingerLengthM;
  m.cylinder_between(arm.X_WL[6].translation(), X_WT * Vec3(0, 0, palm_z0), world::kWristRadiusM,
                     10, 0.5);
  m.box(X_WT, Vec3(-world::kPalmHalfXM, -half - kFingerThicknessM, palm_z0),
        Vec3(world::kPalmHalfXM, half + kFingerThicknessM, palm_z1), 0.35, MeshBuilder::kAllFaces);
  const double hx = 0.5 * kFingerWidthM;
  m.box(X_WT, Vec3(-hx, half, -kFingerLengthM), Vec3(hx, half + kFingerThicknessM, 0.0), 0.9,
        MeshBuilder::kAllFaces);
  m.box(X_WT, Vec3(-hx, -half - kFingerThicknessM, -kFingerLengthM), Vec3(hx, -half, 0.0), 0.9,
        MeshBuilder::kAllFaces);
}

void build_markers(MeshBuilder& m, std::span<const Marker> markers) {
  for (const Marker& mk : markers) m.sphere(mk.p_W, mk.radius_m, 6, 12, mk.grey / 255.0);
}

void build_chessboard(MeshBuilder& m, const Chessboard& b) {
  const double s = b.square_m;
  const double x0 = -2 * s, x1 = (b.inner_cols + 1) * s, y0 = -2 * s, y1 = (b.inner_rows + 1) * s;
  // The front, counter-clockwise seen from −z (x right, y down on screen); the texture's
  // (0, 0) at (x0, y0). Albedo 1: the texture carries the greys.
  m.quad(Vec3(x0, y0, 0), Vec3(x0, y1, 0), Vec3(x1, y1, 0), Vec3(x1, y0, 0), Vec3(0, 0, -1), 1.0,
         Vec2(0, 0), Vec2(0, 1), Vec2(1, 1), Vec2(1, 0));
  m.quad(Vec3(x0, y0, 0), Vec3(x1, y0, 0), Vec3(x1, y1, 0), Vec3(x0, y1, 0), Vec3(0, 0, 1), 0.5,
         Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1));
}

std::vector<std::uint8_t> chessboard_texels(const Chessboard& b, int& width, int& height) {
  constexpr int t = kChessboardTexelsPerSquare;
  width = (b.inner_cols + 3) * t;
  height = (b.inner_rows + 3) * t;
  std::vector<std::uint8_t> texels(static_cast<std::size_t>(width) * height);
  // Square (a, c) spans [a s, (a + 1) s] x [c s, (c + 1) s] of the board frame, a = −2 .. cols,
  // c = −2 .. rows; the pattern is a = −1 .. cols − 1, c = −1 .. rows − 1, dark where a + c is
  // even (square (0, 0) is dark); the rest is the light margin.
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int a = x / t - 2, c = y / t - 2;
      const bool pattern = a >= -1 && a < b.inner_cols && c >= -1 && c < b.inner_rows;
      const bool dark = pattern && (a + c + 4) % 2 == 0;
      texels[static_cast<std::size_t>(y) * width + x] = dark ? b.dark_grey : b.light_grey;
    }
  return texels;
}

}  // namespace trackgrasp::render::detail
