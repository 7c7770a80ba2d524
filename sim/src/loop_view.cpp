// The loop's video and live view (loop_view.hpp).
#include "loop_view.hpp"

#include <cstdio>
#include <cstdlib>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim::detail {

using core::Vec3;

namespace {
constexpr const char* kWindow = "trackgrasp sim";
constexpr std::size_t kTrailCycles = 1800;      // 30 s of history in the XY plot
constexpr std::uint64_t kViewEveryCycles = 30;  // 500 ms of sim time
constexpr int kXyPanelPx = 256;
constexpr int kBandPx = 15;  // height of the dark bands under the header and the legend

// The overlay's marks, one function each, so that the legend draws what the views draw.
const cv::Scalar kTrueCentre(255, 255, 255), kCentroid(0, 220, 0), kPrediction(0, 0, 255),
    kSetpoint(0, 220, 255), kBandText(255, 255, 255);
void mark_true_centre(cv::Mat& m, cv::Point p) { cv::circle(m, p, 2, kTrueCentre, cv::FILLED); }
void mark_centroid(cv::Mat& m, cv::Point p) {
  cv::drawMarker(m, p, kCentroid, cv::MARKER_CROSS, 9, 1);
}
void mark_prediction(cv::Mat& m, cv::Point p) { cv::circle(m, p, 4, kPrediction, 1); }
void mark_setpoint(cv::Mat& m, cv::Point p) { cv::circle(m, p, 3, kSetpoint, cv::FILLED); }

/// Darkens a band of `m` (to 30 %) so that the text on it reads on any background.
void dark_band(cv::Mat& m, cv::Rect band) {
  band &= cv::Rect(0, 0, m.cols, m.rows);
  cv::Mat roi = m(band);
  roi.convertTo(roi, -1, 0.3, 0.0);
}

void band_text(cv::Mat& m, const char* text, cv::Point at) {
  cv::putText(m, text, at, cv::FONT_HERSHEY_PLAIN, 0.8, kBandText, 1, cv::LINE_AA);
}

/// The legend along the bottom of the views: each mark as drawn, then its meaning.
void draw_legend(cv::Mat& m) {
  const int y = m.rows - kBandPx / 2 - 1;
  dark_band(m, cv::Rect(0, m.rows - kBandPx, m.cols, kBandPx));
  int x = 8;
  const auto item = [&](void (*mark)(cv::Mat&, cv::Point), const char* text) {
    mark(m, cv::Point(x, y));
    band_text(m, text, cv::Point(x + 8, y + 4));
    int baseline = 0;
    x += 22 + cv::getTextSize(text, cv::FONT_HERSHEY_PLAIN, 0.8, 1, &baseline).width;
  };
  item(mark_true_centre, "true centre");
  item(mark_centroid, "centroid (t - 0.25 s)");
  item(mark_prediction, "prediction");
  item(mark_setpoint, "set point");
}
}  // namespace

struct LoopView::Canvas {
  cv::Mat views;   // both cameras side by side, BGR
  cv::Mat xy;      // the XY panel
  cv::Mat window;  // views | xy
};

LoopView::LoopView(const ArmRunConfig& c, const world::Track& track, const core::StereoRig& rig)
    : c_(c), track_(track), rig_(rig), window_(c.view), canvas_(std::make_unique<Canvas>()) {
  if (window_) {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0')
      throw core::Error("--view", "DISPLAY", "a display (none is set: run under xvfb-run -a)");
  }
  const int w = rig.cameras[0].width + rig.cameras[1].width;
  const int h = std::max(rig.cameras[0].height, rig.cameras[1].height);
  canvas_->views = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  canvas_->xy = cv::Mat(h, kXyPanelPx, CV_8UC3, cv::Scalar(255, 255, 255));
  if (!c.video_path.empty())
    video_ = std::make_unique<render::AtomicVideo>(c.video_path, w, h, /*colour=*/true);
}

LoopView::~LoopView() {
  if (window_) cv::destroyAllWindows();
}

void LoopView::cycle(core::Ticks t, const world::WorldState& w, const host::HostCycleLog* host,
                     const std::string& state, const Vec3& setpoint_W,
                     const std::array<core::ConstImageView<std::uint8_t>, 2>* frames) {
  std::array<core::ConstImageView<std::uint8_t>, 2> views;
  if (frames) {
    views = *frames;
  } else {
    if (!renderer_) {
      renderer_ = std::make_unique<render::Renderer>(c_.world, rig_, c_.render);
      for (int i = 0; i < 2; ++i)
        own_[static_cast<std::size_t>(i)] =
            core::Plane<std::uint8_t>(rig_.cameras[static_cast<std::size_t>(i)].width,
                                      rig_.cameras[static_cast<std::size_t>(i)].height);
    }
    renderer_->render_stereo(w, static_cast<std::int64_t>(t / core::kTicksPerCycle), own_[0].view(),
                             own_[1].view());
    views = {own_[0].cview(), own_[1].cview()};
  }
  frames_ = views;
  Trail tr;
  tr.train = w.train.X_WTrain.translation();
  tr.tool = w.arm.X_WT.translation();
  tr.setpoint = setpoint_W;
  if (host && host->measurement_W) tr.measured = *host->measurement_W;
  trail_.push_back(tr);
  if (trail_.size() > kTrailCycles) trail_.pop_front();

  const Vec3 centre = w.train.X_WTrain * Vec3(0, 0, 0.5 * c_.world.train.height_m);
  int x0 = 0;
  char text[96];
  for (int i = 0; i < 2; ++i) {
    const core::PinholeCamera& cam = rig_.cameras[static_cast<std::size_t>(i)];
    const auto& v = views[static_cast<std::size_t>(i)];
    const cv::Mat grey(v.height, v.width, CV_8UC1, const_cast<std::uint8_t*>(v.data),
                       static_cast<std::size_t>(v.stride_bytes));
    cv::Mat roi = canvas_->views(cv::Rect(x0, 0, v.width, v.height));
    cv::cvtColor(grey, roi, cv::COLOR_GRAY2BGR);
    const auto at = [&](const Vec3& p, cv::Point& out) {
      core::Vec2 uv;
      if (!cam.project(p, uv, true)) return false;
      out = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
      return true;
    };
    cv::Point p;
    if (at(centre, p)) mark_true_centre(roi, p);
    if (host && host->uv[static_cast<std::size_t>(i)]) {  // the readout (captured 0.25 s ago)
      const core::Vec2& uv = *host->uv[static_cast<std::size_t>(i)];
      mark_centroid(roi, cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y())));
    }
    if (host && host->sent && at(host->predicted_W + Vec3(0, 0, 0.5 * c_.world.train.height_m), p))
      mark_prediction(roi, p);
    if (at(setpoint_W, p)) mark_setpoint(roi, p);
    dark_band(roi, cv::Rect(0, 0, roi.cols, kBandPx));
    std::snprintf(text, sizeof text, "cam %d  t %.2f s  %s", i, core::ticks_to_seconds(t),
                  state.c_str());
    band_text(roi, text, cv::Point(4, 11));
    x0 += v.width;
  }
  draw_legend(canvas_->views);
  if (video_) video_->write(canvas_->views);
  if (!c_.snapshot_dir.empty() && state != last_state_) snapshot(state);
  ++cycles_;
  if (window_ && cycles_ % kViewEveryCycles == 1) {
    draw_xy();
    cv::hconcat(canvas_->views, canvas_->xy, canvas_->window);
    cv::imshow(kWindow, canvas_->window);
    cv::waitKey(1);
  }
}

void LoopView::draw_xy() {
  cv::Mat& m = canvas_->xy;
  m.setTo(cv::Scalar(255, 255, 255));
  const Vec3 c = c_.world.track.centre_W;
  const double span = 2.2 * (0.5 * c_.world.track.straight_m + c_.world.track.radius_m);
  const double scale = (kXyPanelPx - 16) / span;
  const auto px = [&](const Vec3& p) {
    return cv::Point(static_cast<int>(kXyPanelPx / 2 + scale * (p.y() - c.y())),
                     static_cast<int>(m.rows / 2 + scale * (p.x() - c.x())));
  };
  std::vector<cv::Point> path;
  for (int i = 0; i <= 200; ++i) path.push_back(px(track_.at(track_.length_m() * i / 200.0).p_W));
  cv::polylines(m, path, false, cv::Scalar(190, 190, 190), 5);
  for (const Trail& tr : trail_) {
    if (tr.measured) cv::circle(m, px(*tr.measured), 1, cv::Scalar(0, 160, 0), cv::FILLED);
    cv::circle(m, px(tr.setpoint), 0, cv::Scalar(0, 0, 220), cv::FILLED);
    cv::circle(m, px(tr.tool), 0, cv::Scalar(200, 80, 0), cv::FILLED);
  }
  if (!trail_.empty()) cv::circle(m, px(trail_.back().train), 4, cv::Scalar(0, 0, 0), 2);
  cv::putText(m, "XY (y right, x down)", cv::Point(4, 12), cv::FONT_HERSHEY_PLAIN, 0.8,
              cv::Scalar(0, 0, 0), 1);
}

void LoopView::snapshot(const std::string& state) {
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", canvas_->views, png))
    throw core::Error(c_.snapshot_dir.string(), "--snapshots", "a PNG encoder (OpenCV imgcodecs)");
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%02d_%s.png", snapshots_++, state.c_str());
  core::write_file_atomically(c_.snapshot_dir / name, png);
  last_state_ = state;
}

void LoopView::finish() {
  if (video_) video_->commit();
  if (window_) cv::destroyAllWindows();
  window_ = false;
}

}  // namespace trackgrasp::sim::detail
