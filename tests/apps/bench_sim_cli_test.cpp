// `trackgrasp bench sim --quick`: one record per vision mode with a positive ratio, the target
// and whether the run grasped; JSON written atomically.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

TEST(BenchSimCli, QuickRunReportsEveryModeAgainstItsTarget) {
  const auto dir = testing::make_scratch_dir("bench_sim_cli");
  const auto json = dir / "sim.json";
  const auto r =
      testing::run_command({TRACKGRASP_CLI, "bench", "sim", "--quick", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sim/wall"), std::string::npos) << r.out;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("benchmark"), "sim");
  std::set<std::string> modes;
  for (const auto& rec : j.at("records")) {
    modes.insert(rec.at("mode").get<std::string>());
    EXPECT_GT(rec.at("sim_over_wall").get<double>(), 0.0);
    EXPECT_GT(rec.at("target_sim_over_wall").get<double>(), 0.0);
    EXPECT_GT(rec.at("wall_s_median").get<double>(), 0.0);
  }
  EXPECT_TRUE(modes.count("model"));
  EXPECT_TRUE(modes.count("render"));
  EXPECT_TRUE(modes.count("render+cal"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp
