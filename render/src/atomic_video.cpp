// AtomicVideo (atomic_video.hpp).
#include "trackgrasp/render/atomic_video.hpp"

#include <unistd.h>

#include <opencv2/videoio.hpp>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {

namespace fs = std::filesystem;

struct AtomicVideo::Impl {
  fs::path target, temp;
  cv::VideoWriter writer;
  bool committed = false;
};

AtomicVideo::AtomicVideo(fs::path target, int width, int height, bool colour, double fps)
    : impl_(std::make_unique<Impl>()) {
  impl_->target = std::move(target);
  // The temporary ends in .avi so that OpenCV picks the container.
  impl_->temp = impl_->target.string() + ".tmp." + std::to_string(::getpid()) + ".avi";
  impl_->writer.open(impl_->temp.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                     cv::Size(width, height), colour);
  if (!impl_->writer.isOpened())
    throw core::Error("--video", impl_->target.string(),
                      "cannot open an MJPG video writer (expected OpenCV's videoio)");
}

AtomicVideo::~AtomicVideo() {
  if (impl_->committed) return;
  impl_->writer.release();
  std::error_code ec;
  fs::remove(impl_->temp, ec);
}

void AtomicVideo::write(const cv::Mat& frame) { impl_->writer.write(frame); }

void AtomicVideo::commit() {
  impl_->writer.release();
  std::error_code ec;
  fs::rename(impl_->temp, impl_->target, ec);
  if (ec)
    throw core::Error(impl_->target.string(), "",
                      "cannot move the video into place: " + ec.message());
  impl_->committed = true;
}

const fs::path& AtomicVideo::target() const { return impl_->target; }

}  // namespace trackgrasp::render
