#pragma once
// Private: the stage-by-stage backend, parameterised by a table of kernels.
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"

namespace trackgrasp::pipe_emu {

/// One function pointer per stage kernel, so the scalar and simd schedules share one driver.
struct KernelSet {
  using U8 = std::uint8_t;
  using I16 = std::int16_t;
  using U16 = std::uint16_t;
  void (*digitize)(ConstImageView<U8>, ImageView<U8>);
  void (*smooth)(ConstImageView<U8>, ImageView<U8>, SmoothKernel, Border, KernelScratch&);
  void (*temporal)(ConstImageView<U8>, ConstImageView<U8>, ImageView<U8>);
  void (*gradients)(ConstImageView<U8>, ImageView<I16>, ImageView<I16>, int, Border,
                    KernelScratch&);
  void (*denominator)(ConstImageView<I16>, ConstImageView<I16>, ImageView<U8>);
  void (*lut)(ConstImageView<U8>, ConstImageView<U8>, const NormalFlowLut&, ImageView<U8>);
  void (*threshold)(ConstImageView<U8>, int, ImageView<U8>);
  void (*isolated)(ConstImageView<U8>, ImageView<U8>, KernelScratch&);
  void (*ramp_and8)(ConstImageView<U8>, ImageView<U8>, ImageView<U8>);
  void (*ramp_and16)(ConstImageView<U8>, ImageView<U16>, ImageView<U16>);
  void (*histogram8)(ConstImageView<U8>, std::span<std::uint32_t>, int);
  void (*histogram16)(ConstImageView<U16>, std::span<std::uint32_t>, int);

  static KernelSet scalar_set();
  static KernelSet simd_set();
};

/// Which buffered frames stage 4 differences: |minuend − subtrahend|.
core::ConstImageView<std::uint8_t> temporal_minuend(const FrameSet& f, TemporalPair p);
core::ConstImageView<std::uint8_t> temporal_subtrahend(const FrameSet& f, TemporalPair p);

/// Stages 4–11 one by one with the kernels of `k`, keeping every image in `s`. The one
/// definition of the stage order: the stagewise backends and the fused backend's
/// measure_stages() (dumps) both run it.
void run_stages(const KernelSet& k, const PipeParams& params, const NormalFlowLut& lut,
                KernelScratch& scratch, const FrameSet& f, StageImages& s);

class StagewiseBackend final : public Backend {
 public:
  StagewiseBackend(BackendKind kind, const PipeParams& params, int width, int height);
  BackendKind kind() const override { return kind_; }
  void ingest(core::ConstImageView<std::uint8_t> captured, core::ImageView<std::uint8_t> digitized,
              core::ImageView<std::uint8_t> smoothed) override;
  void measure(const FrameSet& frames, Histograms& out) override;
  void measure_stages(const FrameSet& frames, StageImages& out) override;

 private:
  BackendKind kind_;
  KernelSet kernels_;
  PipeParams params_;
  NormalFlowLut lut_;
  KernelScratch scratch_;
  StageImages work_;  // the full-size intermediates measure() writes through
};

}  // namespace trackgrasp::pipe_emu
