// Example 1: the PIPE emulator on a video (or, with no argument, the built-in synthetic scene).
// Every cycle's centroid goes to stdout as CSV; the exit status says whether any came out and
// whether each came out exactly 15 cycles after the capture of its oldest frame (DESIGN §4).
//
//     01_pipe_on_video ../shared/data/vtest.avi > centroids.csv
#include <array>
#include <cstdio>
#include <exception>
#include <memory>
#include <trackgrasp/core/error.hpp>
#include <trackgrasp/pipe_emu/emulator.hpp>
#include <trackgrasp/pipe_emu/frame_source.hpp>
#include <trackgrasp/pipe_emu/synthetic_scene.hpp>

int main(int argc, char** argv) try {
  using namespace trackgrasp;
  constexpr int kSize = 256, kMaxCycles = 120;
  std::unique_ptr<pipe_emu::FrameSource> source =
      argc > 1 ? pipe_emu::open_video(argv[1])
               : pipe_emu::open_synthetic(pipe_emu::default_synthetic_scene(kSize, kSize, 0));
  pipe_emu::PipeEmulator pipe(pipe_emu::default_params(pipe_emu::Profile::kPipe1993), kSize, kSize,
                              {.cameras = 1});
  core::Plane<std::uint8_t> frame(kSize, kSize);
  std::printf("cycle_out,cycle_captured,cx_px,cy_px\n");
  int valid = 0;
  for (int n = 0; n < kMaxCycles && source->next(frame.view()); ++n) {
    const std::array<core::ConstImageView<std::uint8_t>, 1> frames = {frame.cview()};
    for (const pipe_emu::CameraMeasurement& m : pipe.step(frames)) {
      if (m.cycle_out != m.cycle_captured + 15) return 1;  // the paper's 0.25 s latency
      if (!m.valid) continue;
      std::printf("%lld,%lld,%.3f,%.3f\n", static_cast<long long>(m.cycle_out),
                  static_cast<long long>(m.cycle_captured), m.cx_px, m.cy_px);
      ++valid;
    }
  }
  std::fprintf(stderr, "01_pipe_on_video: %d centroids from %s\n", valid,
               source->describe().c_str());
  return valid > 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "01_pipe_on_video: %s\n", e.what());
  return 2;
}
