// A program outside the project, built against the *installed* trackgrasp: it runs the PIPE
// on the built-in synthetic scene and fails unless a centroid comes out 15 cycles after capture.
#include <array>
#include <cstdio>
#include <trackgrasp/pipe_emu/emulator.hpp>
#include <trackgrasp/pipe_emu/synthetic_scene.hpp>

int main() {
  using namespace trackgrasp;
  pipe_emu::PipeEmulator pipe(pipe_emu::default_params(pipe_emu::Profile::kPipe1993), 256, 256,
                              {.cameras = 1});
  pipe_emu::SyntheticScene scene(pipe_emu::default_synthetic_scene(256, 256, 0));
  core::Plane<std::uint8_t> frame(256, 256);
  int valid = 0;
  for (int n = 0; n < 40; ++n) {
    scene.render(n, frame.view());
    std::array<core::ConstImageView<std::uint8_t>, 1> frames = {frame.cview()};
    for (const auto& m : pipe.step(frames)) {
      if (m.cycle_out != m.cycle_captured + 15) return 1;
      valid += m.valid ? 1 : 0;
    }
  }
  std::printf("consumer: %d centroids\n", valid);
  return valid > 0 ? 0 : 1;
}
