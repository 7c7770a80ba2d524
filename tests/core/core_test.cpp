#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "support/test_support.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/image.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::core {
namespace {

TEST(Ticks, OneBaseDividesTheVisionCycleMillisecondAndMicrosecondExactly) {
  EXPECT_EQ(kTicksPerCycle, 100'000);
  EXPECT_EQ(cycles_to_ticks(60), kTicksPerSecond);
  EXPECT_EQ(20 * kTicksPerMillisecond, 120'000);  // a 20 ms trajectory period
  EXPECT_DOUBLE_EQ(cycles_to_seconds(15), 0.25);  // the paper's vision latency
}

TEST(Plane, RowsAreAlignedAndStrideCoversTheWidth) {
  for (const int w : {1, 8, 63, 64, 65, 257, 2048}) {
    Plane<std::int16_t> p(w, 3);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p.row(0)) % kRowAlignment, 0u);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p.row(2)) % kRowAlignment, 0u);
    EXPECT_GE(p.stride_bytes(), static_cast<std::ptrdiff_t>(w * sizeof(std::int16_t)));
    EXPECT_EQ(p.row(2)[w - 1], 0);  // zero-filled
  }
}

TEST(ImageView, AddressesRowsByByteStride) {
  std::vector<std::uint8_t> buf(5 * 7, 0);
  ImageView<std::uint8_t> v{buf.data(), 5, 5, 7};  // stride 7 bytes, width 5
  v.at(4, 2) = 9;
  EXPECT_EQ(buf[2 * 7 + 4], 9);
  Plane<std::uint8_t> p(5, 5);
  copy_pixels<std::uint8_t>(v, p.view());
  EXPECT_TRUE(equal_pixels<std::uint8_t>(v, p.cview()));
  p.row(0)[0] = 1;
  EXPECT_FALSE(equal_pixels<std::uint8_t>(v, p.cview()));
}

TEST(AtomicFile, TargetAppearsOnlyOnCommit) {
  const auto dir = testing::make_scratch_dir("atomic");
  const auto target = dir / "out.csv";
  {
    AtomicFile f(target);
    f.stream() << "a,b\n1,2\n";
    EXPECT_FALSE(std::filesystem::exists(target));
    f.commit();
  }
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "a,b");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporary left
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, AbandonedWriteLeavesNothingBehind) {
  const auto dir = testing::make_scratch_dir("atomic_abandon");
  const auto target = dir / "out.csv";
  try {
    AtomicFile f(target);
    f.stream() << "half a file";
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, UnwritablePlaceIsAnErrorNamingTheFile) {
  try {
    AtomicFile f("/nonexistent_dir_for_trackgrasp/x.csv");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_for_trackgrasp/x.csv"),
              std::string::npos);
  }
}

TEST(Error, NamesSourceFieldAndExpectation) {
  const Error e("scenario.yml", "camera.fx", "expected a positive number");
  EXPECT_STREQ(e.what(), "scenario.yml: camera.fx: expected a positive number");
  EXPECT_EQ(e.field(), "camera.fx");
}

}  // namespace
}  // namespace trackgrasp::core
