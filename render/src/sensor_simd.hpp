#pragma once
// Private to render/: the sensor's noisy pixels, many at a time (sensor_simd.cpp, Highway,
// chosen at run time), exactly the scalar formula of sensor.cpp.
#include <cstdint>

namespace trackgrasp::render::detail {

/// One row's run of pixels of a noisy frame, from a group of four's first pixel on.
struct NoisyRun {
  std::uint8_t* pixels = nullptr;  // the run's first pixel (a group's first)
  int count = 0;                   // pixels in the run (the last group may be partial)
  std::uint64_t key = 0;           // the frame's key (sensor.cpp, frame_key)
  std::uint64_t counter = 0;       // the stream number of the group before the run's first
  const float* noise = nullptr;    // σ · z, 2^16 entries
  float gain = 1.0f;
};

/// Applies gain and noise to the run; returns how many pixels it did: count, or 0 where the
/// target has one lane (the caller then does them one by one). Reads and writes only the run.
int apply_noisy_run(const NoisyRun& run);

}  // namespace trackgrasp::render::detail
