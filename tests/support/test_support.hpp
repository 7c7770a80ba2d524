#pragma once
// Helpers shared by the test suites: seeded random images and the sample-data folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/image.hpp"

namespace trackgrasp::testing {

/// A plane of uniformly random values in [lo, hi], reproducible from `seed`. When `stride_pad`
/// is true the view's stride is deliberately larger than the plane's default alignment padding
/// would make it — callers use `view()` of the returned plane as usual.
template <typename T>
core::Plane<T> random_plane(int width, int height, std::uint32_t seed, int lo, int hi) {
  core::Plane<T> p(width, height);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(lo, hi);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) p.row(y)[x] = static_cast<T>(dist(rng));
  return p;
}

/// A 640 x 480 rig with OpenCV-sample-like intrinsics and distortion, camera 0 posed off the
/// world's axes and camera 1 0.95 m to its right, turned 0.2 rad about (nearly) y.
core::StereoRig sample_rig();

/// Random 640 x 480 intrinsics for `camera` (fx in [fx_lo, fx_lo + fx_span], fy within ±10 %,
/// principal point within 20 px of the centre) and, when `distorted`, a moderate distortion
/// that stays monotonic over normalised |x|, |y| < 0.6. The pose is left to the caller.
void randomize_intrinsics(std::mt19937& rng, core::PinholeCamera& camera, bool distorted,
                          double fx_lo, double fx_span);

/// The folder named by TRACKGRASP_TEST_DATA, or nothing when the variable is unset.
std::optional<std::filesystem::path> test_data_dir();

/// Why a test that needs `file` from the sample data skips when TRACKGRASP_TEST_DATA is unset.
std::string missing_test_data_reason(const std::string& file);

/// What a command printed and how it ended.
struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

/// Runs `argv` (no shell: arguments are passed as they are) and collects its output.
CommandResult run_command(const std::vector<std::string>& argv);
/// The same, sending `signal` to the program after `after_s` seconds (if it still runs).
CommandResult run_command_then_signal(const std::vector<std::string>& argv, double after_s,
                                      int signal);

/// A unique empty scratch folder under the build tree's temp area, removed by the caller's
/// fixture (or left for inspection when a test fails).
std::filesystem::path make_scratch_dir(const std::string& name);

#ifdef TRACKGRASP_FUZZ_REGRESSIONS
/// The inputs that once crashed (or exhausted) fuzz target `target`, kept in
/// fuzz/regressions/<target>/ (sorted; none when the folder is absent).
inline std::vector<std::filesystem::path> fuzz_regression_inputs(const std::string& target) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir = std::filesystem::path(TRACKGRASP_FUZZ_REGRESSIONS) / target;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}
#endif

/// A shipped scenario, scenarios/<name> in the source tree (this header's folder is tests/support;
/// CMake passes absolute source paths).
inline std::filesystem::path repo_scenario(const std::string& name) {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "scenarios" /
         name;
}

/// The bytes of `file` as a string (empty when it cannot be read).
inline std::string read_file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace trackgrasp::testing

/// Skips (with a clear reason) when TRACKGRASP_TEST_DATA is unset; fails when it is set but
/// `file` is not in it. Binds `var` to the file's full path.
#define TRACKGRASP_REQUIRE_DATA_FILE(var, file)                            \
  const auto var##_dir = ::trackgrasp::testing::test_data_dir();           \
  if (!var##_dir) {                                                        \
    GTEST_SKIP() << "skipped, no sample data: "                            \
                 << ::trackgrasp::testing::missing_test_data_reason(file); \
  }                                                                        \
  const std::filesystem::path var = *var##_dir / (file);                   \
  ASSERT_TRUE(std::filesystem::exists(var)) << var << " is missing from TRACKGRASP_TEST_DATA"
