// The host's own synthetic scene (train_model_scene.hpp): a box of the object's size through
// the host's calibrated rig, into a PIPE of the same program.
#include "trackgrasp/host/train_model_scene.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/mix64.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"

namespace trackgrasp::host {

using core::Vec2;
using core::Vec3;

namespace {

/// One face of the box: its corners in order round the face (corner 0 → 1 along its first
/// side, 0 → 3 along its second), its outward normal, its grey.
struct Face {
  std::array<Vec3, 4> corners;
  Vec3 normal;
  int grey;
};

/// The homography taking the image quad `uv` back to face coordinates (m) with corner 0 at
/// the origin, corner 1 on the first axis, corner 3 on the second: exact for a pinhole camera,
/// an approximation of a few hundredths of a pixel over a train's size with the lens' D.
Eigen::Matrix3d image_to_face(const std::array<Vec2, 4>& uv, double side_a, double side_b) {
  const std::array<Vec2, 4> st = {Vec2(0, 0), Vec2(side_a, 0), Vec2(side_a, side_b),
                                  Vec2(0, side_b)};
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double u = uv[static_cast<std::size_t>(i)].x(), v = uv[static_cast<std::size_t>(i)].y();
    const double x = st[static_cast<std::size_t>(i)].x(), y = st[static_cast<std::size_t>(i)].y();
    A.row(2 * i) << u, v, 1, 0, 0, 0, -u * x, -v * x;
    A.row(2 * i + 1) << 0, 0, 0, u, v, 1, -u * y, -v * y;
    b(2 * i) = x;
    b(2 * i + 1) = y;
  }
  const Eigen::Matrix<double, 8, 1> h = A.fullPivLu().solve(b);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  return H;
}

/// The box's top, two sides and two ends (the bottom stands on the table, never seen).
std::array<Face, 5> box_faces(const TrainModelSceneParams& p, const Vec3& put_W, double heading) {
  const Vec3 along(std::cos(heading), std::sin(heading), 0.0), across(-along.y(), along.x(), 0.0);
  const Vec3 up = Vec3::UnitZ();
  const double a = 0.5 * p.length_m, b = 0.5 * p.width_m, h = p.height_m;
  const auto at = [&](double x, double y, double z) {
    return Vec3(put_W + x * along + y * across + z * up);
  };
  return {Face{{at(-a, -b, h), at(a, -b, h), at(a, b, h), at(-a, b, h)}, up, p.top_grey},
          Face{{at(-a, b, 0), at(a, b, 0), at(a, b, h), at(-a, b, h)}, across, p.side_grey},
          Face{{at(-a, -b, 0), at(a, -b, 0), at(a, -b, h), at(-a, -b, h)}, -across, p.side_grey},
          Face{{at(a, -b, 0), at(a, b, 0), at(a, b, h), at(a, -b, h)}, along, p.end_grey},
          Face{{at(-a, -b, 0), at(-a, b, 0), at(-a, b, h), at(-a, -b, h)}, -along, p.end_grey}};
}

/// A face as the camera sees it: its projected corners (either winding), grey, and the map
/// back to the face for its texture.
struct ImageQuad {
  std::array<Vec2, 4> uv;
  int grey = 0;
  int face = 0;
  Eigen::Matrix3d to_face = Eigen::Matrix3d::Identity();
  bool contains(double u, double v) const {
    int sign = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const Vec2& p = uv[i];
      const Vec2& q = uv[(i + 1) % 4];
      const double cross = (q.x() - p.x()) * (v - p.y()) - (q.y() - p.y()) * (u - p.x());
      const int s = cross > 0.0 ? 1 : cross < 0.0 ? -1 : 0;
      if (s == 0) continue;
      if (sign == 0) sign = s;
      if (s != sign) return false;
    }
    return true;
  }
};

/// The grey of face quad q at image point (u, v): its face grey, with texture_cell_m > 0 a
/// fixed pseudo-random grey within ±texture_contrast per square cell of the face (splitmix64
/// of face and cell) — surface detail of our choosing, not the object's.
int grey_at(const TrainModelSceneParams& p, const ImageQuad& q, double u, double v) {
  if (!(p.texture_cell_m > 0.0)) return q.grey;
  const Eigen::Vector3d st = q.to_face * Eigen::Vector3d(u, v, 1.0);
  const auto i = static_cast<std::int64_t>(std::floor(st.x() / st.z() / p.texture_cell_m));
  const auto j = static_cast<std::int64_t>(std::floor(st.y() / st.z() / p.texture_cell_m));
  const std::uint64_t z = core::mix64((static_cast<std::uint64_t>(q.face) << 58) ^
                                      (static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL) ^
                                      (static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL));
  const auto span = static_cast<std::uint64_t>(2 * p.texture_contrast + 1);
  return std::clamp(q.grey + static_cast<int>(z % span) - p.texture_contrast, 0, 255);
}

}  // namespace

void TrainModelSceneParams::validate() const {
  const auto fail = [](const char* field, const char* expected) {
    throw core::Error("host", std::string("bias_model.") + field, expected);
  };
  if (!(length_m > 0.0 && width_m > 0.0 && height_m > 0.0))
    fail("length_m", "an object size > 0 m along each side");
  for (const int g : {top_grey, side_grey, end_grey, table_grey})
    if (g < 0 || g > 255) fail("top_grey", "greys in 0..255");
  if (samples_per_axis < 1 || samples_per_axis > 16) fail("samples_per_axis", "1 to 16");
  if (!(texture_cell_m >= 0.0 && texture_cell_m <= 1.0))
    fail("texture_cell_m", "a cell side in [0, 1] m (0: plain faces)");
  if (texture_contrast < 0 || texture_contrast > 127) fail("texture_contrast", "0 to 127");
  if (min_pixels < 1) fail("min_pixels", "at least 1 pixel");
  if (rig.cameras[0].width != rig.cameras[1].width ||
      rig.cameras[0].height != rig.cameras[1].height)
    fail("rig", "two cameras of the same image size");
}

TrainModelScene::TrainModelScene(const TrainModelSceneParams& params) : p_(params) {
  p_.validate();
  const int w = p_.rig.cameras[0].width, h = p_.rig.cameras[0].height;
  pipe_ = std::make_unique<pipe_emu::PipeEmulator>(p_.pipe, w, h);
  for (core::Plane<std::uint8_t>& f : frames_) {
    f.reset(w, h);
    for (int y = 0; y < h; ++y) std::memset(f.row(y), p_.table_grey, static_cast<std::size_t>(w));
  }
}

TrainModelScene::~TrainModelScene() = default;

void TrainModelScene::fill(int c, const PixelRect& r, int grey) {
  core::Plane<std::uint8_t>& f = frames_[static_cast<std::size_t>(c)];
  for (int y = r.y0; y < r.y1; ++y)
    std::memset(f.row(y) + r.x0, grey, static_cast<std::size_t>(std::max(0, r.x1 - r.x0)));
}

TrainModelScene::PixelRect TrainModelScene::draw_box(int c, const Vec3& put_W, double heading) {
  const core::PinholeCamera& cam = p_.rig.cameras[static_cast<std::size_t>(c)];
  const Vec3 eye = cam.X_WC.translation();
  std::array<ImageQuad, 5> seen;
  std::size_t n = 0;
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  const std::array<Face, 5> faces = box_faces(p_, put_W, heading);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const Face& f = faces[k];
    if (!(f.normal.dot(eye - f.corners[0]) > 0.0)) continue;  // faces away
    ImageQuad q;
    q.grey = f.grey;
    q.face = static_cast<int>(k);
    for (std::size_t i = 0; i < 4; ++i) {
      if (!cam.project(f.corners[i], q.uv[i], true)) return {};  // behind the camera
      u0 = std::min(u0, q.uv[i].x());
      u1 = std::max(u1, q.uv[i].x());
      v0 = std::min(v0, q.uv[i].y());
      v1 = std::max(v1, q.uv[i].y());
    }
    q.to_face = image_to_face(q.uv, (f.corners[1] - f.corners[0]).norm(),
                              (f.corners[3] - f.corners[0]).norm());
    seen[n++] = q;
  }
  if (n == 0) return {};
  // Pixel x covers [x − ½, x + ½) (the pixel-centre convention of the camera model).
  PixelRect r{std::max(0, static_cast<int>(std::floor(u0 + 0.5))),
              std::max(0, static_cast<int>(std::floor(v0 + 0.5))),
              std::min(cam.width, static_cast<int>(std::floor(u1 + 0.5)) + 1),
              std::min(cam.height, static_cast<int>(std::floor(v1 + 0.5)) + 1)};
  if (r.x0 >= r.x1 || r.y0 >= r.y1) return {};
  const int s = p_.samples_per_axis;
  const double step = 1.0 / s;
  core::Plane<std::uint8_t>& img = frames_[static_cast<std::size_t>(c)];
  for (int y = r.y0; y < r.y1; ++y) {
    std::uint8_t* row = img.row(y);
    for (int x = r.x0; x < r.x1; ++x) {
      int sum = 0;
      for (int j = 0; j < s; ++j) {
        const double v = y - 0.5 + (j + 0.5) * step;
        for (int i = 0; i < s; ++i) {
          const double u = x - 0.5 + (i + 0.5) * step;
          int grey = p_.table_grey;
          for (std::size_t k = 0; k < n; ++k)
            if (seen[k].contains(u, v)) {
              grey = grey_at(p_, seen[k], u, v);
              break;
            }
          sum += grey;
        }
      }
      row[x] = static_cast<std::uint8_t>((sum + s * s / 2) / (s * s));
    }
  }
  return r;
}

std::optional<SyntheticScene::Readout> TrainModelScene::cycle(core::Ticks t, const Vec3& put_W,
                                                              double heading_rad,
                                                              const TrainPrediction&) {
  if (!started_) {
    first_tick_ = t;
    started_ = true;
  }
  for (int c = 0; c < 2; ++c) {
    PixelRect& drawn = drawn_[static_cast<std::size_t>(c)];
    fill(c, drawn, p_.table_grey);
    drawn = draw_box(c, put_W, heading_rad);
  }
  const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {frames_[0].cview(),
                                                                    frames_[1].cview()};
  const auto out = pipe_->step(frames);
  if (out.size() != 2) return std::nullopt;
  Readout r;
  r.capture_tick = first_tick_ + core::cycles_to_ticks(out[0].cycle_captured);
  r.measurement_tick = r.capture_tick + pipe_emu::measurement_offset_ticks(p_.pipe.temporal_pair);
  for (const pipe_emu::CameraMeasurement& m : out)
    if (m.valid && m.count >= p_.min_pixels)
      r.uv[static_cast<std::size_t>(m.camera)] = Vec2(m.cx_px, m.cy_px);
  return r;
}

}  // namespace trackgrasp::host
