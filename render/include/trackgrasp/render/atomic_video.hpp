#pragma once
// An MJPG .avi written under a temporary name and renamed into place by commit(): a run that
// fails or is interrupted leaves no half-written video (removed by the destructor).
#include <filesystem>
#include <memory>

namespace cv {
class Mat;
}

namespace trackgrasp::render {

class AtomicVideo {
 public:
  /// Throws core::Error("--video", target, ...) when OpenCV cannot open the writer.
  AtomicVideo(std::filesystem::path target, int width, int height, bool colour, double fps = 60.0);
  AtomicVideo(const AtomicVideo&) = delete;
  AtomicVideo& operator=(const AtomicVideo&) = delete;
  ~AtomicVideo();
  /// A frame of the constructor's size: CV_8UC1 (grey) or CV_8UC3 (BGR, colour).
  void write(const cv::Mat& frame);
  void commit();
  const std::filesystem::path& target() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trackgrasp::render
