// "Hot paths do not allocate per cycle": counts global operator new calls around step()
// (bench/alloc_counter.hpp: this binary links the counting replacements).
#include <gtest/gtest.h>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {
namespace {

TEST(PipeEmulatorHotPath, StepAllocatesNothingAfterConstruction) {
  for (const BackendKind b : {BackendKind::kScalar, BackendKind::kSimd, BackendKind::kFused}) {
    for (const Profile profile : {Profile::kPipe1993, Profile::kWide}) {
      for (const int threads : {1, 2}) {
        SCOPED_TRACE(std::string(backend_name(b)) + " " + std::string(profile_name(profile)) +
                     " threads " + std::to_string(threads));
        PipeEmulator pipe(default_params(profile), 256, 256,
                          {.cameras = 2, .backend = b, .threads = threads});
        SyntheticScene s0(default_synthetic_scene(256, 256, 0)),
            s1(default_synthetic_scene(256, 256, 1));
        core::Plane<std::uint8_t> f0(256, 256), f1(256, 256);
        const std::array<core::ConstImageView<std::uint8_t>, 2> frames = {f0.cview(), f1.cview()};
        std::int64_t during = 0;
        int outputs = 0;
        for (int n = 0; n < 24; ++n) {
          s0.render(n, f0.view());
          s1.render(n, f1.view());
          const auto before = bench::operator_new_calls();
          outputs += static_cast<int>(pipe.step(frames).size());
          during += bench::operator_new_calls() - before;
        }
        EXPECT_EQ(outputs, 2 * (24 - 15));  // the loop really ran the pipe
        EXPECT_EQ(during, 0) << "allocations inside step()";
      }
    }
  }
}

}  // namespace
}  // namespace trackgrasp::pipe_emu
