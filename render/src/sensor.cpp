// Sensor effects: per-frame gain flicker and Gaussian pixel noise (sensor.hpp).
#include "trackgrasp/render/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::render {
namespace {

constexpr int kTableBits = 16;
constexpr std::size_t kTableSize = std::size_t{1} << kTableBits;

// SplitMix64's finaliser (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): a bijective 64-bit mixer; fed a counter it is a good generator.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;

// One key per (seed, camera, frame): the pixel stream of that frame is mix64(key + k·golden).
std::uint64_t frame_key(std::uint64_t seed, int camera, std::int64_t frame) {
  std::uint64_t k = mix64(seed + kGolden);
  k = mix64(k ^ (static_cast<std::uint64_t>(camera) + 1) * 0xD6E8FEB86659FD93ULL);
  return mix64(k ^ static_cast<std::uint64_t>(frame) * kGolden);
}

// Φ⁻¹(p) by Newton's method on Φ(z) − p, Φ(z) = erfc(−z/√2)/2; table set-up only.
double inverse_normal_cdf(double p) {
  double z = 0.0;
  for (int it = 0; it < 100; ++it) {
    const double f = 0.5 * std::erfc(-z / std::sqrt(2.0)) - p;
    const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979323846);
    const double step = f / pdf;
    z -= std::clamp(step, -1.0, 1.0);
    if (std::abs(step) < 1e-13) break;
  }
  return z;
}

// z for ((i + 0.5) / 2^16), i = 0 .. 2^16 − 1: the same for every sensor, made once per
// process (a function-local static: thread-safe). Symmetric by construction: entry i and
// entry 2^16−1−i are negatives.
const std::vector<float>& standard_normal_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kTableSize);
    for (std::size_t i = 0; i < kTableSize / 2; ++i) {
      const double z = inverse_normal_cdf((static_cast<double>(i) + 0.5) / kTableSize);
      t[i] = static_cast<float>(z);
      t[kTableSize - 1 - i] = static_cast<float>(-z);
    }
    return t;
  }();
  return table;
}

}  // namespace

Sensor::Sensor(const SensorParams& params)
    : params_(params), inverse_cdf_(&standard_normal_table()), noise_(kTableSize) {
  if (!std::isfinite(params.noise_sigma_grey) || params.noise_sigma_grey < 0.0)
    throw core::Error("render", "noise_sigma_grey", "expected a finite σ >= 0 (grey levels)");
  if (!std::isfinite(params.gain_flicker) || params.gain_flicker < 0.0)
    throw core::Error("render", "gain_flicker", "expected a finite relative σ >= 0");
  for (std::size_t i = 0; i < kTableSize; ++i)
    noise_[i] = static_cast<float>(params.noise_sigma_grey) * (*inverse_cdf_)[i];
}

double Sensor::gain(int camera, std::int64_t frame) const {
  if (params_.gain_flicker == 0.0) return 1.0;
  // The gain draws from its own stream (the key's complement), apart from the pixels'.
  const std::uint64_t h = mix64(~frame_key(params_.seed, camera, frame));
  const double z = (*inverse_cdf_)[h & (kTableSize - 1)];
  return std::max(0.0, 1.0 + params_.gain_flicker * z);
}

void Sensor::apply(int camera, std::int64_t frame, core::ImageView<std::uint8_t> image) const {
  apply(camera, frame, image, PixelRect::whole(image.width, image.height));
}

void Sensor::apply(int camera, std::int64_t frame, core::ImageView<std::uint8_t> image,
                   const PixelRect& region) const {
  if (!active() || region.empty()) return;
  if (region.x0 < 0 || region.y0 < 0 || region.x1 > image.width || region.y1 > image.height)
    throw core::Error("render", "sensor region", "expected a rectangle inside the image");
  const float g = static_cast<float>(gain(camera, frame));
  const float* table = noise_.data();  // σ · z: a pixel costs a load and a multiply-add
  const std::uint64_t key = frame_key(params_.seed, camera, frame);
  const bool noisy = params_.noise_sigma_grey > 0.0;
  // One 64-bit hash feeds four pixels (16 bits each); hash k of row y is number
  // y · ceil(W / 4) + k + 1 of the frame's stream, so rows do not depend on one another and a
  // region starts at the hash of its first group of four (x0 / 4) — the whole image's values.
  const int groups = (image.width + 3) / 4;
  constexpr int kChunk = 64;  // pixels per pass: the noise of a chunk, then the arithmetic
  float n[kChunk];
  const int gx0 = region.x0 & ~3;  // the first group's first column
  for (int y = region.y0; y < region.y1; ++y) {
    std::uint8_t* row = image.row(y);
    std::uint64_t counter = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(groups) +
                            static_cast<std::uint64_t>(gx0 / 4);
    for (int x0 = gx0; x0 < region.x1; x0 += kChunk) {
      const int len = std::min(kChunk, region.x1 - x0);
      if (noisy) {
        for (int j = 0; j < len; j += 4) {
          const std::uint64_t bits = mix64(key + (++counter) * kGolden);
          for (int k = 0; k < 4; ++k) n[j + k] = table[(bits >> (16 * k)) & (kTableSize - 1)];
        }
      } else {
        for (int j = 0; j < len; ++j) n[j] = 0.0f;
      }
      // Branch-free (vectorises): truncating v + ½ and clamping to [0, 255] is
      // min(255, floor(max(0, v) + ½)) for every v, the formula in sensor.hpp. The columns of
      // the first group left of the region are not written.
      const int skip = std::max(0, region.x0 - x0);
      std::uint8_t* px = row + x0;
      for (int j = skip; j < len; ++j) {
        const int v = static_cast<int>(g * static_cast<float>(px[j]) + n[j] + 0.5f);
        px[j] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
    }
  }
}

}  // namespace trackgrasp::render
