// filter-eval (sim/filter_eval.hpp): scoring against known errors, the grid and its order,
// tuning on seed 0, determinism, the files (and plots when gnuplot is present), bad configs.
#include "trackgrasp/sim/filter_eval.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/pixel_count.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::sim {
namespace {

/// A "filter" that knows the truth and adds a fixed offset across (or along) the track.
class OracleFilter final : public tracking::TrackingFilter {
 public:
  OracleFilter(const EvalRun& run, double across_m, double along_m)
      : run_(run), across_(across_m), along_(along_m) {}
  std::string_view name() const override { return "oracle"; }
  void update(core::Ticks, const std::optional<core::Vec3>&) override {}
  tracking::FilterOutput predict(core::Ticks t) const override {
    const TruthPoint p = run_.truth_at(t);
    tracking::FilterOutput o;
    o.initialised = true;
    o.p_W = p.p_W + across_ * p.normal_W + along_ * p.tangent_W;
    return o;
  }
  void reset() override {}

 private:
  const EvalRun& run_;
  double across_, along_;
};

EvalRun short_run() {
  EvalCase c;
  c.duration_s = 20.0;
  c.speed_mps = 0.3;
  return make_eval_run(EvalTrack(), c);
}

TEST(FilterEvalScoring, SplitsAKnownErrorIntoAlongAndCross) {
  const EvalRun run = short_run();
  OracleFilter f(run, 0.003, 0.004);
  std::vector<std::vector<ErrorSample>> errors;
  score_filter(f, run, {0.35, 0.1}, 2.0, errors);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].size(), 18u * 60u + 1u);  // t = 2 s … 20 s
  const ErrorSummary s = summarise(errors[0]);
  EXPECT_NEAR(s.rms_mm, 5.0, 1e-9);
  EXPECT_NEAR(s.max_mm, 5.0, 1e-9);
  EXPECT_NEAR(s.p95_mm, 5.0, 1e-9);
  EXPECT_NEAR(s.cross_rms_mm, 3.0, 1e-9);
  EXPECT_NEAR(s.along_rms_mm, 4.0, 1e-9);
  EXPECT_NEAR(s.vertical_rms_mm, 0.0, 1e-9);
  EXPECT_EQ(s.zone_n[0] + s.zone_n[1] + s.zone_n[2], s.n);
  EXPECT_GT(s.zone_n[0], 0u);
  EXPECT_GT(s.zone_n[1], 0u);
  EXPECT_GT(s.zone_n[2], 0u);
}

TEST(FilterEvalScoring, SummaryOfKnownNumbers) {
  std::vector<ErrorSample> e;
  for (int i = 1; i <= 100; ++i) e.push_back({i * 1e-3, 0.0, i * 1e-3, 0.0, Zone::kCurve});
  const ErrorSummary s = summarise(e);
  EXPECT_NEAR(s.p95_mm, 95.0, 1e-9);  // nearest rank
  EXPECT_NEAR(s.max_mm, 100.0, 1e-9);
  EXPECT_NEAR(s.rms_mm, std::sqrt(338350.0 / 100.0), 1e-9);  // Σi² = 338350
  EXPECT_EQ(s.zone_n[1], 100u);
  EXPECT_EQ(summarise({}).n, 0u);
}

FilterEvalConfig tiny() {
  FilterEvalConfig c = FilterEvalConfig::quick();
  c.filters = {"abg", "ctrv", "best"};
  c.cases = {EvalCaseKind::kSteady, EvalCaseKind::kDropout};
  c.duration_s = 25.0;
  return c;
}

TEST(FilterEval, RowsCoverTheGridInOrderAndAreDeterministic) {
  const FilterEvalConfig c = tiny();
  const FilterEvalResult a = run_filter_eval(c);
  ASSERT_EQ(a.rows.size(), 3u * 2u * 2u * 1u * 2u);
  EXPECT_EQ(a.rows.front().filter, "abg");
  EXPECT_EQ(a.rows.back().filter, "best");
  EXPECT_EQ(a.rows[1].horizon_s, 0.1);
  for (const auto& row : a.rows) {
    EXPECT_GT(row.e.n, 0u);
    EXPECT_GT(row.e.rms_mm, 0.0);
    EXPECT_LE(row.e.rms_mm, row.e.max_mm);
    EXPECT_LE(row.e.p95_mm, row.e.max_mm);
    // Tuned baselines carry their parameters; `best` runs with its defaults.
    EXPECT_EQ(row.params.empty(), row.filter == "best") << row.filter;
  }
  const FilterEvalResult b = run_filter_eval(c);
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].e.rms_mm, b.rows[i].e.rms_mm);
    EXPECT_EQ(a.rows[i].params, b.rows[i].params);
  }
  EXPECT_FALSE(a.arc.t_s.empty());
  EXPECT_FALSE(a.rice.s_m.empty());
  EXPECT_EQ(a.xy.pred_x.size(), 3u);
}

TEST(FilterEval, TuningNeverMakesABaselineWorseOnItsTuningSeed) {
  FilterEvalConfig c = tiny();
  c.filters = {"cv"};
  c.cases = {EvalCaseKind::kSteady};
  c.seeds = 1;
  const FilterEvalResult tuned = run_filter_eval(c);
  c.tune = false;
  const FilterEvalResult plain = run_filter_eval(c);
  // Seeds differ (tuning uses 0, evaluation 1), so compare loosely: tuning may not be a loss
  // of more than 5% on a fresh seed, and on this grid it is a clear gain for cv at 30 cm/s.
  EXPECT_LT(tuned.rows[2].e.rms_mm, 1.05 * plain.rows[2].e.rms_mm);
  EXPECT_TRUE(plain.rows[2].params.empty());
}

TEST(FilterEval, WritesTablesAndPlotDataAtomically) {
  const auto dir = std::filesystem::temp_directory_path() / "trackgrasp_filter_eval_test";
  std::filesystem::remove_all(dir);
  const FilterEvalResult r = run_filter_eval(tiny());
  const auto pngs = write_filter_eval(r, dir / "nested");
  for (const char* f :
       {"results.csv", "results.md", "tuned_params.csv", "arc_length.dat", "rice_histogram.dat",
        "xy_trajectory.dat", "arc_length.gp", "rice_histogram.gp", "xy_trajectory.gp"})
    EXPECT_TRUE(std::filesystem::exists(dir / "nested" / f)) << f;
  for (const auto& e : std::filesystem::directory_iterator(dir / "nested"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  std::ifstream csv(dir / "nested" / "results.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("filter,params,case,speed_mps,sigma_m,horizon_s,n,rms_mm", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, static_cast<int>(r.rows.size()));
  std::ifstream md(dir / "nested" / "results.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("## steady, horizon 0.35 s"), std::string::npos);
  EXPECT_NE(text.str().find("| best |"), std::string::npos);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_EQ(pngs.size(), 3u);
    for (const auto& p : pngs) EXPECT_GT(std::filesystem::file_size(p), 1000u) << p;
  } else {
    EXPECT_TRUE(pngs.empty());
  }
  std::filesystem::remove_all(dir);
}

TEST(FilterEval, TheXyPlotGivesEachFilterItsColourAndLeavesOutTheOmittedOnes) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot is not installed: no plot to look at";
  FilterEvalConfig c = tiny();
  c.filters = {"abg", "paper", "best"};
  c.cases = {EvalCaseKind::kSteady};
  c.seeds = 1;
  const auto dir = std::filesystem::temp_directory_path() / "trackgrasp_filter_eval_xy_test";
  std::filesystem::remove_all(dir);
  // The paper filter's colour (#d62728) and best's (#1f77b4), counted in the PNG.
  const auto count = [](const std::filesystem::path& png, int r, int g, int b) {
    const cv::Mat m = cv::imread(png.string());
    EXPECT_FALSE(m.empty()) << png;
    return testing::pixels_near(m, r, g, b, 8);
  };
  write_filter_eval(run_filter_eval(c), dir / "all");
  c.xy_omit = {"paper"};
  const FilterEvalResult omitted = run_filter_eval(c);
  write_filter_eval(omitted, dir / "omit");
  EXPECT_GT(count(dir / "all" / "xy_trajectory.png", 0xd6, 0x27, 0x28), 50);
  EXPECT_LT(count(dir / "omit" / "xy_trajectory.png", 0xd6, 0x27, 0x28), 5);
  EXPECT_GT(count(dir / "omit" / "xy_trajectory.png", 0x1f, 0x77, 0xb4), 50);
  // The data keeps every filter's columns (the omission is the plot's only).
  std::ifstream dat(dir / "omit" / "xy_trajectory.dat");
  std::string header;
  std::getline(dat, header);
  EXPECT_NE(header.find("paper_x paper_y"), std::string::npos) << header;
  std::filesystem::remove_all(dir);
}

TEST(FilterEval, BadConfigurationsAreErrorsNamingTheField) {
  auto field_of = [](FilterEvalConfig c) {
    try {
      c.validate();
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("no error");
  };
  FilterEvalConfig c;
  c.filters = {"kalmann"};
  EXPECT_EQ(field_of(c), "kalmann");
  c = {};
  c.speeds_mps = {0.2, -0.1};
  EXPECT_EQ(field_of(c), "speeds");
  c = {};
  c.seeds = 0;
  EXPECT_EQ(field_of(c), "seeds");
  c = {};
  c.filters = {"abg", "best"};
  c.xy_omit = {"paper"};  // not evaluated
  EXPECT_EQ(field_of(c), "xy-omit");
  c = {};
  c.settle_s = 100.0;
  EXPECT_EQ(field_of(c), "settle");
  c = {};
  c.sigmas_m = {};
  EXPECT_EQ(field_of(c), "sigmas");
  EXPECT_EQ(field_of(FilterEvalConfig{}), "no error");
}

}  // namespace
}  // namespace trackgrasp::sim
