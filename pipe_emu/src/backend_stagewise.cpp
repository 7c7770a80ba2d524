// The stage-by-stage schedules (scalar and simd): each stage writes a full image.
#include "backend_stagewise.hpp"

#include <stdexcept>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::pipe_emu {

StageImages::StageImages(const PipeParams& params, int width, int height)
    : it(width, height),
      ix(width, height),
      iy(width, height),
      d(width, height),
      v(width, height),
      m(width, height),
      isolated(width, height),
      hist(params, width, height) {
  for (auto& p : digitized) p.reset(width, height);
  for (auto& p : smoothed) p.reset(width, height);
  // Only the ramp pair of the profile is used; the other stays 0 x 0 to save memory.
  if (params.profile == Profile::kPipe1993) {
    ramp_x8.reset(width, height);
    ramp_y8.reset(width, height);
  } else {
    ramp_x16.reset(width, height);
    ramp_y16.reset(width, height);
  }
}

// Both tables list the same stages from a different namespace; one macro keeps them in step.
#define TRACKGRASP_KERNEL_SET(ns)                                       \
  KernelSet s;                                                          \
  s.digitize = &ns::digitize;                                           \
  s.smooth = &ns::smooth;                                               \
  s.temporal = &ns::temporal;                                           \
  s.gradients = &ns::gradients;                                         \
  s.denominator = &ns::denominator;                                     \
  s.lut = &ns::lut;                                                     \
  s.threshold = &ns::threshold;                                         \
  s.isolated = &ns::isolated;                                           \
  s.ramp_and8 = static_cast<decltype(s.ramp_and8)>(&ns::ramp_and);      \
  s.ramp_and16 = static_cast<decltype(s.ramp_and16)>(&ns::ramp_and);    \
  s.histogram8 = static_cast<decltype(s.histogram8)>(&ns::histogram);   \
  s.histogram16 = static_cast<decltype(s.histogram16)>(&ns::histogram); \
  return s

KernelSet KernelSet::scalar_set() { TRACKGRASP_KERNEL_SET(scalar); }
KernelSet KernelSet::simd_set() { TRACKGRASP_KERNEL_SET(simd); }
#undef TRACKGRASP_KERNEL_SET

StagewiseBackend::StagewiseBackend(BackendKind kind, const PipeParams& params, int width,
                                   int height)
    : kind_(kind),
      kernels_(kind == BackendKind::kScalar ? KernelSet::scalar_set() : KernelSet::simd_set()),
      params_(params),
      lut_(params.lut_gain, params.it_floor),
      scratch_(width),
      work_(params, width, height) {}

void StagewiseBackend::ingest(core::ConstImageView<std::uint8_t> captured,
                              core::ImageView<std::uint8_t> digitized,
                              core::ImageView<std::uint8_t> smoothed) {
  kernels_.digitize(captured, digitized);
  kernels_.smooth(digitized, smoothed, params_.smooth_kernel, params_.border, scratch_);
}

void StagewiseBackend::measure(const FrameSet& frames, Histograms& out) {
  run_stages(kernels_, params_, lut_, scratch_, frames, work_);
  out.x = work_.hist.x;  // same sizes: assignment copies without reallocating
  out.y = work_.hist.y;
}

void StagewiseBackend::measure_stages(const FrameSet& frames, StageImages& out) {
  run_stages(kernels_, params_, lut_, scratch_, frames, out);
}

core::ConstImageView<std::uint8_t> temporal_minuend(const FrameSet& f, TemporalPair p) {
  return p == TemporalPair::kI1I2 ? f.i1 : f.i0;
}
core::ConstImageView<std::uint8_t> temporal_subtrahend(const FrameSet& f, TemporalPair p) {
  return p == TemporalPair::kI0I1 ? f.i1 : f.i2;
}

namespace {
/// Stage 10's mask input (FrameSet::keep): ramp values of dropped pixels become 0.
template <class T>
void apply_keep(core::ConstImageView<std::uint8_t> keep, core::ImageView<T> x,
                core::ImageView<T> y) {
  for (int r = 0; r < x.height; ++r) {
    const std::uint8_t* k = keep.row(r);
    T* xr = x.row(r);
    T* yr = y.row(r);
    for (int c = 0; c < x.width; ++c)
      if (k[c] == 0) xr[c] = yr[c] = 0;
  }
}
}  // namespace

void run_stages(const KernelSet& k, const PipeParams& params, const NormalFlowLut& lut,
                KernelScratch& scratch, const FrameSet& f, StageImages& s) {
  k.temporal(temporal_minuend(f, params.temporal_pair),
             temporal_subtrahend(f, params.temporal_pair), s.it.view());
  k.gradients(f.i1, s.ix.view(), s.iy.view(), params.gradient_shift, params.border, scratch);
  k.denominator(s.ix.cview(), s.iy.cview(), s.d.view());
  k.lut(s.it.cview(), s.d.cview(), lut, s.v.view());
  k.threshold(s.v.cview(), params.threshold, s.m.view());
  k.isolated(s.m.cview(), s.isolated.view(), scratch);
  const int bits = params.bin_bits();
  if (params.profile == Profile::kPipe1993) {
    k.ramp_and8(s.isolated.cview(), s.ramp_x8.view(), s.ramp_y8.view());
    if (f.keep.data != nullptr) apply_keep(f.keep, s.ramp_x8.view(), s.ramp_y8.view());
    k.histogram8(s.ramp_x8.cview(), s.hist.x, bits);
    k.histogram8(s.ramp_y8.cview(), s.hist.y, bits);
  } else {
    k.ramp_and16(s.isolated.cview(), s.ramp_x16.view(), s.ramp_y16.view());
    if (f.keep.data != nullptr) apply_keep(f.keep, s.ramp_x16.view(), s.ramp_y16.view());
    k.histogram16(s.ramp_x16.cview(), s.hist.x, bits);
    k.histogram16(s.ramp_y16.cview(), s.hist.y, bits);
  }
}

BackendKind parse_backend(std::string_view text, const std::string& source) {
  if (text == "scalar") return BackendKind::kScalar;
  if (text == "simd") return BackendKind::kSimd;
  if (text == "fused") return BackendKind::kFused;
  throw core::Error(source, std::string(text), "unknown backend (expected scalar, simd or fused)");
}

std::string_view backend_name(BackendKind kind) {
  switch (kind) {
    case BackendKind::kScalar:
      return "scalar";
    case BackendKind::kSimd:
      return "simd";
    case BackendKind::kFused:
      return "fused";
  }
  return "?";
}

}  // namespace trackgrasp::pipe_emu
