// scripts/first_sight_table.py (scripts/first_sight_eval.sh): one row per layout and speed, with
// the closures before the first lap ends judged against the layout's own lap length.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/subprocess.hpp"

namespace trackgrasp {
namespace {

TEST(FirstSightTable, EachCellCountsSuccessTimeFirstLapCrossAndSafety) {
  if (!core::program_on_path("python3")) GTEST_SKIP() << "python3 is not installed";
  const auto dir = testing::make_scratch_dir("first_sight_table");
  std::filesystem::create_directories(dir / "default");
  // The stadium's lap is 2 x 0.3 m + 2 pi x 0.15 m = 1.54 m: 7.71 s at 20 cm/s.
  std::ofstream(dir / "default" / "results.csv")
      << "run,speed,seed,success,closed,time_to_closure_s,closure_cross_mm,safety_violations\n"
         "0,0.2,1,1,1,3.0,-2.0,0\n"
         "1,0.2,2,0,1,9.0,6.0,1\n"
         "2,0.2,3,0,0,-1,nan,0\n"
         "3,0.1,1,1,1,16.0,1.0,0\n";
  const auto r = testing::run_command(
      {"python3", std::string(TRACKGRASP_SOURCE_DIR) + "/scripts/first_sight_table.py",
       dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| stadium | 20 cm/s | 3 | 33 % | 6.00 s | 33 % | 4.0 mm | 1 |"),
            std::string::npos)
      << r.out;
  // 16 s at 10 cm/s is past the 15.4 s lap.
  EXPECT_NE(r.out.find("| stadium | 10 cm/s | 1 | 100 % | 16.00 s | 0 % | 1.0 mm | 0 |"),
            std::string::npos)
      << r.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp
