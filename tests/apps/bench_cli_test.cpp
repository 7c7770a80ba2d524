// `trackgrasp bench pipe` end to end: a quick run writes every stage / impl record with its
// metadata; bad flags fail with one line and leave no JSON behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <tuple>

#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

// Runs the CLI with `args`, stdout and stderr into `log`; returns the exit code.
int run_cli(const std::string& args, const fs::path& log) {
  const std::string cmd =
      std::string("\"") + TRACKGRASP_CLI + "\" " + args + " > \"" + log.string() + "\" 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Names of the files in `dir` (to check that no temporary is left behind either).
std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

using Key = std::tuple<std::string, std::string, int>;  // stage, impl, threads

// What the issue asks for, written out independently of the implementation's spec list; with
// `halide` (the peer was built and ran bit-exact) every stage but cycle_stagewise has a Halide
// record on one thread.
std::set<Key> expected_records(bool halide) {
  std::set<Key> keys;
  const auto all = [&](const std::string& stage, bool opencv) {
    keys.insert({stage, "scalar", 1});
    keys.insert({stage, "simd", 1});
    keys.insert({stage, "simd_tbb", 2});
    if (opencv) {
      keys.insert({stage, "opencv", 1});
      keys.insert({stage, "opencv", 2});
    }
  };
  for (const char* s : {"digitize", "smooth", "temporal", "spatial", "denominator", "lut",
                        "threshold", "isolated", "centroid", "cycle"})
    all(s, true);
  all("ramp_and", false);  // no OpenCV call of its own: cv::moments covers stages 10–12
  all("histogram", false);
  keys.insert({"cycle_stagewise", "simd", 1});
  keys.insert({"cycle_stagewise", "simd_tbb", 2});
  // The whole cycle again on frames with sensor noise: ours and the peer.
  for (const Key& k : {Key{"cycle_noisy", "simd", 1}, Key{"cycle_noisy", "simd_tbb", 2},
                       Key{"cycle_noisy", "opencv", 1}, Key{"cycle_noisy", "opencv", 2}})
    keys.insert(k);
  if (halide)
    for (const char* s :
         {"digitize", "smooth", "temporal", "spatial", "denominator", "lut", "threshold",
          "isolated", "ramp_and", "histogram", "centroid", "cycle", "cycle_noisy"})
      keys.insert({s, "halide", 1});
  return keys;
}

class BenchPipeCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = trackgrasp::testing::make_scratch_dir("bench_cli"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(BenchPipeCli, QuickRunWritesEveryStageAndImplWithPositiveTimesAndMetadata) {
  const fs::path json_path = dir_ / "pipe.json";
  const fs::path log = dir_ / "log.txt";
  ASSERT_EQ(run_cli("bench pipe --quick --sizes 64 --json \"" + json_path.string() + "\"", log), 0)
      << read_text(log);
  EXPECT_EQ(files_in(dir_), (std::set<std::string>{"pipe.json", "log.txt"}));
  const std::string table = read_text(log);
  EXPECT_NE(table.find("cycle_stagewise"), std::string::npos) << table;
  EXPECT_NE(table.find("Targets"), std::string::npos) << table;

  const nlohmann::json j = nlohmann::json::parse(read_text(json_path));
  std::set<Key> seen;
  for (const auto& r : j.at("records")) {
    const Key k{r.at("stage").get<std::string>(), r.at("impl").get<std::string>(),
                r.at("threads").get<int>()};
    EXPECT_TRUE(seen.insert(k).second) << "duplicate record " << r.dump();
    EXPECT_EQ(r.at("width").get<int>(), 64);
    EXPECT_EQ(r.at("height").get<int>(), 64);
    const double us = r.at("us_per_cycle").get<double>();
    EXPECT_TRUE(std::isfinite(us) && us > 0.0) << r.dump();
  }
  // The Halide peer: built or not, the JSON says so; where built, it ran bit-exact at 64².
  const nlohmann::json& halide = j.at("halide");
  const bool halide_built = halide.at("built").get<bool>();
  if (halide_built) {
    ASSERT_EQ(halide.at("sizes").size(), 1u) << halide.dump();
    EXPECT_TRUE(halide.at("sizes")[0].at("bit_exact").get<bool>()) << halide.dump();
    EXPECT_GT(halide.at("sizes")[0].at("compile_ms").get<double>(), 0.0);
    EXPECT_NE(table.find("hl/simd"), std::string::npos) << table;
  } else {
    EXPECT_NE(table.find("Halide peer: not built (libhalide14-0-dev missing)"), std::string::npos)
        << table;
  }
  for (const auto& r : j.at("records")) {
    if (r.at("impl") == "simd" && (r.at("stage") == "cycle" || r.at("stage") == "cycle_noisy")) {
      EXPECT_EQ(r.at("ratio_vs_halide").is_number(), halide_built) << r.dump();
    }
  }
  EXPECT_EQ(seen, expected_records(halide_built));

  EXPECT_FALSE(j.at("cpu_model").get<std::string>().empty());
  EXPECT_FALSE(j.at("simd_target").get<std::string>().empty());
  EXPECT_TRUE(
      std::regex_match(j.at("highway_version").get<std::string>(), std::regex(R"(\d+\.\d+\.\d+)")));
  EXPECT_FALSE(j.at("trackgrasp_version").get<std::string>().empty());
  EXPECT_TRUE(std::regex_match(j.at("date").get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")));
  EXPECT_FALSE(j.at("timing_method").at("description").get<std::string>().empty());
  EXPECT_NE(j.at("opencv_threads").get<std::string>().find("setNumThreads(1)"), std::string::npos);
  EXPECT_EQ(j.at("threads"), nlohmann::json::array({1, 2}));
  // Every issue target is stated; at 64² none of their sizes was measured, so none is met.
  for (const char* t : {"cycle_256_us", "cycle_vs_opencv_every_size", "cycle_2048_us"}) {
    ASSERT_TRUE(j.at("targets").contains(t)) << t;
    EXPECT_FALSE(j.at("targets").at(t).at("met").get<bool>()) << t;
    EXPECT_TRUE(j.at("targets").at(t).at("measured").is_null()) << t;
    EXPECT_FALSE(j.at("targets").at(t).at("on_noisy_frames").at("met").get<bool>()) << t;
  }
}

TEST_F(BenchPipeCli, BadSizesExitNonZeroWithOneLineAndNoJson) {
  const fs::path json_path = dir_ / "pipe.json";
  for (const char* sizes : {"0", "abc", "64,,128", "-64", "64x", "", "99999"}) {
    SCOPED_TRACE(std::string("--sizes '") + sizes + "'");
    const fs::path log = dir_ / "log.txt";
    EXPECT_EQ(run_cli(std::string("bench pipe --quick --sizes '") + sizes + "' --json \"" +
                          json_path.string() + "\"",
                      log),
              2);
    const std::string out = read_text(log);
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_NE(out.find("--sizes"), std::string::npos) << out;
    EXPECT_EQ(files_in(dir_), std::set<std::string>{"log.txt"});
  }
}

TEST_F(BenchPipeCli, UnwritableJsonPathExitsNonZeroAndWritesNothing) {
  for (const fs::path& target : {dir_ / "no_such_folder" / "pipe.json", dir_}) {
    SCOPED_TRACE(target.string());
    const fs::path log = dir_ / "log.txt";
    EXPECT_EQ(run_cli("bench pipe --quick --sizes 64 --json \"" + target.string() + "\"", log), 2);
    const std::string out = read_text(log);
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_NE(out.find("--json"), std::string::npos) << out;
    EXPECT_EQ(files_in(dir_), std::set<std::string>{"log.txt"});
  }
}

}  // namespace
