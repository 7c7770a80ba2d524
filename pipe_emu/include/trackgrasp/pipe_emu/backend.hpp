#pragma once
// How the PIPE's stages are *scheduled*, behind one interface (the algorithm is kernels.hpp).
//
//   scalar  stage by stage with the scalar reference kernels
//   simd    stage by stage with the Highway kernels (runtime dispatch)
//   fused   one row-tiled pass over stages 4–11 (Highway), no full-size intermediates;
//           bit-identical to stage by stage (tests/pipe_emu/fused_test.cpp)
// A GPU backend (CUDA, a later issue) implements the same interface: it owns its device
// buffers, `ingest` uploads and smooths, `measure` runs stages 4–11 and reads back the two
// histograms, the 1993 PIPE's readout. Stage definitions do not change for it.
//
// One backend instance serves one camera: it owns that camera's scratch memory, allocated in
// `make_backend`, so `ingest` and `measure` never allocate.
#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "trackgrasp/core/image.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

enum class BackendKind { kScalar, kSimd, kFused };

BackendKind parse_backend(std::string_view text, const std::string& source);
std::string_view backend_name(BackendKind kind);

/// The three smoothed frames of the buffer (stage 3): I0 is the oldest.
/// `keep` is stage 10's optional mask input (the ramp-AND with a host-written image):
/// X = M & keep & x-ramp, Y = M & keep & y-ramp, i.e. a pixel whose keep byte is 0 is dropped
/// from both histograms (it counts as still, bin 0); any other value keeps it. A view with
/// data == nullptr keeps every pixel. Stages 4–9 and their dumps do not see it.
struct FrameSet {
  core::ConstImageView<std::uint8_t> i0, i1, i2;
  core::ConstImageView<std::uint8_t> keep{};
};

/// Every intermediate image of one measurement, for dumps and tests. Allocated once.
struct StageImages {
  StageImages(const PipeParams& params, int width, int height);
  std::array<core::Plane<std::uint8_t>, 3> digitized;  // stage 1, frames of I0, I1, I2
  std::array<core::Plane<std::uint8_t>, 3> smoothed;   // stages 2–3: I0, I1, I2
  core::Plane<std::uint8_t> it;                        // 4
  core::Plane<std::int16_t> ix, iy;                    // 5 (signed)
  core::Plane<std::uint8_t> d;                         // 6
  core::Plane<std::uint8_t> v;                         // 7
  core::Plane<std::uint8_t> m;                         // 8
  core::Plane<std::uint8_t> isolated;                  // 9
  core::Plane<std::uint8_t> ramp_x8, ramp_y8;          // 10, pipe1993 (8-bit ramps)
  core::Plane<std::uint16_t> ramp_x16, ramp_y16;       // 10, wide (16-bit ramps)
  Histograms hist;                                     // 11
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendKind kind() const = 0;
  /// Stages 1–2 for one captured frame: copy into the frame buffer, smooth.
  virtual void ingest(core::ConstImageView<std::uint8_t> captured,
                      core::ImageView<std::uint8_t> digitized,
                      core::ImageView<std::uint8_t> smoothed) = 0;
  /// Stages 4–11 on the buffered frames; writes both histograms into `out` (pre-sized).
  virtual void measure(const FrameSet& frames, Histograms& out) = 0;
  /// As `measure`, keeping stages 4–11's images in `out` (its digitized / smoothed planes are
  /// the caller's to fill). Results equal `measure`'s bit for bit.
  virtual void measure_stages(const FrameSet& frames, StageImages& out) = 0;
};

/// A backend for one camera of width x height. `params` must already be validated.
/// `row_threads` > 1 lets the fused backend split rows across TBB workers of the calling arena.
std::unique_ptr<Backend> make_backend(BackendKind kind, const PipeParams& params, int width,
                                      int height, int row_threads = 1);

}  // namespace trackgrasp::pipe_emu
