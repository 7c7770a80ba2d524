// `trackgrasp pipe`: run the PIPE emulator on video, image files or the built-in synthetic scene.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/run.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::apps {
namespace {

namespace pe = pipe_emu;

struct PipeFlags {
  std::string video, frames, video2, frames2;
  std::string size = "256x256";
  std::string profile = "pipe1993";
  std::string backend = "fused";
  int threads = 1;
  std::optional<std::int64_t> cycles;
  std::string csv, dump, dump_cycles = "0:4";
  std::string smooth = "3x3", border = "replicate", temporal = "I0-I1";
  std::optional<int> gradient_shift, lut_gain, threshold;
  std::vector<std::string> latency;
};

pe::PipeParams params_from(const PipeFlags& f) {
  pe::PipeParams p = pe::default_params(pe::parse_profile(f.profile, "--profile"));
  if (f.smooth == "3x3")
    p.smooth_kernel = pe::SmoothKernel::kBinomial3x3;
  else if (f.smooth == "5x5")
    p.smooth_kernel = pe::SmoothKernel::kBinomial5x5;
  else
    throw core::Error("--smooth", f.smooth, "expected 3x3 or 5x5");
  if (f.border == "replicate")
    p.border = pe::Border::kReplicate;
  else if (f.border == "zero")
    p.border = pe::Border::kZero;
  else
    throw core::Error("--border", f.border, "expected replicate or zero");
  if (f.temporal == "I0-I1")
    p.temporal_pair = pe::TemporalPair::kI0I1;
  else if (f.temporal == "I1-I2")
    p.temporal_pair = pe::TemporalPair::kI1I2;
  else if (f.temporal == "I0-I2")
    p.temporal_pair = pe::TemporalPair::kI0I2;
  else
    throw core::Error("--temporal", f.temporal, "expected I0-I1, I1-I2 or I0-I2");
  if (f.gradient_shift) p.gradient_shift = *f.gradient_shift;
  if (f.lut_gain) p.lut_gain = *f.lut_gain;
  if (f.threshold) p.threshold = *f.threshold;
  for (const auto& kv : f.latency) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw core::Error("--latency", kv, "expected STAGE=CYCLES");
    const std::string name = kv.substr(0, eq);
    bool found = false;
    for (int i = 0; i < pe::kStageCount; ++i) {
      if (pe::stage_name(static_cast<pe::Stage>(i)) == name) {
        p.latency.cycles[static_cast<std::size_t>(i)] =
            parse_int(kv.substr(eq + 1), "--latency " + name);
        found = true;
      }
    }
    if (!found)
      throw core::Error("--latency", name, "unknown stage (expected one of digitize, smooth, ...)");
  }
  return p;
}

std::unique_ptr<pe::FrameSource> open_source(const std::string& video, const std::string& frames,
                                             const char* which) {
  if (!video.empty() && !frames.empty())
    throw core::Error(which, "", "give a video or a frame glob, not both");
  if (!video.empty()) return pe::open_video(video);
  if (!frames.empty()) return pe::open_frames(frames);
  return nullptr;
}

void run(const PipeFlags& f) {
  pe::PipeRunRequest req;
  const Size size = parse_size(f.size, "--size");
  req.width = size.width;
  req.height = size.height;
  req.params = params_from(f);
  pe::validate(req.params, req.width, req.height, "--size/--profile");
  req.backend = pe::parse_backend(f.backend, "--backend");
  if (f.threads < 1 || f.threads > 256)
    throw core::Error("--threads", std::to_string(f.threads), "expected 1..256");
  req.threads = f.threads;
  if (f.video.empty() && f.frames.empty() && (!f.video2.empty() || !f.frames2.empty()))
    throw core::Error("--video2/--frames2", "", "camera 1 needs camera 0 (--video or --frames)");
  bool synthetic = false;
  if (auto s = open_source(f.video, f.frames, "--video/--frames")) {
    req.sources.push_back(std::move(s));
    if (auto s2 = open_source(f.video2, f.frames2, "--video2/--frames2"))
      req.sources.push_back(std::move(s2));
  } else {
    synthetic = true;  // the built-in scene: two cameras, 5 s unless --cycles says otherwise
    for (int c = 0; c < 2; ++c)
      req.sources.push_back(
          pe::open_synthetic(pe::default_synthetic_scene(req.width, req.height, c)));
  }
  req.max_cycles =
      f.cycles ? f.cycles : (synthetic ? std::optional<std::int64_t>(300) : std::nullopt);
  if (!f.csv.empty()) req.csv = f.csv;
  if (!f.dump.empty()) {
    req.dump_dir = f.dump;
    const Range r = parse_range(f.dump_cycles, "--dump-cycles");
    req.dump_first = r.first;
    req.dump_last = r.last;
  }
  std::vector<std::string> described;
  for (const auto& s : req.sources) described.push_back(s->describe());
  const int ncam = static_cast<int>(req.sources.size());
  const auto summary = pe::run_pipe(std::move(req));

  std::printf(
      "pipe: %d camera(s), %dx%d, profile %s, backend %s, %d thread(s), latency %d cycles\n", ncam,
      size.width, size.height, f.profile.c_str(), f.backend.c_str(), f.threads,
      params_from(f).latency.total());
  for (int c = 0; c < ncam; ++c)
    std::printf("  camera %d: %s — %lld rows, %lld with a centroid\n", c,
                described[static_cast<std::size_t>(c)].c_str(),
                static_cast<long long>(summary.rows[static_cast<std::size_t>(c)]),
                static_cast<long long>(summary.valid[static_cast<std::size_t>(c)]));
  std::printf("  %lld cycles, host %.1f us per cycle (%.0fx the 1/60 s budget)%s%s\n",
              static_cast<long long>(summary.cycles), summary.host_us_per_cycle,
              summary.host_us_per_cycle > 0 ? (1e6 / 60.0) / summary.host_us_per_cycle : 0.0,
              f.csv.empty() ? "" : ", csv ", f.csv.c_str());
  if (summary.dumped_cycles > 0)
    std::printf("  dumped %lld cycle(s) into %s\n", static_cast<long long>(summary.dumped_cycles),
                f.dump.c_str());
}

}  // namespace

void add_pipe_command(CLI::App& app) {
  auto f = std::make_shared<PipeFlags>();
  CLI::App* cmd = app.add_subcommand(
      "pipe",
      "Run the PIPE emulator (smooth, 3-frame buffer, gradients, normal-flow LUT, threshold,\n"
      "isolated-pixel removal, ramp-AND, histograms) and write one centroid per camera per cycle.\n"
      "With no input it runs the built-in synthetic scene (two cameras, 300 cycles).");
  cmd->footer(
      "Examples:\n"
      "  trackgrasp pipe --csv centroids.csv\n"
      "  trackgrasp pipe --video vtest.avi --csv vtest.csv --dump dumps --dump-cycles 30:32\n"
      "  trackgrasp pipe --frames 'left*.jpg' --frames2 'right*.jpg' --profile wide --size "
      "640x480");
  cmd->add_option("--video", f->video,
                  "Camera 0 from a video file (anything OpenCV's VideoCapture reads)");
  cmd->add_option("--frames", f->frames, "Camera 0 from image files matching a glob (sorted)");
  cmd->add_option("--video2", f->video2, "Camera 1 from a video file");
  cmd->add_option("--frames2", f->frames2, "Camera 1 from image files matching a glob");
  cmd->add_option("--size", f->size, "Frame size WxH; input is converted to grey and resized")
      ->capture_default_str();
  cmd->add_option("--profile", f->profile,
                  "pipe1993 (≤256x256, 8-bit, 16-bit wrapping bins) or wide")
      ->capture_default_str();
  cmd->add_option("--backend", f->backend, "scalar | simd | fused (bit-identical results)")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "TBB threads (cameras, then row bands, in parallel)")
      ->capture_default_str();
  cmd->add_option("--cycles", f->cycles,
                  "Stop after this many captured frames (synthetic default 300)");
  cmd->add_option("--csv", f->csv,
                  "Write centroids: cycle_out,cycle_captured,camera,count,cx_px,cy_px");
  cmd->add_option("--dump", f->dump,
                  "Write every stage's image, the histograms and a contact sheet into DIR");
  cmd->add_option("--dump-cycles", f->dump_cycles, "Range A:B of cycle_captured to dump")
      ->capture_default_str();
  cmd->add_option("--smooth", f->smooth, "Stage 2 kernel: 3x3 or 5x5 binomial")
      ->capture_default_str();
  cmd->add_option("--border", f->border, "Stencil border: replicate or zero")
      ->capture_default_str();
  cmd->add_option("--temporal", f->temporal, "Stage 4 frames: I0-I1, I1-I2 or I0-I2")
      ->capture_default_str();
  cmd->add_option("--gradient-shift", f->gradient_shift, "Stage 5: |Sobel| >> N (default 2)");
  cmd->add_option("--lut-gain", f->lut_gain, "Stage 7: K in V = K*It/D (default 16)");
  cmd->add_option("--threshold", f->threshold, "Stage 8: T, moving where V >= T (default 10)");
  cmd->add_option("--latency", f->latency,
                  "Stage latency STAGE=CYCLES, repeatable (e.g. readout=3)");
  cmd->callback([f] { run(*f); });
}

}  // namespace trackgrasp::apps
