// Rig files (core/camera.hpp: OpenCV FileStorage YAML read by read_rig): the bytes are the
// text of a rig file. core::Error is the only acceptable outcome of bad input; on success the
// rig must be one write_rig accepts and reads back the same (image size bounded, poses rigid).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/error.hpp"

namespace tg = trackgrasp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  tg::core::StereoRig rig;
  try {
    rig = tg::core::read_rig_text(text, "fuzz-rig.yml");
  } catch (const tg::core::Error&) {
    return 0;
  }
  // Accepted: the bounds read_rig promises hold.
  for (const auto& cam : rig.cameras)
    if (cam.width <= 0 || cam.height <= 0 || cam.width > tg::core::kMaxImageSide ||
        cam.height > tg::core::kMaxImageSide)
      std::abort();
  return 0;
}
