#pragma once
// Counting pixels of a colour in a plot or a frame (tests that look at what was drawn).
#include <cstdlib>
#include <opencv2/core.hpp>

namespace trackgrasp::testing {

/// The pixels of a BGR image within `tolerance` grey levels per channel of the RGB colour
/// (r, g, b), 0..255 each.
inline int pixels_near(const cv::Mat& bgr, int r, int g, int b, int tolerance) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - r) <= tolerance && std::abs(p[1] - g) <= tolerance &&
           std::abs(p[0] - b) <= tolerance;
    }
  return n;
}

}  // namespace trackgrasp::testing
