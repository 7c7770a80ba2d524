// `trackgrasp sim --record FILE`: the MCAP recording read back by an independent reader —
// Foxglove's @mcap/core under Node (tests/interop/read_mcap.mjs; scripts/setup.sh installs Node
// and the npm packages) — and bad input that must leave no output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

namespace fs = std::filesystem;
using testing::run_command;

const fs::path kReader = fs::path(TRACKGRASP_SOURCE_DIR) / "tests" / "interop" / "read_mcap.mjs";
const fs::path kModules =
    fs::path(TRACKGRASP_SOURCE_DIR) / "tests" / "interop" / "node" / "node_modules";

/// Why the reader cannot run here ("" when it can): Node on the PATH and the npm packages.
std::string reader_missing() {
  bool node = false;
  std::stringstream path(std::getenv("PATH") ? std::getenv("PATH") : "");
  for (std::string dir; std::getline(path, dir, ':');)
    if (!dir.empty() && ::access((fs::path(dir) / "node").c_str(), X_OK) == 0) node = true;
  if (!node) return "node is not on the PATH (scripts/setup.sh installs nodejs)";
  if (!fs::exists(kModules / "@mcap" / "core"))
    return kModules.string() + " lacks @mcap/core (scripts/setup.sh runs npm ci there)";
  return "";
}

/// Data rows of a CSV with a header row.
int csv_rows(const fs::path& file) {
  std::ifstream in(file);
  int n = -1;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ++n;
  return n;
}

struct Recorded {
  fs::path mcap, out;
  int cycles = 0, transitions = 0;
};

Recorded record(const fs::path& dir, const std::string& name,
                const std::vector<std::string>& extra) {
  Recorded r{dir / (name + ".mcap"), dir / name};
  std::vector<std::string> argv = {TRACKGRASP_CLI, "sim",      "--out",
                                   r.out.string(), "--record", r.mcap.string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto res = run_command(argv);
  EXPECT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find("recorded " + r.mcap.string()), std::string::npos) << res.out;
  r.cycles = csv_rows(r.out / "timeseries.csv");
  r.transitions = csv_rows(r.out / "transitions.csv");
  return r;
}

TEST(SimRecordCli, TheRecordingIsReadBackByMcapCoreWithEveryChannelCountAndTimeOrder) {
  if (const std::string why = reader_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto dir = testing::make_scratch_dir("sim_record");
  const Recorded r = record(dir, "a", {"--set", "duration=2", "--record-images-every", "3"});
  ASSERT_GT(r.cycles, 100);  // 2 s at 60 Hz
  const auto res = run_command({"node", kReader.string(), r.mcap.string(), "--cycles",
                                std::to_string(r.cycles), "--images-every", "3", "--transitions",
                                std::to_string(r.transitions), "--png", (dir / "f.png").string()});
  EXPECT_EQ(res.exit_code, 0) << res.out << res.err;
  EXPECT_NE(res.out.find("read_mcap: ok"), std::string::npos) << res.out << res.err;
  EXPECT_EQ(res.out.find("FAIL"), std::string::npos) << res.out;
  // The reader's composite: both cameras side by side, RGB.
  const cv::Mat png = cv::imread((dir / "f.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 512);
  EXPECT_EQ(png.rows, 256);
  EXPECT_EQ(png.channels(), 3);
  // Deterministic: the same scenario and seed give the same bytes.
  const Recorded again = record(dir, "b", {"--set", "duration=2", "--record-images-every", "3"});
  EXPECT_EQ(testing::read_file_bytes(r.mcap), testing::read_file_bytes(again.mcap));
  // Recording observes the run and changes nothing in it.
  const auto plain =
      run_command({TRACKGRASP_CLI, "sim", "--set", "duration=2", "--out", (dir / "p").string()});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  for (const char* f : {"summary.json", "timeseries.csv", "transitions.csv"})
    EXPECT_EQ(testing::read_file_bytes(dir / "p" / f), testing::read_file_bytes(r.out / f)) << f;
  fs::remove_all(dir);
}

TEST(SimRecordCli, ARecordedImageDecodesToTheFrameThePipeDigitized) {
  if (const std::string why = reader_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto dir = testing::make_scratch_dir("sim_record_render");
  // The render mode hands the PIPE the frames it records; --dump writes what the PIPE digitized
  // (docs/stage_dumps.md): cycle 0's frame of camera 0 is cam0_01_digitize_i0.png.
  const Recorded r =
      record(dir, "r",
             {"--set", "mode=render", "--set", "duration=0.2", "--record-images-every", "1",
              "--dump", (dir / "dump").string(), "--dump-cycles", "0:0"});
  const auto res = run_command({"node", kReader.string(), r.mcap.string(), "--cycles",
                                std::to_string(r.cycles), "--images-every", "1", "--transitions",
                                std::to_string(r.transitions), "--pgm", (dir / "f0.pgm").string()});
  EXPECT_EQ(res.exit_code, 0) << res.out << res.err;
  EXPECT_NE(res.out.find("image camera_0 at 0 ns"), std::string::npos) << res.out;
  const cv::Mat decoded = cv::imread((dir / "f0.pgm").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat dumped = cv::imread(
      (dir / "dump" / "cycle_000000" / "cam0_01_digitize_i0.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(decoded.empty());
  ASSERT_FALSE(dumped.empty());
  ASSERT_EQ(decoded.size(), dumped.size());
  ASSERT_EQ(decoded.type(), dumped.type());
  EXPECT_EQ(cv::norm(decoded, dumped, cv::NORM_INF), 0.0);  // every pixel equal
  double lo = 0, hi = 0;
  cv::minMaxLoc(decoded, &lo, &hi);
  EXPECT_LT(lo, hi);  // a picture, not a blank
  fs::remove_all(dir);
}

TEST(SimRecordCli, ABadRecordPathOrImageRateFailsInOneLineAndWritesNothing) {
  const auto dir = testing::make_scratch_dir("sim_record_bad");
  const auto out = dir / "run";
  const std::vector<std::vector<std::string>> cases = {
      {"--record", (dir / "no" / "such" / "r.mcap").string()},
      {"--record", (dir / "r.mcap").string(), "--record-images-every", "0"}};
  for (const auto& extra : cases) {
    std::vector<std::string> argv = {TRACKGRASP_CLI, "sim",   "--set",
                                     "duration=0.5", "--out", out.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    const auto res = run_command(argv);
    EXPECT_EQ(res.exit_code, 2) << res.err;
    EXPECT_EQ(std::count(res.err.begin(), res.err.end(), '\n'), 1) << res.err;
    EXPECT_NE(res.err.find(extra.size() == 2 ? "--record" : "--record-images-every"),
              std::string::npos)
        << res.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(dir)) << "left behind in " << dir;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp
