// The render vision mode (render_vision.hpp): OSMesa frames → arm mask → emulated PIPE.
#include "trackgrasp/sim/render_vision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>

#include "ego_mask_simd.hpp"
#include "simulator_oracle.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/stage_dump.hpp"
#include "trackgrasp/render/renderer.hpp"

namespace trackgrasp::sim {
namespace {

using core::Vec2;
using core::Vec3;

/// An axis-aligned pixel rectangle [x0, x1) x [y0, y1).
struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Sets the pixels of `clip` within r_px of the segment a–b (image coordinates, pixel centres
/// at integers) to `value` (0 = dropped, 255 = kept).
void paint_capsule(core::ImageView<std::uint8_t> img, const Rect& clip, const Vec2& a,
                   const Vec2& b, double r_px, std::uint8_t value) {
  const int x0 = std::max(clip.x0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r_px)));
  const int x1 = std::min(clip.x1 - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r_px)));
  const int y0 = std::max(clip.y0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r_px)));
  const int y1 = std::min(clip.y1 - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r_px)));
  if (x0 > x1 || y0 > y1) return;
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double r2 = r_px * r_px;
  // A capsule is convex, so each row's pixels inside it are one run: the test, pixel by pixel,
  // only from each end of the row inwards to the run's first and last pixel, then the run
  // filled — the pixels that testing every one would paint.
  for (int y = y0; y <= y1; ++y) {
    const auto inside = [&](int x) {
      const Vec2 p(x - a.x(), y - a.y());
      const double s = len2 > 0.0 ? std::clamp(p.dot(d) / len2, 0.0, 1.0) : 0.0;
      return (p - s * d).squaredNorm() <= r2;
    };
    int first = x0;
    while (first <= x1 && !inside(first)) ++first;
    if (first > x1) continue;
    int last = x1;
    while (last > first && !inside(last)) --last;
    std::memset(img.row(y) + first, value, static_cast<std::size_t>(last - first + 1));
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw core::Error("vision", field, expected);
}

}  // namespace

void RenderVisionParams::validate() const {
  check(pipe.profile == pipe_emu::Profile::kPipe1993 || pipe.profile == pipe_emu::Profile::kWide,
        "pipe.profile", "pipe1993 or wide");
  check(pipe.lut_gain >= 1 && pipe.lut_gain <= 255, "pipe.lut_gain", "an integer in 1..255");
  check(pipe.threshold >= 0 && pipe.threshold <= 256, "pipe.threshold", "an integer in 0..256");
  check(pipe.it_floor >= 0 && pipe.it_floor <= 255, "pipe.it_floor", "an integer in 0..255");
  check(pipe.gradient_shift >= 0 && pipe.gradient_shift <= 8, "pipe.gradient_shift",
        "an integer in 0..8");
  check(std::isfinite(sensor.noise_sigma_grey) && sensor.noise_sigma_grey >= 0.0 &&
            sensor.noise_sigma_grey <= 64.0,
        "sensor.noise_sigma_grey", "a noise σ in [0, 64] grey levels");
  check(std::isfinite(sensor.gain_flicker) && sensor.gain_flicker >= 0.0 &&
            sensor.gain_flicker <= 0.5,
        "sensor.gain_flicker", "a relative gain σ in [0, 0.5]");
  check(ego_threshold_grey >= 0 && ego_threshold_grey <= 255, "ego_threshold_grey",
        "an integer in 0..255");
  check(ego_dilate_px >= 0 && ego_dilate_px <= kMaxEgoDilatePx, "ego_dilate_px",
        "an integer in 0..16");
  check(std::isfinite(window_radius_m) && window_radius_m >= 0.0 && window_radius_m <= 2.0,
        "window_radius_m", "a radius in [0, 2] m (0: no window)");
  check(std::isfinite(window_half_length_m) && window_half_length_m >= 0.0 &&
            window_half_length_m <= 2.0,
        "window_half_length_m", "a half length in [0, 2] m");
  check(min_pixels >= 1 && min_pixels <= 65536, "min_pixels", "an integer in 1..65536");
  check(render_window_slack_px >= 0 && render_window_slack_px <= 64, "render_window_slack_px",
        "an integer in 0..64");
}

int pipe_filter_margin_px(const pipe_emu::PipeParams& pipe) {
  const int smooth = pipe.smooth_kernel == pipe_emu::SmoothKernel::kBinomial5x5 ? 2 : 1;
  return smooth + 1 + 1;  // + the 3x3 gradient of I1 + the 3x3 isolated-pixel removal
}

RenderVisionParams default_render_vision_params() {
  RenderVisionParams p;
  p.pipe = pipe_emu::default_params(pipe_emu::Profile::kPipe1993);
  p.pipe.temporal_pair = pipe_emu::TemporalPair::kI0I2;
  p.pipe.smooth_kernel = pipe_emu::SmoothKernel::kBinomial5x5;
  p.pipe.lut_gain = 32;
  p.pipe.threshold = 8;
  p.pipe.it_floor = 3;
  p.sensor.noise_sigma_grey = 1.0;
  p.sensor.gain_flicker = 0.002;
  p.sensor.seed = 1;
  p.ego_render = false;  // an oracle (oracle.ego_render)
  p.window_radius_m = 0.12;
  p.window_half_length_m = 0.1;
  p.min_pixels = 30;
  p.ego_threshold_grey = 3;
  return p;
}

RenderCentroidSource::RenderCentroidSource(const world::WorldParams& world,
                                           const core::StereoRig& rig,
                                           const render::RenderParams& render,
                                           const RenderVisionParams& vision)
    : world_(world), rig_(rig), window_rig_(rig), vision_(vision) {
  vision_.validate();
  const int w = rig.cameras[0].width, h = rig.cameras[0].height;
  if (rig.cameras[1].width != w || rig.cameras[1].height != h)
    throw core::Error("vision", "cameras", "two cameras of the same image size");
  pipe_emu::validate(vision_.pipe, w, h, "vision.pipe");
  render::RenderParams rp = render;
  rp.sensor = vision_.sensor;
  renderer_ = std::make_unique<render::Renderer>(world, rig, rp);
  pipe_ = std::make_unique<pipe_emu::PipeEmulator>(
      vision_.pipe, w, h, pipe_emu::EmulatorOptions{.cameras = 2, .backend = vision_.backend});
  for (int c = 0; c < 2; ++c) {
    frames_[static_cast<std::size_t>(c)].reset(w, h);
    keep_[static_cast<std::size_t>(c)].reset(w, h);
    keep_nonzero_[static_cast<std::size_t>(c)] = render::PixelRect::whole(w, h);
    if (vision_.ego_render)
      for (auto& slot : ego_) slot[static_cast<std::size_t>(c)].reset(w, h);
  }
  if (vision_.ego_render) {
    ego_tmp_.reset(w, h);
    ego_near_.reset(w, h);
    ego_row_.assign(static_cast<std::size_t>(w) + 4, 0);
    ego_hot_row_.assign(static_cast<std::size_t>(w) + 2 * kMaxEgoDilatePx, 0);
    ego_any_row_.assign(static_cast<std::size_t>(w), 0);
  }
  pipe_margin_px_ = pipe_filter_margin_px(vision_.pipe);
  if (vision_.render_window) {
    repair_backend_ = pipe_emu::make_backend(vision_.backend, vision_.pipe, w, h);
    for (std::size_t k = 0; k < 3; ++k) {
      repair_raw_[k].reset(w, h);
      repair_digitized_[k].reset(w, h);
      repair_smoothed_[k].reset(w, h);
    }
    repair_hist_ = pipe_emu::Histograms(vision_.pipe, w, h);
    overrides_.resize(static_cast<std::size_t>(pipe_->latency_cycles() + 1));
  }
}

RenderCentroidSource::~RenderCentroidSource() = default;

void RenderCentroidSource::set_window_rig(const core::StereoRig& rig) {
  for (std::size_t c = 0; c < 2; ++c)
    if (rig.cameras[c].width != rig_.cameras[c].width ||
        rig.cameras[c].height != rig_.cameras[c].height)
      throw core::Error("vision", "window rig", "the rendered cameras' image size");
  window_rig_ = rig;
}

int RenderCentroidSource::latency_cycles() const { return pipe_->latency_cycles(); }

core::ConstImageView<std::uint8_t> RenderCentroidSource::frame(int camera) const {
  if (camera < 0 || camera > 1) throw core::Error("vision", "camera", "0 or 1");
  return frames_[static_cast<std::size_t>(camera)].cview();
}

core::ConstImageView<std::uint8_t> RenderCentroidSource::keep_mask(int camera) const {
  if (camera < 0 || camera > 1) throw core::Error("vision", "camera", "0 or 1");
  return keep_[static_cast<std::size_t>(camera)].cview();
}

std::optional<StereoCentroids> RenderCentroidSource::cycle(
    core::Ticks t, const world::WorldState& w, const std::optional<TrainPrediction>& predicted) {
  if (t % core::kTicksPerCycle != 0)
    throw core::Error("vision", "t", "a multiple of kTicksPerCycle (one call per vision cycle)");
  if (calls_ == 0) first_tick_ = t;
  if (t != first_tick_ + calls_ * core::kTicksPerCycle)
    throw core::Error("vision", "t",
                      "the next vision cycle (" +
                          std::to_string(first_tick_ + calls_ * core::kTicksPerCycle) + " ticks)");
  const std::int64_t frame = t / core::kTicksPerCycle;
  const std::size_t slot = static_cast<std::size_t>(calls_ % 3);
  ++times_.cycles;
  // The keep mask for the measurement computed now (frames n − 2 .. n): the search window
  // (when there is a prediction) less the arm's motion in those frames. The window comes
  // first: it says which pixels of the frames the measurement can count (windowed rendering).
  auto t0 = std::chrono::steady_clock::now();
  const Rects boxes = {keep_window(0, predicted), keep_window(1, predicted)};
  times_.mask_s += seconds_since(t0);
  render_scene(w, frame, boxes, slot);
  if (vision_.ego_render) render_ego_frames(w, frame, slot, boxes);
  // Only the window's bounding box is drawn into, so the mask costs little once tracking.
  t0 = std::chrono::steady_clock::now();
  for (std::size_t c = 0; c < 2; ++c)
    if (vision_.ego_render && !boxes[c].empty())
      drop_ego_motion(static_cast<int>(c), slot, boxes[c]);
  times_.mask_s += seconds_since(t0);
  // (Checked whenever windowing may have drawn the older frames: also after set_whole_frames.)
  if (vision_.render_window && calls_ >= 2) repair_measurements(boxes, slot);
  t0 = std::chrono::steady_clock::now();
  std::optional<StereoCentroids> out = step_pipe();
  times_.pipe_s += seconds_since(t0);
  return out;
}

render::PixelRect RenderCentroidSource::draw_rect(const PixelBox& box, int margin_px) const {
  const int w = frames_[0].width(), h = frames_[0].height();
  // Whole frames: not windowing, or the window lost (its prediction out of view: the next
  // measurements may find it anywhere).
  if (!windowing() || box.empty()) return render::PixelRect::whole(w, h);
  return box.grown(margin_px, w, h);
}

void RenderCentroidSource::render_scene(const world::WorldState& w, std::int64_t frame,
                                        const Rects& boxes, std::size_t slot) {
  const int margin = pipe_margin_px_ + vision_.render_window_slack_px;
  Drawn& d = drawn_[slot];
  d.w = w;
  d.frame = frame;
  d.scene = {draw_rect(boxes[0], margin), draw_rect(boxes[1], margin)};
  const render::RenderTimes before = renderer_->times();
  renderer_->render_stereo(w, frame, frames_[0].view(), frames_[1].view(), d.scene);
  const render::RenderTimes& after = renderer_->times();
  times_.scene_gl_s += after.gl_s - before.gl_s;
  times_.scene_readback_s += after.readback_s - before.readback_s;
  times_.scene_sensor_s += after.sensor_s - before.sensor_s;
  times_.scene_pixels += after.pixels - before.pixels;
}

void RenderCentroidSource::render_ego_frames(const world::WorldState& w, std::int64_t frame,
                                             std::size_t slot, const Rects& boxes) {
  const render::RenderTimes before = renderer_->times();
  // What drop_ego_motion reads of frames n and n − 2: the box grown by the dilation and the
  // 5x5 smoothing; frame n also serves as n + 2's I0, hence the slack.
  const int need_px = vision_.ego_dilate_px + 2;
  const int w_px = frames_[0].width(), h_px = frames_[0].height();
  Drawn& d = drawn_[slot];
  d.ego = {draw_rect(boxes[0], need_px + vision_.render_window_slack_px),
           draw_rect(boxes[1], need_px + vision_.render_window_slack_px)};
  // The scene without the train: the arm and its shadow only move. Drawn by the simulator's
  // own renderer from the true world (an oracle: simulator_oracle.hpp).
  detail::render_without_train(*renderer_, w, frame, ego_[slot][0].view(), ego_[slot][1].view(),
                               d.ego);
  if (calls_ == 0) {  // frames before the first: the same image
    for (std::size_t k = 1; k < 3; ++k) {
      for (std::size_t c = 0; c < 2; ++c) core::copy_pixels(ego_[0][c].cview(), ego_[k][c].view());
      drawn_[k] = d;
    }
  } else if (vision_.render_window) {
    // Frame n − 2 (slot n + 1 mod 3) re-drawn where this window reaches beyond it.
    const std::size_t old = (slot + 1) % 3;
    Drawn& o = drawn_[old];
    Rects more{};
    for (std::size_t c = 0; c < 2; ++c) {
      const render::PixelRect need = boxes[c].grown(need_px, w_px, h_px);
      if (!o.ego[c].contains(need)) more[c] = need;
    }
    if (!more[0].empty() || !more[1].empty()) {
      detail::render_without_train(*renderer_, o.w, o.frame, ego_[old][0].view(),
                                   ego_[old][1].view(), more);
      for (std::size_t c = 0; c < 2; ++c) o.ego[c] = o.ego[c].united(more[c]);
    }
  }
  const render::RenderTimes& after = renderer_->times();
  times_.ego_gl_s += after.gl_s - before.gl_s;
  times_.ego_readback_s += after.readback_s - before.readback_s;
  times_.ego_sensor_s += after.sensor_s - before.sensor_s;
  times_.ego_pixels += after.pixels - before.pixels;
}

void RenderCentroidSource::repair_measurements(const Rects& boxes, std::size_t slot) {
  const int w_px = frames_[0].width(), h_px = frames_[0].height();
  const std::array<std::size_t, 3> slots = {(slot + 1) % 3, (slot + 2) % 3, slot};  // n − 2 .. n
  for (std::size_t c = 0; c < 2; ++c) {
    // The pixels the measurement of camera c reads in each frame.
    const render::PixelRect need = boxes[c].grown(pipe_margin_px_, w_px, h_px);
    if (drawn_[slots[0]].scene[c].contains(need) && drawn_[slots[1]].scene[c].contains(need))
      continue;
    const auto t0 = std::chrono::steady_clock::now();
    // Frames n − 2 and n − 1 re-drawn over `need` (no kept pixel reads the rest of the scratch
    // frames), frame n as drawn this cycle; then stages 1–12 as the PIPE runs them.
    for (std::size_t k = 0; k < 3; ++k) {
      core::ImageView<std::uint8_t> raw = repair_raw_[k].view();
      if (k == 2) {
        core::copy_pixels(frames_[c].cview(), raw);
      } else {
        const Drawn& d = drawn_[slots[k]];
        std::array<core::ImageView<std::uint8_t>, 2> outs{};
        outs[c] = raw;
        Rects region{};
        region[c] = need;
        renderer_->render_stereo(d.w, d.frame, outs[0], outs[1], region);
      }
      repair_backend_->ingest(raw, repair_digitized_[k].view(), repair_smoothed_[k].view());
    }
    const pipe_emu::FrameSet set{repair_smoothed_[0].cview(), repair_smoothed_[1].cview(),
                                 repair_smoothed_[2].cview(), keep_[c].cview()};
    repair_backend_->measure(set, repair_hist_);
    const pipe_emu::Centroid m = pipe_emu::centroid_from_histograms(repair_hist_);
    const std::int64_t captured = calls_ - 2;
    overrides_[static_cast<std::size_t>(captured) % overrides_.size()][c] =
        Override{captured, m.valid, m.count, m.cx_px, m.cy_px};
    ++times_.repairs;
    times_.repair_s += seconds_since(t0);
  }
}

RenderCentroidSource::PixelBox RenderCentroidSource::keep_window(
    int c, const std::optional<TrainPrediction>& predicted) {
  core::ImageView<std::uint8_t> keep = keep_[static_cast<std::size_t>(c)].view();
  const core::PinholeCamera& cam = window_rig_.cameras[static_cast<std::size_t>(c)];
  const int w_px = keep.width, h_px = keep.height;
  PixelBox box{0, 0, w_px, h_px};  // the box that may keep pixels
  PixelBox& nonzero = keep_nonzero_[static_cast<std::size_t>(c)];
  if (!(predicted && vision_.window_radius_m > 0.0)) {
    for (int y = 0; y < h_px; ++y) std::memset(keep.row(y), 255, static_cast<std::size_t>(w_px));
    nonzero = box;
    return box;
  }
  for (int y = nonzero.y0; y < nonzero.y1; ++y)  // all 0 again (outside it already is)
    std::memset(keep.row(y) + nonzero.x0, 0, static_cast<std::size_t>(nonzero.x1 - nonzero.x0));
  nonzero = PixelBox{};
  // The window: a capsule along the predicted heading, projected.
  const Vec3 along = vision_.window_half_length_m *
                     Vec3(std::cos(predicted->heading_rad), std::sin(predicted->heading_rad), 0);
  const Vec3 a_W = predicted->p_W - along, b_W = predicted->p_W + along;
  Vec2 a, b;
  const double z = std::min(cam.to_camera(a_W).z(), cam.to_camera(b_W).z());
  if (!(z > 1e-6 && cam.project(a_W, a, true) && cam.project(b_W, b, true))) {
    box.x1 = box.y1 = 0;  // the prediction is not in view: nothing can be kept
    return box;
  }
  const double r = vision_.window_radius_m * std::max(cam.fx, cam.fy) / z;
  box.x0 = std::clamp(static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)), 0, w_px);
  box.x1 = std::clamp(static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)) + 1, box.x0, w_px);
  box.y0 = std::clamp(static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)), 0, h_px);
  box.y1 = std::clamp(static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)) + 1, box.y0, h_px);
  paint_capsule(keep, Rect{box.x0, box.y0, box.x1, box.y1}, a, b, r, 255);
  nonzero = box;
  return box;
}

void RenderCentroidSource::drop_ego_motion(int c, std::size_t slot, const PixelBox& box) {
  // I0 = frame n − 2 (slot n + 1 mod 3) against I2 = frame n (slot n mod 3), the difference
  // smoothed as the PIPE smooths (5x5 binomial, separable, ×256) so that the threshold
  // compares with its It (the sensor noise averages out as it does there). A pixel is "hot"
  // where |smoothed difference| ≥ threshold; every pixel of the box within ego_dilate_px
  // (Chebyshev) of a hot one is dropped. Separable passes over whole rows (no clamping inside
  // a row, so they vectorise); the dilation as a horizontal then a vertical OR.
  core::ImageView<std::uint8_t> keep = keep_[static_cast<std::size_t>(c)].view();
  const int w_px = keep.width, h_px = keep.height;
  const auto [x0, y0, x1, y1] = box;
  const core::Plane<std::uint8_t>& a = ego_[slot][static_cast<std::size_t>(c)];
  const core::Plane<std::uint8_t>& b = ego_[(slot + 1) % 3][static_cast<std::size_t>(c)];
  const int r = vision_.ego_dilate_px;
  const int thr = 256 * vision_.ego_threshold_grey;
  const int bx0 = std::max(0, x0 - r), bx1 = std::min(w_px, x1 + r);
  const int by0 = std::max(0, y0 - r), by1 = std::min(h_px, y1 + r);
  // Horizontal pass over the rows the vertical pass needs: the difference of the row with its
  // ends replicated (the clamped taps), then the five taps.
  std::int32_t* d = ego_row_.data() + 2;  // d[-2 .. w_px + 1]
  const int dx0 = std::max(0, bx0 - 2), dx1 = std::min(w_px, bx1 + 2);
  for (int y = std::max(0, by0 - 2); y < std::min(h_px, by1 + 2); ++y) {
    const std::uint8_t* ra = a.row(y);
    const std::uint8_t* rb = b.row(y);
    detail::difference_row(ra, rb, dx0, dx1, d);
    for (int k = 1; k <= 2; ++k) {  // the clamp at the image's ends
      if (dx0 == 0) d[-k] = d[0];
      if (dx1 == w_px) d[w_px - 1 + k] = d[w_px - 1];
    }
    detail::binomial5_row(d, bx0, bx1, ego_tmp_.row(y));
  }
  // Vertical pass (rows clamped), threshold, and the dilation's horizontal OR over ±r (the hot
  // row has r zeros beyond each end of [bx0, bx1), so the OR needs no bounds).
  std::uint8_t* hot = ego_hot_row_.data() + kMaxEgoDilatePx;  // hot[bx0 − r .. bx1 + r)
  for (int x = bx0 - r; x < bx0; ++x) hot[x] = 0;
  for (int x = bx1; x < bx1 + r; ++x) hot[x] = 0;
  for (int y = by0; y < by1; ++y) {
    const std::int32_t* t[5];
    for (int k = -2; k <= 2; ++k) t[k + 2] = ego_tmp_.row(std::clamp(y + k, 0, h_px - 1));
    detail::hot_row(t, bx0, bx1, thr, hot);
    std::uint8_t* near = ego_near_.row(y);
    for (int x = x0; x < x1; ++x) near[x] = 0;
    for (int k = -r; k <= r; ++k)
      for (int x = x0; x < x1; ++x) near[x] |= hot[x + k];
  }
  // The dilation's vertical OR, inside the box: the pixels to drop.
  std::uint8_t* any = ego_any_row_.data();
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) any[x] = 0;
    for (int yy = std::max(by0, y - r); yy <= std::min(by1 - 1, y + r); ++yy) {
      const std::uint8_t* near = ego_near_.row(yy);
      for (int x = x0; x < x1; ++x) any[x] |= near[x];
    }
    std::uint8_t* row = keep.row(y);
    for (int x = x0; x < x1; ++x) row[x] = any[x] ? 0 : row[x];
  }
}

std::optional<StereoCentroids> RenderCentroidSource::step_pipe() {
  const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {frames_[0].cview(),
                                                                    frames_[1].cview()};
  const std::array<core::ConstImageView<std::uint8_t>, 2> keep = {keep_[0].cview(),
                                                                  keep_[1].cview()};
  // The measurement computed this step has I0 = the frame of call calls_ − 2.
  const bool dump_now = dump_ && calls_ - 2 >= dump_first_ && calls_ - 2 <= dump_last_;
  const auto out = pipe_->step(
      frames,
      dump_now ? std::span<pipe_emu::StageImages>(stages_) : std::span<pipe_emu::StageImages>{},
      keep);
  if (dump_now && pipe_->computed_cycle_captured() >= 0) {
    dump_->write(pipe_->computed_cycle_captured(), stages_);
    ++dumped_;
  }
  ++calls_;
  if (out.size() != 2) return std::nullopt;

  StereoCentroids sc;
  const core::Cycles captured = out[0].cycle_captured;  // both cameras: the same cycle
  sc.capture_tick = first_tick_ + core::cycles_to_ticks(captured);
  sc.measurement_tick =
      sc.capture_tick + pipe_emu::measurement_offset_ticks(vision_.pipe.temporal_pair);
  for (pipe_emu::CameraMeasurement m : out) {
    const std::size_t c = static_cast<std::size_t>(m.camera);
    if (!overrides_.empty()) {  // a repaired measurement (repair_measurements)
      Override& o = overrides_[static_cast<std::size_t>(captured) % overrides_.size()][c];
      if (o.captured == captured) {
        m.valid = o.valid;
        m.count = o.count;
        m.cx_px = o.cx_px;
        m.cy_px = o.cy_px;
        o.captured = -1;
      }
    }
    sc.pixels[c] = m.count;
    if (m.valid && m.count >= vision_.min_pixels) sc.uv[c] = Vec2(m.cx_px, m.cy_px);
  }
  return sc;
}

}  // namespace trackgrasp::sim

namespace trackgrasp::sim {
namespace {

using core::YamlFields;
using core::YamlReader;

YAML::Node field(const YamlFields& f, const char* k) {
  const auto it = f.find(k);
  return it == f.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
}

/// A named choice: sets `out` to the value of the name `f[key]` holds, if present.
template <class E>
void choice(const YamlReader& r, const YamlFields& f, const std::string& sec, const char* key,
            std::initializer_list<std::pair<const char*, E>> options, E& out) {
  if (const YAML::Node v = field(f, key); v.IsDefined())
    out = r.one_of<E>(v, sec + "." + key, options);
}

void read_pipe(const YamlReader& r, const YAML::Node& n, pipe_emu::PipeParams& p) {
  using namespace pipe_emu;
  const std::string s = "vision.pipe";
  const YamlFields f = r.mapping(n, s,
                                 {"profile", "smooth", "border", "temporal", "gradient_shift",
                                  "lut_gain", "threshold", "it_floor"});
  choice<Profile>(r, f, s, "profile", {{"pipe1993", Profile::kPipe1993}, {"wide", Profile::kWide}},
                  p.profile);
  choice<SmoothKernel>(r, f, s, "smooth",
                       {{"3x3", SmoothKernel::kBinomial3x3}, {"5x5", SmoothKernel::kBinomial5x5}},
                       p.smooth_kernel);
  choice<Border>(r, f, s, "border", {{"replicate", Border::kReplicate}, {"zero", Border::kZero}},
                 p.border);
  choice<TemporalPair>(r, f, s, "temporal",
                       {{"I0-I1", TemporalPair::kI0I1},
                        {"I1-I2", TemporalPair::kI1I2},
                        {"I0-I2", TemporalPair::kI0I2}},
                       p.temporal_pair);
  if (const YAML::Node v = field(f, "gradient_shift"); v.IsDefined())
    p.gradient_shift = static_cast<int>(r.integer(v, s + ".gradient_shift", 0, 8));
  if (const YAML::Node v = field(f, "lut_gain"); v.IsDefined())
    p.lut_gain = static_cast<int>(r.integer(v, s + ".lut_gain", 1, 255));
  if (const YAML::Node v = field(f, "threshold"); v.IsDefined())
    p.threshold = static_cast<int>(r.integer(v, s + ".threshold", 0, 256));
  if (const YAML::Node v = field(f, "it_floor"); v.IsDefined())
    p.it_floor = static_cast<int>(r.integer(v, s + ".it_floor", 0, 255));
}

}  // namespace

void read_render_vision_params(const YamlReader& r, const YAML::Node& section,
                               RenderVisionParams& p) {
  const std::string s = "vision";
  if (section.IsMap() && section["ego_render"])
    r.fail("vision.ego_render",
           "moved to oracle.ego_render (an oracle: the simulator's renderer; docs/host.md)");
  const YamlFields f = r.mapping(
      section, s,
      {"sensor", "pipe", "backend", "ego_threshold_grey", "ego_dilate_px", "window_radius_m",
       "window_half_length_m", "min_pixels", "render_window", "render_window_slack_px"});
  if (const YAML::Node n = field(f, "sensor"); n.IsDefined()) {
    const std::string ss = s + ".sensor";
    const YamlFields g = r.mapping(n, ss, {"noise_sigma_grey", "gain_flicker", "seed"});
    r.non_negative(g, ss, "noise_sigma_grey", p.sensor.noise_sigma_grey);
    r.non_negative(g, ss, "gain_flicker", p.sensor.gain_flicker);
    if (const YAML::Node v = field(g, "seed"); v.IsDefined())
      p.sensor.seed = static_cast<std::uint64_t>(
          r.integer(v, ss + ".seed", 0, std::numeric_limits<std::int64_t>::max()));
  }
  read_pipe(r, field(f, "pipe"), p.pipe);
  choice<pipe_emu::BackendKind>(r, f, s, "backend",
                                {{"scalar", pipe_emu::BackendKind::kScalar},
                                 {"simd", pipe_emu::BackendKind::kSimd},
                                 {"fused", pipe_emu::BackendKind::kFused}},
                                p.backend);
  if (const YAML::Node v = field(f, "ego_threshold_grey"); v.IsDefined())
    p.ego_threshold_grey = static_cast<int>(r.integer(v, s + ".ego_threshold_grey", 0, 255));
  if (const YAML::Node v = field(f, "ego_dilate_px"); v.IsDefined())
    p.ego_dilate_px = static_cast<int>(r.integer(v, s + ".ego_dilate_px", 0, 16));
  r.non_negative(f, s, "window_radius_m", p.window_radius_m);
  r.non_negative(f, s, "window_half_length_m", p.window_half_length_m);
  if (const YAML::Node v = field(f, "min_pixels"); v.IsDefined())
    p.min_pixels = static_cast<int>(r.integer(v, s + ".min_pixels", 1, 65536));
  if (const YAML::Node v = field(f, "render_window"); v.IsDefined())
    p.render_window = r.boolean(v, s + ".render_window");
  if (const YAML::Node v = field(f, "render_window_slack_px"); v.IsDefined())
    p.render_window_slack_px = static_cast<int>(r.integer(v, s + ".render_window_slack_px", 0, 64));
  try {
    p.validate();
  } catch (const core::Error& e) {
    r.fail(s + "." + e.field(), e.expected());
  }
}

RenderVisionParams load_render_vision_params(const std::filesystem::path& scenario_file) {
  const YamlReader r(scenario_file);
  RenderVisionParams p = default_render_vision_params();
  read_render_vision_params(r, r.section(r.load(), "vision"), p);
  return p;
}

void RenderCentroidSource::set_stage_dump(const std::filesystem::path& dir, std::int64_t first,
                                          std::int64_t last) {
  if (first < 0 || last < first)
    throw core::Error("--dump-cycles", std::to_string(first) + ":" + std::to_string(last),
                      "A:B with 0 <= A <= B");
  dump_ = std::make_unique<pipe_emu::StageDumpWriter>(dir, vision_.pipe, pipe_->width(),
                                                      pipe_->height(), 2);
  stages_.clear();
  for (int c = 0; c < 2; ++c) stages_.emplace_back(vision_.pipe, pipe_->width(), pipe_->height());
  dump_first_ = first;
  dump_last_ = last;
}

}  // namespace trackgrasp::sim
