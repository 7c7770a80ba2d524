// "Hot paths do not allocate per cycle": counts global operator new calls around step().
// The replacement operators below count every allocation in this test binary; they only
// forward to malloc/free, so other tests are unaffected.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
        long during = 0;
        int outputs = 0;
        for (int n = 0; n < 24; ++n) {
          s0.render(n, f0.view());
          s1.render(n, f1.view());
          const long before = g_allocations.load();
          outputs += static_cast<int>(pipe.step(frames).size());
          during += g_allocations.load() - before;
        }
        EXPECT_EQ(outputs, 2 * (24 - 15));  // the loop really ran the pipe
        EXPECT_EQ(during, 0) << "allocations inside step()";
      }
    }
  }
}

}  // namespace
}  // namespace trackgrasp::pipe_emu
