// `trackgrasp bench sim --quick`: one record per vision mode with a positive ratio, the target
// and whether the run grasped, the per-cycle breakdown; JSON written atomically.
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
    // A reference record (render-whole: whole frames) has no target of its own.
    if (!rec.value("reference", false)) {
      EXPECT_GT(rec.at("target_sim_over_wall").get<double>(), 0.0);
    }
    EXPECT_GT(rec.at("wall_s_median").get<double>(), 0.0);
    // The per-cycle breakdown adds up to the wall time per cycle (it has a rest term, "other").
    double sum = 0.0;
    for (const auto& [part, us] : rec.at("us_per_cycle").items())
      if (part != "total") sum += us.get<double>();
    EXPECT_NEAR(sum, rec.at("us_per_cycle").at("total").get<double>(),
                0.05 * rec.at("us_per_cycle").at("total").get<double>())
        << rec.at("mode");
  }
  EXPECT_TRUE(modes.count("model"));
  EXPECT_TRUE(modes.count("render"));
  EXPECT_TRUE(modes.count("render-whole"));
  EXPECT_TRUE(modes.count("render+ego"));
  EXPECT_TRUE(modes.count("render-hover"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp
