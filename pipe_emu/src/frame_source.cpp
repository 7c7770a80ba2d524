#include "trackgrasp/pipe_emu/frame_source.hpp"

#include <algorithm>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/glob.hpp"

namespace trackgrasp::pipe_emu {
namespace {

using core::Error;

// Converts any OpenCV image to grey and fits it into `out` without allocating `out`.
void to_grey_frame(const cv::Mat& src, cv::Mat& grey_scratch, core::ImageView<std::uint8_t> out) {
  const cv::Mat* grey = &src;
  if (src.channels() == 3) {
    cv::cvtColor(src, grey_scratch, cv::COLOR_BGR2GRAY);
    grey = &grey_scratch;
  } else if (src.channels() == 4) {
    cv::cvtColor(src, grey_scratch, cv::COLOR_BGRA2GRAY);
    grey = &grey_scratch;
  }
  cv::Mat dst(out.height, out.width, CV_8UC1, out.data, static_cast<std::size_t>(out.stride_bytes));
  if (grey->cols == out.width && grey->rows == out.height) {
    grey->copyTo(dst);
  } else {
    cv::resize(*grey, dst, dst.size(), 0, 0, cv::INTER_AREA);
  }
}

class VideoSource final : public FrameSource {
 public:
  explicit VideoSource(const std::filesystem::path& path) : path_(path) {
    if (!std::filesystem::exists(path)) throw Error(path.string(), "", "no such file");
    // OpenCV logs every backend it tries and fails with (GStreamer, image sequences) to stderr;
    // a bad file must give our one-line error only, so its logging is silenced while opening.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    // The file backends only: CAP_ANY would also probe the camera backends (FireWire, V4L2),
    // which have no business with a path and leak (libdc1394 → libusb, 22 KB, under ASan).
    const bool opened = cap_.open(path.string(), cv::CAP_FFMPEG) ||
                        cap_.open(path.string(), cv::CAP_GSTREAMER) ||
                        cap_.open(path.string(), cv::CAP_IMAGES);
    cv::utils::logging::setLogLevel(level);
    if (!opened || !cap_.isOpened())
      throw Error(path.string(), "",
                  "cannot open as a video (expected a file OpenCV's VideoCapture reads)");
    // Decode the first frame now: a file that opens but never decodes is corrupt.
    if (!cap_.read(first_) || first_.empty())
      throw Error(path.string(), "", "no frame decodes (corrupt or empty video)");
    if (first_.depth() != CV_8U) throw Error(path.string(), "", "expected 8-bit frames");
  }
  bool next(core::ImageView<std::uint8_t> out) override {
    if (!first_.empty()) {
      to_grey_frame(first_, grey_, out);
      first_.release();
      return true;
    }
    if (!cap_.read(frame_) || frame_.empty()) return false;
    to_grey_frame(frame_, grey_, out);
    return true;
  }
  std::string describe() const override { return "video " + path_.string(); }

 private:
  std::filesystem::path path_;
  cv::VideoCapture cap_;
  cv::Mat first_, frame_, grey_;
};

class FilesSource final : public FrameSource {
 public:
  FilesSource(std::string pattern, std::vector<std::filesystem::path> files)
      : pattern_(std::move(pattern)), files_(std::move(files)) {}
  bool next(core::ImageView<std::uint8_t> out) override {
    if (index_ >= files_.size()) return false;
    const auto& f = files_[index_++];
    frame_ = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    if (frame_.empty()) throw Error(f.string(), "", "cannot decode as an image");
    if (frame_.depth() != CV_8U) throw Error(f.string(), "", "expected an 8-bit image");
    to_grey_frame(frame_, grey_, out);
    return true;
  }
  std::string describe() const override {
    return std::to_string(files_.size()) + " frames '" + pattern_ + "'";
  }

 private:
  std::string pattern_;
  std::vector<std::filesystem::path> files_;
  std::size_t index_ = 0;
  cv::Mat frame_, grey_;
};

class SyntheticSource final : public FrameSource {
 public:
  explicit SyntheticSource(const SyntheticSceneParams& p) : scene_(p) {}
  bool next(core::ImageView<std::uint8_t> out) override {
    scene_.render(cycle_++, out);
    return true;
  }
  std::string describe() const override { return "synthetic scene (textured block)"; }

 private:
  SyntheticScene scene_;
  core::Cycles cycle_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_video(const std::filesystem::path& path) {
  return std::make_unique<VideoSource>(path);
}

std::unique_ptr<FrameSource> open_frames(const std::string& glob_pattern) {
  auto files = core::expand_glob(glob_pattern);
  if (files.empty()) throw Error(glob_pattern, "", "the glob matches no file");
  // Check the first file now so that a bad list fails before any output is written.
  const cv::Mat probe = cv::imread(files.front().string(), cv::IMREAD_UNCHANGED);
  if (probe.empty()) throw Error(files.front().string(), "", "cannot decode as an image");
  return std::make_unique<FilesSource>(glob_pattern, std::move(files));
}

std::unique_ptr<FrameSource> open_synthetic(const SyntheticSceneParams& params) {
  return std::make_unique<SyntheticSource>(params);
}

}  // namespace trackgrasp::pipe_emu
