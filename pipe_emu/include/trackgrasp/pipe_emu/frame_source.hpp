#pragma once
// Where a camera's frames come from: a video file, a sorted list of image files, or the
// built-in synthetic scene. Every source delivers 8-bit grey frames of the size the caller asks for
// (colour is converted with OpenCV's BGR→grey weights, other sizes are resized with INTER_AREA).
//
//     auto cam0 = open_video("vtest.avi");      // throws core::Error naming the file
//     core::Plane<std::uint8_t> frame(256, 256);
//     while (cam0->next(frame.view())) { ... }
//
// Opening checks what can be checked up front — the file exists, it decodes, the glob matches —
// so that a command fails before it writes anything.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Writes the next frame into `out`, converted to grey and resized to out's size. False at the
  /// end of input. Throws core::Error when an input that was there cannot be read.
  virtual bool next(core::ImageView<std::uint8_t> out) = 0;
  /// What the frames come from, for logs ("video vtest.avi", "12 frames 'left*.jpg'").
  virtual std::string describe() const = 0;
};

/// Anything cv::VideoCapture reads. Throws core::Error(path, ...) when the file is missing,
/// cannot be opened, or no frame decodes. A decode failure later ends the stream.
std::unique_ptr<FrameSource> open_video(const std::filesystem::path& path);

/// Image files matching a shell glob (`*`, `?`, `[...]`), in sorted order. Throws core::Error
/// naming the pattern when nothing matches, and naming the file when one does not decode.
std::unique_ptr<FrameSource> open_frames(const std::string& glob_pattern);

/// The synthetic scene; renders cycle 0, 1, 2, ... and never ends.
std::unique_ptr<FrameSource> open_synthetic(const SyntheticSceneParams& params);

}  // namespace trackgrasp::pipe_emu
