#include "trackgrasp/pipe_emu/emulator.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::pipe_emu {

struct PipeEmulator::Camera {
  Camera(BackendKind kind, const PipeParams& params, int width, int height, int row_threads)
      : backend(make_backend(kind, params, width, height, row_threads)),
        hist(params, width, height) {
    for (auto& p : digitized) p.reset(width, height);
    for (auto& p : smoothed) p.reset(width, height);
  }
  std::unique_ptr<Backend> backend;
  // Stage 3's frame buffer: slot (capture cycle mod 3).
  std::array<core::Plane<std::uint8_t>, 3> digitized;
  std::array<core::Plane<std::uint8_t>, 3> smoothed;
  Histograms hist;
};

struct PipeEmulator::Arena {
  explicit Arena(int threads) : arena(threads) {}
  tbb::task_arena arena;
};

PipeEmulator::PipeEmulator(const PipeParams& params, int width, int height, EmulatorOptions options)
    : params_(params), width_(width), height_(height), options_(options) {
  validate(params, width, height, "pipe");
  if (options.cameras < 1 || options.cameras > 16)
    throw core::Error("pipe", "cameras", "expected 1..16");
  if (options.threads < 1 || options.threads > 256)
    throw core::Error("pipe", "threads", "expected 1..256");
  latency_ = params.latency.total();
  // Cameras share the threads; what is left per camera may split its rows.
  const int row_threads = std::max(1, options.threads / options.cameras);
  for (int c = 0; c < options.cameras; ++c)
    cameras_.push_back(
        std::make_unique<Camera>(options.backend, params, width, height, row_threads));
  const std::size_t slots = static_cast<std::size_t>(latency_ + 1) * options.cameras;
  delay_.resize(slots);
  delay_filled_.assign(slots, 0);
  out_.reserve(static_cast<std::size_t>(options.cameras));
  if (options.threads > 1) {
    arena_ = std::make_unique<Arena>(options.threads);
    // TBB creates an arena's internals and its workers lazily, on first use; do that here so
    // that no step() — the first one included — allocates.
    arena_->arena.initialize();
    arena_->arena.execute([&] { tbb::parallel_for(0, options.threads, [](int) {}); });
  }
}

PipeEmulator::~PipeEmulator() = default;

void PipeEmulator::process_camera(int c, core::ConstImageView<std::uint8_t> frame,
                                  StageImages* stages, core::ConstImageView<std::uint8_t> keep) {
  Camera& cam = *cameras_[static_cast<std::size_t>(c)];
  const core::Cycles n = next_cycle_;
  const auto slot = [](core::Cycles k) { return static_cast<std::size_t>(k % 3); };
  // Stages 1–2 on the new frame, into its frame-buffer slot.
  cam.backend->ingest(frame, cam.digitized[slot(n)].view(), cam.smoothed[slot(n)].view());
  if (n < 2) return;  // stage 3: the buffer is not full yet

  const FrameSet frames{cam.smoothed[slot(n - 2)].cview(), cam.smoothed[slot(n - 1)].cview(),
                        cam.smoothed[slot(n)].cview(), keep};
  const Histograms* hist = &cam.hist;
  if (stages != nullptr) {
    for (int i = 0; i < 3; ++i) {
      core::copy_pixels(cam.digitized[slot(n - 2 + i)].cview(), stages->digitized[i].view());
      core::copy_pixels(cam.smoothed[slot(n - 2 + i)].cview(), stages->smoothed[i].view());
    }
    cam.backend->measure_stages(frames, *stages);
    hist = &stages->hist;
  } else {
    cam.backend->measure(frames, cam.hist);
  }
  const Centroid centroid = centroid_from_histograms(*hist);  // stage 12 (host)

  CameraMeasurement m;
  m.cycle_captured = n - 2;
  m.cycle_out = m.cycle_captured + latency_;
  m.camera = c;
  m.count = centroid.count;
  m.valid = centroid.valid;
  m.cx_px = centroid.cx_px;
  m.cy_px = centroid.cy_px;
  const std::size_t idx = static_cast<std::size_t>(m.cycle_out % (latency_ + 1)) * cameras_.size() +
                          static_cast<std::size_t>(c);
  delay_[idx] = m;
  delay_filled_[idx] = 1;
}

std::span<const CameraMeasurement> PipeEmulator::step(
    std::span<const core::ConstImageView<std::uint8_t>> frames, std::span<StageImages> stages,
    std::span<const core::ConstImageView<std::uint8_t>> keep) {
  const int ncam = options_.cameras;
  if (static_cast<int>(frames.size()) != ncam)
    throw core::Error("pipe", "frames",
                      "expected one frame per camera (" + std::to_string(ncam) + ")");
  for (const auto& f : frames)
    if (f.width != width_ || f.height != height_ || f.data == nullptr)
      throw core::Error("pipe", "frame size",
                        "expected " + std::to_string(width_) + "x" + std::to_string(height_));
  if (!stages.empty() && static_cast<int>(stages.size()) != ncam)
    throw core::Error("pipe", "stages", "expected one StageImages per camera");
  if (!keep.empty()) {
    if (static_cast<int>(keep.size()) != ncam)
      throw core::Error("pipe", "keep", "expected one keep mask per camera");
    for (const auto& k : keep)
      if (k.data != nullptr && (k.width != width_ || k.height != height_))
        throw core::Error("pipe", "keep mask size",
                          "expected " + std::to_string(width_) + "x" + std::to_string(height_));
  }

  auto run = [&](int c) {
    process_camera(
        c, frames[static_cast<std::size_t>(c)],
        stages.empty() ? nullptr : &stages[static_cast<std::size_t>(c)],
        keep.empty() ? core::ConstImageView<std::uint8_t>{} : keep[static_cast<std::size_t>(c)]);
  };
  if (arena_ && ncam > 1) {
    arena_->arena.execute([&] { tbb::parallel_for(0, ncam, run); });
  } else if (arena_) {
    arena_->arena.execute([&] { run(0); });
  } else {
    for (int c = 0; c < ncam; ++c) run(c);
  }
  computed_captured_ = next_cycle_ >= 2 ? next_cycle_ - 2 : -1;

  out_.clear();
  const std::size_t base = static_cast<std::size_t>(next_cycle_ % (latency_ + 1)) * cameras_.size();
  for (int c = 0; c < ncam; ++c) {
    const std::size_t idx = base + static_cast<std::size_t>(c);
    if (delay_filled_[idx] && delay_[idx].cycle_out == next_cycle_) {
      out_.push_back(delay_[idx]);  // capacity reserved: no allocation
      delay_filled_[idx] = 0;
    }
  }
  ++next_cycle_;
  return out_;
}

}  // namespace trackgrasp::pipe_emu
