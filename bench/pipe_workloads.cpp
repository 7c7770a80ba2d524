#include "bench/pipe_workloads.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <random>

#include "bench/opencv_peer.hpp"
#if TRACKGRASP_HAVE_HALIDE
#include "bench/halide_peer.hpp"
#endif
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::bench {
namespace {

using core::ConstImageView;
using core::Plane;
using pipe_emu::BackendKind;
using pipe_emu::PipeParams;
using pipe_emu::Profile;
constexpr int kCameras = PipeFixture::kCameras;

// Sensor noise of the cycle_noisy frames (DESIGN §5 renders Gaussian pixel noise). Without it a
// still background has It = 0 exactly, which flatters schedules that skip rows without motion;
// sigma = 1 grey level is a quiet camera.
constexpr double kNoiseSigmaGrey = 1.0;
constexpr std::uint32_t kNoiseSeed = 1993;

enum class StageId {
  kDigitize,
  kSmooth,
  kTemporal,
  kSpatial,
  kDenominator,
  kLut,
  kThreshold,
  kIsolated,
  kRampAnd,
  kHistogram,
  kCentroid,
  kCycleStagewise,
  kCycle,
  kCycleNoisy,
};

struct StageInfo {
  StageId id;
  const char* name;
  bool has_peer;  // an OpenCV counterpart exists for this stage alone
  const char* description;
};

// Table order. The descriptions are what the JSON's "stages" object says.
constexpr std::array<StageInfo, 14> kStages = {{
    {StageId::kDigitize, "digitize", true, "stage 1: copy the captured frame | Mat::copyTo"},
    {StageId::kSmooth, "smooth", true, "stage 2: binomial 3x3 smooth | GaussianBlur 3x3, sigma 0"},
    {StageId::kTemporal, "temporal", true, "stage 4: |I0 - I1| | absdiff"},
    {StageId::kSpatial, "spatial", true,
     "stage 5: Sobel Ix, Iy = sign(G) min(255, |G| >> 2) | spatialGradient (Sobel dx, dy, CV_16S)"},
    {StageId::kDenominator, "denominator", true,
     "stage 6: D = sat8(|Ix| + |Iy|) | convertScaleAbs(G, 1/4) x2 + add"},
    {StageId::kLut, "lut", true, "stage 7: V = LUT[It, D] (K It / D) | divide(It, D, K)"},
    {StageId::kThreshold, "threshold", true, "stage 8: M = V >= T | compare CMP_GE"},
    {StageId::kIsolated, "isolated", true,
     "stage 9: clear set pixels with no set 8-neighbour | dilate (8-neighbour ring) + bitwise_and"},
    {StageId::kRampAnd, "ramp_and", false, "stage 10: X = M & x, Y = M & y | (part of moments)"},
    {StageId::kHistogram, "histogram", false,
     "stage 11: 256-bin (pipe1993) or W/H-bin (wide) histograms of X and Y | (part of moments)"},
    {StageId::kCentroid, "centroid", true,
     "stages 10-12: ramp-AND, both histograms, host centroid | moments(mask, binary)"},
    {StageId::kCycleStagewise, "cycle_stagewise", false,
     "whole cycle, stage-by-stage SIMD schedule (BackendKind::kSimd) | compare with cycle/opencv"},
    {StageId::kCycle, "cycle", true,
     "whole cycle: PipeEmulator::step for 2 cameras (ingest + measure + centroid) | "
     "OpenCvPeer ingest + measure per camera"},
    {StageId::kCycleNoisy, "cycle_noisy", true,
     "as cycle, on the same frames with Gaussian sensor noise (sigma 1 grey level, seeded) | "
     "the same peer on the same frames"},
}};

const StageInfo& stage_info(std::string_view name) {
  for (const StageInfo& s : kStages)
    if (name == s.name) return s;
  throw core::Error("bench", std::string(name), "unknown stage");
}

// The kernels of one implementation, chosen once so that run() does not branch on it.
struct Kernels {
  void (*digitize)(ConstImageView<std::uint8_t>, core::ImageView<std::uint8_t>);
  void (*smooth)(ConstImageView<std::uint8_t>, core::ImageView<std::uint8_t>,
                 pipe_emu::SmoothKernel, pipe_emu::Border, pipe_emu::KernelScratch&);
  void (*temporal)(ConstImageView<std::uint8_t>, ConstImageView<std::uint8_t>,
                   core::ImageView<std::uint8_t>);
  void (*gradients)(ConstImageView<std::uint8_t>, core::ImageView<std::int16_t>,
                    core::ImageView<std::int16_t>, int, pipe_emu::Border, pipe_emu::KernelScratch&);
  void (*denominator)(ConstImageView<std::int16_t>, ConstImageView<std::int16_t>,
                      core::ImageView<std::uint8_t>);
  void (*lut)(ConstImageView<std::uint8_t>, ConstImageView<std::uint8_t>,
              const pipe_emu::NormalFlowLut&, core::ImageView<std::uint8_t>);
  void (*threshold)(ConstImageView<std::uint8_t>, int, core::ImageView<std::uint8_t>);
  void (*isolated)(ConstImageView<std::uint8_t>, core::ImageView<std::uint8_t>,
                   pipe_emu::KernelScratch&);
  void (*ramp_and8)(ConstImageView<std::uint8_t>, core::ImageView<std::uint8_t>,
                    core::ImageView<std::uint8_t>);
  void (*ramp_and16)(ConstImageView<std::uint8_t>, core::ImageView<std::uint16_t>,
                     core::ImageView<std::uint16_t>);
  void (*histogram8)(ConstImageView<std::uint8_t>, std::span<std::uint32_t>, int);
  void (*histogram16)(ConstImageView<std::uint16_t>, std::span<std::uint32_t>, int);
};

// Assigning an overloaded kernel to a typed pointer picks the overload.
#define TRACKGRASP_FILL_KERNELS(k, ns) \
  k.digitize = &ns::digitize;          \
  k.smooth = &ns::smooth;              \
  k.temporal = &ns::temporal;          \
  k.gradients = &ns::gradients;        \
  k.denominator = &ns::denominator;    \
  k.lut = &ns::lut;                    \
  k.threshold = &ns::threshold;        \
  k.isolated = &ns::isolated;          \
  k.ramp_and8 = &ns::ramp_and;         \
  k.ramp_and16 = &ns::ramp_and;        \
  k.histogram8 = &ns::histogram;       \
  k.histogram16 = &ns::histogram

const Kernels& kernels_for(Impl impl) {
  static const Kernels kScalar = [] {
    Kernels k{};
    TRACKGRASP_FILL_KERNELS(k, pipe_emu::scalar);
    return k;
  }();
  static const Kernels kSimd = [] {
    Kernels k{};
    TRACKGRASP_FILL_KERNELS(k, pipe_emu::simd);
    return k;
  }();
  return impl == Impl::kScalar ? kScalar : kSimd;
}
#undef TRACKGRASP_FILL_KERNELS

// The stage images a cycle produces, for both cameras: the inputs of the per-stage workloads.
ConstImageView<std::uint8_t> temporal_a(const pipe_emu::StageImages& s, pipe_emu::TemporalPair p) {
  return p == pipe_emu::TemporalPair::kI1I2 ? s.smoothed[1].cview() : s.smoothed[0].cview();
}
ConstImageView<std::uint8_t> temporal_b(const pipe_emu::StageImages& s, pipe_emu::TemporalPair p) {
  return p == pipe_emu::TemporalPair::kI0I1 ? s.smoothed[1].cview() : s.smoothed[2].cview();
}

}  // namespace

namespace detail {
// Everything a size needs, rendered and computed once; the workloads only read it.
struct FixtureInputs {
  FixtureInputs(int w, int h, int ring_frames)
      : width(w),
        height(h),
        params(pipe_emu::default_params(profile_for_size(w, h))),
        lut(params.lut_gain) {
    pipe_emu::validate(params, w, h, "bench");
    if (ring_frames < 3) throw core::Error("bench", "ring_frames", "expected >= 3");
    stages.reserve(kCameras);
    for (int c = 0; c < kCameras; ++c) {
      const pipe_emu::SyntheticScene scene(pipe_emu::default_synthetic_scene(w, h, c));
      auto& r = ring[static_cast<std::size_t>(c)];
      auto& rn = noisy_ring[static_cast<std::size_t>(c)];
      r.reserve(static_cast<std::size_t>(ring_frames));
      rn.reserve(static_cast<std::size_t>(ring_frames));
      std::mt19937 rng(kNoiseSeed + static_cast<std::uint32_t>(c));
      std::normal_distribution<double> noise(0.0, kNoiseSigmaGrey);
      for (int k = 0; k < ring_frames; ++k) {
        r.emplace_back(w, h);
        scene.render(k, r.back().view());
        rn.emplace_back(w, h);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            rn.back().row(y)[x] = static_cast<std::uint8_t>(
                std::clamp(std::lround(r.back().row(y)[x] + noise(rng)), 0L, 255L));
      }
      stages.emplace_back(params, w, h);
    }
    // The stage inputs: the intermediates of the measurement of frames 2, 3, 4 (the block has
    // been moving since frame 1), computed by the stage-by-stage schedule.
    pipe_emu::PipeEmulator pipe(params, w, h, {.cameras = kCameras, .backend = BackendKind::kSimd});
    const int last = std::min(4, ring_frames - 1);
    for (int k = 0; k <= last; ++k) {
      const std::array<ConstImageView<std::uint8_t>, kCameras> frames = {frame(0, k), frame(1, k)};
      pipe.step(frames, k == last ? std::span<pipe_emu::StageImages>(stages)
                                  : std::span<pipe_emu::StageImages>());
    }
    for (int c = 0; c < kCameras; ++c) {
      const auto& s = stages[static_cast<std::size_t>(c)];
      opencv_peer::spatial(as_mat(s.smoothed[1].cview()), cv_gx[static_cast<std::size_t>(c)],
                           cv_gy[static_cast<std::size_t>(c)], params);
    }
    make_halide_peer(last + 1);
  }

  // Compiles the Halide peer and checks it bit-exact against the scalar reference on the first
  // `frames` frames of both cameras' rings, noise-free and noisy.
  void make_halide_peer([[maybe_unused]] int frames) {
#if TRACKGRASP_HAVE_HALIDE
    halide_status.built = true;
    halide_status.version = HalidePeer::version();
    halide_status.target = HalidePeer::host_target();
    if (width < HalidePeer::kMinSide || height < HalidePeer::kMinSide) {
      halide_status.skipped =
          "the Halide peer needs >= " + std::to_string(HalidePeer::kMinSide) + " px each side";
      return;
    }
    halide = std::make_unique<HalidePeer>(params, width, height);
    halide_status.compile_ms = halide->compile_ms();
    halide_status.target = halide->target();
    const auto t0 = std::chrono::steady_clock::now();
    for (int c = 0; c < kCameras; ++c)
      for (const bool noisy : {false, true}) {
        std::vector<ConstImageView<std::uint8_t>> f;
        for (int k = 0; k < frames; ++k) f.push_back(frame(c, k, noisy));
        for (const std::string& line : check_halide_peer(*halide, f))
          halide_status.mismatches.push_back("camera " + std::to_string(c) +
                                             (noisy ? ", noisy" : "") + " frames: " + line);
      }
    halide_status.check_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    halide_status.exact = halide_status.mismatches.empty();
#endif
  }

  ConstImageView<std::uint8_t> frame(int camera, long k, bool noisy = false) const {
    const auto& r = (noisy ? noisy_ring : ring)[static_cast<std::size_t>(camera)];
    return r[static_cast<std::size_t>(k % static_cast<long>(r.size()))].cview();
  }

  int width;
  int height;
  PipeParams params;
  pipe_emu::NormalFlowLut lut;
  std::array<std::vector<Plane<std::uint8_t>>, kCameras> ring;        // [camera][frame]
  std::array<std::vector<Plane<std::uint8_t>>, kCameras> noisy_ring;  // the same + noise
  std::vector<pipe_emu::StageImages> stages;                          // [camera]
  std::array<cv::Mat, kCameras> cv_gx, cv_gy;  // the peer's stage 5 output: its stage 6 input
  HalideStatus halide_status;
#if TRACKGRASP_HAVE_HALIDE
  std::unique_ptr<HalidePeer> halide;
#endif
};
}  // namespace detail

namespace {

using detail::FixtureInputs;

// Two cameras' calls, one after the other or concurrently in a TBB arena of `threads`.
class CameraParallel {
 public:
  explicit CameraParallel(int threads) {
    if (threads > 1) arena_.emplace(threads);
  }
  template <typename F>
  void run(F&& per_camera) {
    if (arena_) {
      arena_->execute([&] { tbb::parallel_for(0, kCameras, [&](int c) { per_camera(c); }); });
    } else {
      for (int c = 0; c < kCameras; ++c) per_camera(c);
    }
  }

 private:
  std::optional<tbb::task_arena> arena_;
};

class KernelStageWorkload final : public Workload {
 public:
  KernelStageWorkload(const FixtureInputs& in, StageId stage, Impl impl, int threads)
      : in_(in), stage_(stage), k_(kernels_for(impl)), par_(threads) {
    const int w = in.width, h = in.height;
    const bool wide = in.params.profile == Profile::kWide;
    out_.reserve(kCameras);
    for (int c = 0; c < kCameras; ++c) {
      Out& o = out_.emplace_back(w);
      switch (stage) {
        case StageId::kSpatial:
          o.ix.reset(w, h);
          o.iy.reset(w, h);
          break;
        case StageId::kRampAnd:
        case StageId::kCentroid:
          if (wide) {
            o.x16.reset(w, h);
            o.y16.reset(w, h);
          } else {
            o.a.reset(w, h);
            o.b.reset(w, h);
          }
          break;
        default:
          o.a.reset(w, h);
          break;
      }
      o.hist = pipe_emu::Histograms(in.params, w, h);
    }
  }

  void run() override {
    par_.run([this](int c) { run_camera(c); });
  }

 private:
  struct Out {
    explicit Out(int max_width) : scratch(max_width) {}
    pipe_emu::KernelScratch scratch;
    Plane<std::uint8_t> a, b;
    Plane<std::int16_t> ix, iy;
    Plane<std::uint16_t> x16, y16;
    pipe_emu::Histograms hist;
    pipe_emu::Centroid centroid;
  };

  void ramp_and_histograms(const pipe_emu::StageImages& s, Out& o, bool histogram_only) {
    const int bits = in_.params.bin_bits();
    if (in_.params.profile == Profile::kWide) {
      ConstImageView<std::uint16_t> x = s.ramp_x16.cview(), y = s.ramp_y16.cview();
      if (!histogram_only) {
        k_.ramp_and16(s.isolated.cview(), o.x16.view(), o.y16.view());
        x = o.x16.cview();
        y = o.y16.cview();
      }
      k_.histogram16(x, o.hist.x, bits);
      k_.histogram16(y, o.hist.y, bits);
    } else {
      ConstImageView<std::uint8_t> x = s.ramp_x8.cview(), y = s.ramp_y8.cview();
      if (!histogram_only) {
        k_.ramp_and8(s.isolated.cview(), o.a.view(), o.b.view());
        x = o.a.cview();
        y = o.b.cview();
      }
      k_.histogram8(x, o.hist.x, bits);
      k_.histogram8(y, o.hist.y, bits);
    }
  }

  void run_camera(int c) {
    const pipe_emu::StageImages& s = in_.stages[static_cast<std::size_t>(c)];
    Out& o = out_[static_cast<std::size_t>(c)];
    const PipeParams& p = in_.params;
    switch (stage_) {
      case StageId::kDigitize:
        k_.digitize(s.digitized[2].cview(), o.a.view());
        break;
      case StageId::kSmooth:
        k_.smooth(s.digitized[2].cview(), o.a.view(), p.smooth_kernel, p.border, o.scratch);
        break;
      case StageId::kTemporal:
        k_.temporal(temporal_a(s, p.temporal_pair), temporal_b(s, p.temporal_pair), o.a.view());
        break;
      case StageId::kSpatial:
        k_.gradients(s.smoothed[1].cview(), o.ix.view(), o.iy.view(), p.gradient_shift, p.border,
                     o.scratch);
        break;
      case StageId::kDenominator:
        k_.denominator(s.ix.cview(), s.iy.cview(), o.a.view());
        break;
      case StageId::kLut:
        k_.lut(s.it.cview(), s.d.cview(), in_.lut, o.a.view());
        break;
      case StageId::kThreshold:
        k_.threshold(s.v.cview(), p.threshold, o.a.view());
        break;
      case StageId::kIsolated:
        k_.isolated(s.m.cview(), o.a.view(), o.scratch);
        break;
      case StageId::kRampAnd:
        if (p.profile == Profile::kWide)
          k_.ramp_and16(s.isolated.cview(), o.x16.view(), o.y16.view());
        else
          k_.ramp_and8(s.isolated.cview(), o.a.view(), o.b.view());
        break;
      case StageId::kHistogram:
        ramp_and_histograms(s, o, true);
        break;
      case StageId::kCentroid:
        ramp_and_histograms(s, o, false);
        o.centroid = pipe_emu::centroid_from_histograms(o.hist);  // stage 12 (host)
        break;
      case StageId::kCycleStagewise:
      case StageId::kCycle:
      case StageId::kCycleNoisy:
        break;  // not kernel stages (EmulatorWorkload)
    }
  }

  const FixtureInputs& in_;
  StageId stage_;
  const Kernels& k_;
  CameraParallel par_;
  std::vector<Out> out_;
};

class OpenCvStageWorkload final : public Workload {
 public:
  OpenCvStageWorkload(const FixtureInputs& in, StageId stage, int threads)
      : in_(in), stage_(stage) {
    cv::setNumThreads(threads);
    out_.resize(kCameras);
    run();  // lets OpenCV allocate its outputs once, before anything is timed
  }

  void run() override {
    namespace p = opencv_peer;
    const PipeParams& params = in_.params;
    for (int c = 0; c < kCameras; ++c) {
      const auto ci = static_cast<std::size_t>(c);
      const pipe_emu::StageImages& s = in_.stages[ci];
      Out& o = out_[ci];
      switch (stage_) {
        case StageId::kDigitize:
          p::digitize(as_mat(s.digitized[2].cview()), o.a);
          break;
        case StageId::kSmooth:
          p::smooth(as_mat(s.digitized[2].cview()), o.a, params);
          break;
        case StageId::kTemporal:
          p::temporal(as_mat(temporal_a(s, params.temporal_pair)),
                      as_mat(temporal_b(s, params.temporal_pair)), o.a);
          break;
        case StageId::kSpatial:
          p::spatial(as_mat(s.smoothed[1].cview()), o.gx, o.gy, params);
          break;
        case StageId::kDenominator:
          p::denominator(in_.cv_gx[ci], in_.cv_gy[ci], o.b, o.c, o.a, params);
          break;
        case StageId::kLut:
          p::lut(as_mat(s.it.cview()), as_mat(s.d.cview()), o.a, params);
          break;
        case StageId::kThreshold:
          p::threshold(as_mat(s.v.cview()), o.a, params);
          break;
        case StageId::kIsolated:
          p::isolated(as_mat(s.m.cview()), o.b, o.a);
          break;
        case StageId::kCentroid:
          o.centroid = p::centroid(as_mat(s.isolated.cview()));
          break;
        default:
          break;  // no peer for this stage alone (specs() never asks)
      }
    }
  }

 private:
  struct Out {
    cv::Mat a, b, c, gx, gy;
    pipe_emu::Centroid centroid;
  };
  const FixtureInputs& in_;
  StageId stage_;
  std::vector<Out> out_;
};

class EmulatorWorkload final : public Workload {
 public:
  EmulatorWorkload(const FixtureInputs& in, BackendKind backend, int threads, bool noisy)
      : in_(in),
        noisy_(noisy),
        pipe_(in.params, in.width, in.height,
              {.cameras = kCameras, .backend = backend, .threads = threads}) {}

  void run() override {
    const std::array<ConstImageView<std::uint8_t>, kCameras> frames = {in_.frame(0, k_, noisy_),
                                                                       in_.frame(1, k_, noisy_)};
    for (const pipe_emu::CameraMeasurement& m : pipe_.step(frames)) sink_ += m.count;
    ++k_;
  }
  int warmup_calls() const override { return pipe_.latency_cycles() + 1; }

 private:
  const FixtureInputs& in_;
  bool noisy_;
  pipe_emu::PipeEmulator pipe_;
  long k_ = 0;
  std::int64_t sink_ = 0;  // keeps the results observable
};

// A peer's whole cycle for both cameras (Camera: OpenCvPeer or HalideCamera): each camera
// ingests its new frame and, once three are buffered, measures.
template <typename Camera>
class PeerCycleWorkload final : public Workload {
 public:
  PeerCycleWorkload(const FixtureInputs& in, bool noisy, std::vector<Camera> cameras)
      : in_(in), noisy_(noisy), cameras_(std::move(cameras)) {}

  void run() override {
    for (int c = 0; c < kCameras; ++c) {
      Camera& cam = cameras_[static_cast<std::size_t>(c)];
      cam.ingest(in_.frame(c, k_, noisy_));
      if (cam.ready()) sink_ += cam.measure().count;
    }
    ++k_;
  }
  int warmup_calls() const override { return 3; }  // the 3-frame buffer fills

 private:
  const FixtureInputs& in_;
  bool noisy_;
  std::vector<Camera> cameras_;
  long k_ = 0;
  std::int64_t sink_ = 0;
};

std::unique_ptr<Workload> make_opencv_cycle(const FixtureInputs& in, int threads, bool noisy) {
  cv::setNumThreads(threads);
  std::vector<OpenCvPeer> peers;
  for (int c = 0; c < kCameras; ++c) peers.emplace_back(in.params, in.width, in.height);
  return std::make_unique<PeerCycleWorkload<OpenCvPeer>>(in, noisy, std::move(peers));
}

#if TRACKGRASP_HAVE_HALIDE
// A kernel stage of the Halide peer for both cameras, on the same inputs as ours.
class HalideStageWorkload final : public Workload {
 public:
  HalideStageWorkload(const FixtureInputs& in, std::string_view stage) {
    for (int c = 0; c < kCameras; ++c) {
      out_.push_back(std::make_unique<pipe_emu::StageImages>(in.params, in.width, in.height));
      runs_.push_back(
          in.halide->bind_stage(stage, in.stages[static_cast<std::size_t>(c)], *out_.back()));
    }
  }
  void run() override {
    for (auto& r : runs_) r->run();
  }

 private:
  std::vector<std::unique_ptr<pipe_emu::StageImages>> out_;  // [camera]
  std::vector<std::unique_ptr<HalideStageRun>> runs_;
};

#endif

std::unique_ptr<Workload> make_halide_workload(const FixtureInputs& in, const StageInfo& info,
                                               bool cycle, bool noisy) {
  if (!in.halide_status.built)
    throw core::Error("bench", "halide", "not built (libhalide14-0-dev missing)");
  if (!in.halide_status.exact)
    throw core::Error("bench", "halide",
                      "not bit-exact on this fixture: " + in.halide_status.mismatches.front());
  if (info.id == StageId::kCycleStagewise)
    throw core::Error("bench", info.name, "has no Halide peer (cycle is the Halide cycle)");
#if TRACKGRASP_HAVE_HALIDE
  if (cycle) {
    std::vector<HalideCamera> cameras;
    for (int c = 0; c < kCameras; ++c) cameras.emplace_back(*in.halide);
    return std::make_unique<PeerCycleWorkload<HalideCamera>>(in, noisy, std::move(cameras));
  }
  return std::make_unique<HalideStageWorkload>(in, info.name);
#else
  (void)cycle, (void)noisy;
  return nullptr;  // not reached: built is false
#endif
}

}  // namespace

std::string_view impl_name(Impl impl) {
  switch (impl) {
    case Impl::kScalar:
      return "scalar";
    case Impl::kSimd:
      return "simd";
    case Impl::kSimdTbb:
      return "simd_tbb";
    case Impl::kOpenCv:
      return "opencv";
    case Impl::kHalide:
      return "halide";
  }
  return "?";
}

const std::vector<std::string>& stage_names() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v;
    for (const StageInfo& s : kStages) v.emplace_back(s.name);
    return v;
  }();
  return kNames;
}

std::string_view stage_description(std::string_view stage) { return stage_info(stage).description; }

Profile profile_for_size(int width, int height) {
  return width <= pipe_emu::kPipe1993MaxSide && height <= pipe_emu::kPipe1993MaxSide
             ? Profile::kPipe1993
             : Profile::kWide;
}

PipeFixture::PipeFixture(int width, int height, int ring_frames)
    : in_(std::make_unique<detail::FixtureInputs>(width, height, ring_frames)) {}
PipeFixture::~PipeFixture() = default;
int PipeFixture::width() const { return in_->width; }
int PipeFixture::height() const { return in_->height; }
const PipeParams& PipeFixture::params() const { return in_->params; }
const HalideStatus& PipeFixture::halide() const { return in_->halide_status; }

const std::vector<WorkloadSpec>& PipeFixture::specs() {
  static const std::vector<WorkloadSpec> kSpecs = [] {
    std::vector<WorkloadSpec> v;
    for (const StageInfo& s : kStages) {
      // The scalar reference's time does not depend on the data, and its whole cycle is
      // stage by stage already: the two cycle variants leave it out.
      if (s.id != StageId::kCycleStagewise && s.id != StageId::kCycleNoisy)
        v.push_back({s.name, Impl::kScalar, 1});
      v.push_back({s.name, Impl::kSimd, 1});
      v.push_back({s.name, Impl::kSimdTbb, 2});
      if (s.has_peer) {
        v.push_back({s.name, Impl::kOpenCv, 1});
        v.push_back({s.name, Impl::kOpenCv, 2});
      }
      // The Halide peer has every stage and both cycles, on one thread.
      if (TRACKGRASP_HAVE_HALIDE && s.id != StageId::kCycleStagewise)
        v.push_back({s.name, Impl::kHalide, 1});
    }
    return v;
  }();
  return kSpecs;
}

std::unique_ptr<Workload> PipeFixture::make(const WorkloadSpec& spec) const {
  const StageInfo& info = stage_info(spec.stage);
  if (spec.threads < 1 || spec.threads > 64)
    throw core::Error("bench", "threads", "expected 1..64");
  const bool noisy = info.id == StageId::kCycleNoisy;
  const bool cycle = noisy || info.id == StageId::kCycle || info.id == StageId::kCycleStagewise;
  if (spec.impl == Impl::kHalide) {
    if (spec.threads != 1) throw core::Error("bench", "threads", "the Halide peer runs on 1");
    return make_halide_workload(*in_, info, cycle, noisy);
  }
  if (spec.impl == Impl::kOpenCv) {
    if (!info.has_peer) throw core::Error("bench", spec.stage, "has no OpenCV peer of its own");
    if (cycle) return make_opencv_cycle(*in_, spec.threads, noisy);
    return std::make_unique<OpenCvStageWorkload>(*in_, info.id, spec.threads);
  }
  if (cycle) {
    BackendKind backend = BackendKind::kFused;
    if (spec.impl == Impl::kScalar) backend = BackendKind::kScalar;
    if (info.id == StageId::kCycleStagewise) backend = BackendKind::kSimd;
    return std::make_unique<EmulatorWorkload>(*in_, backend, spec.threads, noisy);
  }
  return std::make_unique<KernelStageWorkload>(*in_, info.id, spec.impl, spec.threads);
}

}  // namespace trackgrasp::bench
