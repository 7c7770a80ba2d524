#pragma once
// The camera's sensor effects, applied to a rendered grey frame (DESIGN §5): a per-frame gain
// flicker and Gaussian pixel noise, both drawn from a counter-based generator keyed by
// (seed, camera, frame), so that any frame can be regenerated on its own, in any order:
//
//     g      = max(0, 1 + gain_flicker · z_g)                 z_g ~ N(0, 1), one per frame
//     out(p) = min(255, floor( max(0, g · in(p) + σ · z_p) + ½ ))   z_p ~ N(0, 1), one per pixel
//
// The z's come from SplitMix64 hashes of (seed, camera, frame, pixel index) through a 2^16-entry
// inverse-CDF table (tails cut at ±4.3σ). The same (seed, camera, frame, input) gives
// byte-identical output on every run; another seed changes nothing but the z's. With σ = 0 and
// gain_flicker = 0 the frame is left untouched.
//
//     const Sensor sensor(SensorParams{.noise_sigma_grey = 2.0, .gain_flicker = 0.01, .seed = 7});
//     sensor.apply(/*camera=*/0, /*frame=*/cycle, image.view());
#include <cstdint>
#include <vector>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/render/render_params.hpp"

namespace trackgrasp::render {

class Sensor {
 public:
  /// Throws core::Error("render", "noise_sigma_grey"/"gain_flicker", ...) for negative or
  /// non-finite values.
  explicit Sensor(const SensorParams& params);

  /// The gain g of (camera, frame).
  double gain(int camera, std::int64_t frame) const;
  /// Applies gain and noise in place. Allocates nothing.
  void apply(int camera, std::int64_t frame, core::ImageView<std::uint8_t> image) const;
  /// The same, to the pixels of `region` only (inside the image): each of them gets exactly
  /// the value the whole-image apply() gives it (the noise is keyed by its own index).
  void apply(int camera, std::int64_t frame, core::ImageView<std::uint8_t> image,
             const PixelRect& region) const;
  bool active() const { return params_.noise_sigma_grey > 0.0 || params_.gain_flicker > 0.0; }
  const SensorParams& params() const { return params_; }

 private:
  SensorParams params_;
  const std::vector<float>* inverse_cdf_;  // z for ((i + 0.5) / 2^16), i = 0 .. 2^16 − 1 (shared)
  std::vector<float> noise_;               // σ · inverse_cdf_
};

}  // namespace trackgrasp::render
