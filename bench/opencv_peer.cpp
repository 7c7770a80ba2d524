#include "bench/opencv_peer.hpp"

#include <opencv2/imgproc.hpp>

namespace trackgrasp::bench {

using pipe_emu::PipeParams;

cv::Mat as_mat(core::ConstImageView<std::uint8_t> view) {
  // cv::Mat has no const-pixel header type; callers only read through this one (see header).
  return cv::Mat(view.height, view.width, CV_8UC1, const_cast<std::uint8_t*>(view.data),
                 static_cast<std::size_t>(view.stride_bytes));
}

cv::Mat as_mat(core::ImageView<std::uint8_t> view) {
  return cv::Mat(view.height, view.width, CV_8UC1, view.data,
                 static_cast<std::size_t>(view.stride_bytes));
}

namespace opencv_peer {
namespace {

int cv_border(pipe_emu::Border b) {
  return b == pipe_emu::Border::kZero ? cv::BORDER_CONSTANT : cv::BORDER_REPLICATE;
}

// Stage 9's neighbourhood: the eight neighbours, not the pixel itself.
const cv::Mat& ring_kernel() {
  static const cv::Mat kRing = [] {
    cv::Mat k = cv::Mat::ones(3, 3, CV_8UC1);
    k.at<std::uint8_t>(1, 1) = 0;
    return k;
  }();
  return kRing;
}

}  // namespace

void digitize(const cv::Mat& captured, cv::Mat& out) { captured.copyTo(out); }

void smooth(const cv::Mat& in, cv::Mat& out, const PipeParams& params) {
  // sigma 0 with ksize 3 / 5 selects OpenCV's fixed binomial kernels [1 2 1]/4, [1 4 6 4 1]/16.
  const int k = params.smooth_kernel == pipe_emu::SmoothKernel::kBinomial5x5 ? 5 : 3;
  cv::GaussianBlur(in, out, cv::Size(k, k), 0.0, 0.0, cv_border(params.border));
}

void temporal(const cv::Mat& a, const cv::Mat& b, cv::Mat& it) { cv::absdiff(a, b, it); }

void spatial(const cv::Mat& i1, cv::Mat& gx, cv::Mat& gy, const PipeParams& params) {
  // spatialGradient is both 3x3 Sobels in one pass (bit-identical to two cv::Sobel calls and
  // twice as fast on the development machine), so it is the fair peer; it knows only the
  // replicate-type borders, so a zero border takes the two calls.
  if (params.border == pipe_emu::Border::kReplicate) {
    cv::spatialGradient(i1, gx, gy, 3, cv::BORDER_REPLICATE);
    return;
  }
  cv::Sobel(i1, gx, CV_16S, 1, 0, 3, 1.0, 0.0, cv::BORDER_CONSTANT);
  cv::Sobel(i1, gy, CV_16S, 0, 1, 3, 1.0, 0.0, cv::BORDER_CONSTANT);
}

void denominator(const cv::Mat& gx, const cv::Mat& gy, cv::Mat& ax, cv::Mat& ay, cv::Mat& d,
                 const PipeParams& params) {
  const double scale = 1.0 / static_cast<double>(1 << params.gradient_shift);
  cv::convertScaleAbs(gx, ax, scale);
  cv::convertScaleAbs(gy, ay, scale);
  cv::add(ax, ay, d);  // 8-bit add saturates, as stage 6 does
}

void lut(const cv::Mat& it, const cv::Mat& d, cv::Mat& v, const PipeParams& params) {
  // V = K·It / D rounded and saturated, 0 where D = 0: OpenCV's integer divide rule.
  cv::divide(it, d, v, static_cast<double>(params.lut_gain));
}

void threshold(const cv::Mat& v, cv::Mat& m, const PipeParams& params) {
  cv::compare(v, cv::Scalar::all(params.threshold), m, cv::CMP_GE);
}

void isolated(const cv::Mat& m, cv::Mat& neighbours, cv::Mat& out) {
  // A constant-0 border: outside the image counts as clear (DESIGN §4, stage 9).
  cv::dilate(m, neighbours, ring_kernel(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar::all(0));
  cv::bitwise_and(m, neighbours, out);
}

pipe_emu::Centroid centroid(const cv::Mat& mask) {
  const cv::Moments mo = cv::moments(mask, true);
  pipe_emu::Centroid c;
  c.count = static_cast<std::int64_t>(mo.m00);
  if (mo.m00 <= 0.0) return c;
  c.valid = true;
  c.cx_px = mo.m10 / mo.m00;
  c.cy_px = mo.m01 / mo.m00;
  return c;
}

}  // namespace opencv_peer

OpenCvPeer::OpenCvPeer(const PipeParams& params, int width, int height) : params_(params) {
  for (auto* ring : {&digitized_, &smoothed_})
    for (auto& m : *ring) m.create(height, width, CV_8UC1);
}

void OpenCvPeer::ingest(core::ConstImageView<std::uint8_t> captured) {
  const auto slot = static_cast<std::size_t>(ingested_ % 3);
  opencv_peer::digitize(as_mat(captured), digitized_[slot]);
  opencv_peer::smooth(digitized_[slot], smoothed_[slot], params_);
  ++ingested_;
}

pipe_emu::Centroid OpenCvPeer::measure() {
  namespace p = opencv_peer;
  // The newest frame is slot (ingested − 1) mod 3; I0 is two older.
  const auto slot = [this](long age) {
    return static_cast<std::size_t>((ingested_ - 1 - age) % 3);
  };
  const cv::Mat& i0 = smoothed_[slot(2)];
  const cv::Mat& i1 = smoothed_[slot(1)];
  const cv::Mat& i2 = smoothed_[slot(0)];
  switch (params_.temporal_pair) {
    case pipe_emu::TemporalPair::kI0I1:
      p::temporal(i0, i1, it_);
      break;
    case pipe_emu::TemporalPair::kI1I2:
      p::temporal(i1, i2, it_);
      break;
    case pipe_emu::TemporalPair::kI0I2:
      p::temporal(i0, i2, it_);
      break;
  }
  p::spatial(i1, gx_, gy_, params_);
  p::denominator(gx_, gy_, ax_, ay_, d_, params_);
  p::lut(it_, d_, v_, params_);
  p::threshold(v_, m_, params_);
  p::isolated(m_, nb_, iso_);
  return p::centroid(iso_);
}

}  // namespace trackgrasp::bench
