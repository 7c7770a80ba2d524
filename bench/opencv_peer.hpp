#pragma once
// The OpenCV peer: the PIPE's stages 1–12 composed of stock OpenCV calls, the yardstick of the
// benchmark's "ratio to OpenCV" (DESIGN §9).
//
// It computes the same *kind* of result as pipe_emu — a per-camera centroid of the pixels whose
// normal flow passes the threshold — with the calls a vision engineer would reach for, each on
// pre-allocated cv::Mat outputs (OpenCV reuses a destination of the right size and type).
// Where OpenCV offers several calls, the peer uses the fastest that computes the stage (on the
// development machine: spatialGradient over two Sobel calls, a ring-kernel dilate over a
// boxFilter neighbour count or a hit-or-miss transform):
//
//   stage                 ours (kernels.hpp)                 peer
//   1  digitize           copy                               Mat::copyTo
//   2  smooth             binomial 3x3 (5x5) /16 (/256)      GaussianBlur ksize 3 (5), sigma 0
//   4  temporal           |I0 − I1|                          absdiff
//   5  spatial            Sobel, sign·min(255, |G| >> 2)     spatialGradient (Sobel dx, dy, CV_16S)
//   6  denominator        sat8(|Ix| + |Iy|)                  convertScaleAbs(G, 2^-shift) x2, add
//   7  LUT                sat8(round(K·It/D)), D = 0 → 0     divide(It, D, V, K) (same rule)
//   8  threshold          V ≥ T → 255                        compare(V, T, CMP_GE)
//   9  isolated           clear pixels with no 8-neighbour   dilate with the 8-neighbour ring
//                                                            (constant-0 border), bitwise_and
//   10–12 ramp-AND, histogram, centroid                      moments(mask, binary) m10/m00, m01/m00
//
// Not bit-identical, on purpose (it is the library's idea of these operations, not ours):
// convertScaleAbs rounds |G|/4 where we truncate, divide rounds half to even where the LUT
// rounds half up, and moments counts column / row 0, which our histograms put in the ignored
// bin 0. tests/bench/opencv_peer_test.cpp checks that the centroids agree within a few pixels.
//
// Threads: the peer never calls cv::setNumThreads; the benchmark sets it (1 for the
// one-thread comparison, 2 for the two-thread one) before timing.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::bench {

/// A cv::Mat header over `view`'s pixels (no copy; stride kept). The Mat must not outlive the
/// storage, and for the const overload it must only be read.
cv::Mat as_mat(core::ConstImageView<std::uint8_t> view);
cv::Mat as_mat(core::ImageView<std::uint8_t> view);

namespace opencv_peer {
// One stage each, on single-channel 8-bit images of one size; outputs are allocated by OpenCV
// on first use and reused afterwards.
void digitize(const cv::Mat& captured, cv::Mat& out);
void smooth(const cv::Mat& in, cv::Mat& out, const pipe_emu::PipeParams& params);
void temporal(const cv::Mat& a, const cv::Mat& b, cv::Mat& it);
void spatial(const cv::Mat& i1, cv::Mat& gx, cv::Mat& gy, const pipe_emu::PipeParams& params);
/// `ax`, `ay` are |G|·2^-shift as u8 (work buffers); `d` is their saturating sum.
void denominator(const cv::Mat& gx, const cv::Mat& gy, cv::Mat& ax, cv::Mat& ay, cv::Mat& d,
                 const pipe_emu::PipeParams& params);
void lut(const cv::Mat& it, const cv::Mat& d, cv::Mat& v, const pipe_emu::PipeParams& params);
void threshold(const cv::Mat& v, cv::Mat& m, const pipe_emu::PipeParams& params);
/// `neighbours` is a work buffer (255 where some 8-neighbour is set).
void isolated(const cv::Mat& m, cv::Mat& neighbours, cv::Mat& out);
/// Stages 10–12: centroid of the non-zero pixels of `mask`; invalid when there are none.
pipe_emu::Centroid centroid(const cv::Mat& mask);
}  // namespace opencv_peer

/// One camera's whole peer pipeline, the counterpart of one camera of PipeEmulator: a frame in
/// per cycle, and once three are buffered a centroid of the newest three (I0 = the oldest).
/// There is no delay line: the benchmark times work, not latency.
class OpenCvPeer {
 public:
  OpenCvPeer(const pipe_emu::PipeParams& params, int width, int height);
  // Movable, not copyable: a cv::Mat copy would share the buffers.
  OpenCvPeer(OpenCvPeer&&) = default;
  OpenCvPeer& operator=(OpenCvPeer&&) = default;
  /// Stages 1–2 on a new frame (into the 3-frame buffer).
  void ingest(core::ConstImageView<std::uint8_t> captured);
  /// True once three frames have been ingested.
  bool ready() const { return ingested_ >= 3; }
  /// Stages 4–12 on the buffered frames; requires ready().
  pipe_emu::Centroid measure();
  /// The isolated-pixel mask of the last measure() (stage 9), for tests.
  const cv::Mat& mask() const { return iso_; }

 private:
  pipe_emu::PipeParams params_;
  std::array<cv::Mat, 3> digitized_, smoothed_;  // slot = ingest count mod 3
  long ingested_ = 0;
  cv::Mat it_, gx_, gy_, ax_, ay_, d_, v_, m_, nb_, iso_;
};

}  // namespace trackgrasp::bench
