// Sensor effects: per-frame gain flicker and Gaussian pixel noise (sensor.hpp).
#include "trackgrasp/render/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sensor_simd.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/mix64.hpp"

namespace trackgrasp::render {
namespace {

constexpr int kTableBits = 16;
constexpr std::size_t kTableSize = std::size_t{1} << kTableBits;

using core::mix64;  // SplitMix64's finaliser: fed a counter it is a good generator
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

// A pixel sensed: truncating v + ½ and clamping to [0, 255] is min(255, floor(max(0, v) + ½))
// for every v, the formula in sensor.hpp (v = g · in + n, rounded as written: no fused
// multiply-add, sensor_simd.cpp).
std::uint8_t sensed(float g, std::uint8_t in, float n) {
  const int v = static_cast<int>(g * static_cast<float>(in) + n + 0.5f);
  return static_cast<std::uint8_t>(std::clamp(v, 0, 255));
}

// Pixels [x0, x1) of a noisy row, one at a time: pixel x's noise is field x mod 4 of hash
// row_counter + x / 4 + 1 of the frame's stream.
void apply_one_by_one(std::uint8_t* row, int x0, int x1, std::uint64_t key,
                      std::uint64_t row_counter, const float* table, float g) {
  for (int x = x0; x < x1;) {
    const int group = x / 4;
    const std::uint64_t bits =
        mix64(key + (row_counter + static_cast<std::uint64_t>(group) + 1) * kGolden);
    for (; x < x1 && x / 4 == group; ++x)
      row[x] = sensed(g, row[x], table[(bits >> (16 * (x & 3))) & (kTableSize - 1)]);
  }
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
  // region starts at the hash of its first group of four — the whole image's values. Each row:
  // the pixels before the region's first whole group one at a time, the rest a vector of
  // hashes at a time (sensor_simd.hpp).
  const std::uint64_t groups = static_cast<std::uint64_t>((image.width + 3) / 4);
  for (int y = region.y0; y < region.y1; ++y) {
    std::uint8_t* row = image.row(y);
    const std::uint64_t row_counter = static_cast<std::uint64_t>(y) * groups;
    if (!noisy) {
      for (int x = region.x0; x < region.x1; ++x) row[x] = sensed(g, row[x], 0.0f);
      continue;
    }
    const int first_group = std::min(region.x1, (region.x0 + 3) & ~3);
    apply_one_by_one(row, region.x0, first_group, key, row_counter, table, g);
    detail::NoisyRun run;
    run.pixels = row + first_group;
    run.count = region.x1 - first_group;
    run.key = key;
    run.counter = row_counter + static_cast<std::uint64_t>(first_group / 4);
    run.noise = table;
    run.gain = g;
    const int done = run.count > 0 ? detail::apply_noisy_run(run) : 0;
    apply_one_by_one(row, first_group + done, region.x1, key, row_counter, table, g);
  }
}

}  // namespace trackgrasp::render
