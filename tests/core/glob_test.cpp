#include "trackgrasp/core/glob.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"

namespace trackgrasp::core {
namespace {

TEST(ExpandGlob, MatchesWildcardsInSortedOrderAndNothingWhenAbsent) {
  const auto dir = testing::make_scratch_dir("glob");
  for (const char* name : {"b02.png", "a10.png", "a02.png", "c.txt"})
    std::ofstream(dir / name) << "x";
  const auto pngs = expand_glob((dir / "*.png").string());
  ASSERT_EQ(pngs.size(), 3u);
  EXPECT_EQ(pngs[0].filename(), "a02.png");
  EXPECT_EQ(pngs[1].filename(), "a10.png");
  EXPECT_EQ(pngs[2].filename(), "b02.png");
  EXPECT_EQ(expand_glob((dir / "a?2.png").string()).size(), 1u);
  EXPECT_EQ(expand_glob((dir / "[ab]02.png").string()).size(), 2u);
  EXPECT_TRUE(expand_glob((dir / "*.jpg").string()).empty());
  EXPECT_TRUE(expand_glob((dir / "missing_dir" / "*.png").string()).empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::core
