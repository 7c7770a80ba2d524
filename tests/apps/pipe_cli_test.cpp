// `trackgrasp pipe` end to end: the built binary, run as a user would.
#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"

namespace trackgrasp {
namespace {

using testing::run_command;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

class PipeCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_scratch_dir("pipe_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string out_csv() const { return (dir_ / "out.csv").string(); }
  // A failed command must say why in one line naming `culprit`, exit non-zero and leave
  // nothing in the output folder.
  void expect_clean_failure(std::vector<std::string> args, const std::string& culprit) {
    args.insert(args.begin(), {TRACKGRASP_CLI, "pipe"});
    args.insert(args.end(), {"--csv", out_csv(), "--dump", (dir_ / "dump").string()});
    const auto r = run_command(args);
    SCOPED_TRACE(r.err);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(lines(r.err), 1) << "expected a one-line reason";
    EXPECT_NE(r.err.find(culprit), std::string::npos) << "the error should name " << culprit;
    EXPECT_TRUE(std::filesystem::is_empty(dir_)) << "a failed run left output behind";
  }
  std::filesystem::path dir_;
};

TEST_F(PipeCli, SyntheticSceneWritesOneRowPerCameraPerCycleAfterTheLatency) {
  const auto r = run_command({TRACKGRASP_CLI, "pipe", "--cycles", "40", "--csv", out_csv()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out_csv());
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header, "cycle_out,cycle_captured,camera,count,cx_px,cy_px");
  int rows = 0;
  while (std::getline(in, row)) ++rows;
  EXPECT_EQ(rows, 2 * (40 - 15));
  EXPECT_TRUE(std::filesystem::is_regular_file(out_csv()));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);  // no temporary left
}

TEST_F(PipeCli, SameInputGivesByteIdenticalCsvOnEveryBackend) {
  std::string first;
  for (const char* backend : {"scalar", "simd", "fused"}) {
    const auto r = run_command({TRACKGRASP_CLI, "pipe", "--cycles", "30", "--backend", backend,
                                "--threads", "2", "--csv", out_csv()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(out_csv());
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    if (first.empty()) first = text;
    EXPECT_EQ(text, first) << backend;
  }
}

TEST_F(PipeCli, MissingVideoIsAOneLineErrorNamingIt) {
  expect_clean_failure({"--video", (dir_ / "no_such.avi").string()}, "no_such.avi");
}

TEST_F(PipeCli, CorruptVideoIsAOneLineErrorNamingIt) {
  const auto bad = testing::make_scratch_dir("corrupt") / "corrupt.avi";
  {
    std::ofstream f(bad, std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>((i * 7919) & 0xFF));
  }
  expect_clean_failure({"--video", bad.string()}, "corrupt.avi");
  std::filesystem::remove_all(bad.parent_path());
}

TEST_F(PipeCli, GlobMatchingNothingIsAnErrorNamingThePattern) {
  expect_clean_failure({"--frames", (dir_ / "nothing_*.png").string()}, "nothing_*.png");
}

TEST_F(PipeCli, ZeroSizeIsAnErrorNamingTheFlag) {
  expect_clean_failure({"--size", "0x256"}, "--size");
  expect_clean_failure({"--size", "256"}, "--size");
}

TEST_F(PipeCli, Pipe1993RejectsImagesLargerThan256) {
  expect_clean_failure({"--size", "512x512"}, "width 512");
}

TEST_F(PipeCli, UnknownProfileIsAnErrorNamingIt) {
  expect_clean_failure({"--profile", "pipe1994"}, "pipe1994");
}

TEST_F(PipeCli, BadStageParametersAreErrorsNamingTheField) {
  expect_clean_failure({"--latency", "lut=-1"}, "latency.lut");
  expect_clean_failure({"--latency", "warp=3"}, "warp");
  expect_clean_failure({"--latency", "frame_buffer=1"}, "latency.frame_buffer");
  expect_clean_failure({"--dump-cycles", "9:3"}, "--dump-cycles");
  expect_clean_failure({"--backend", "cuda"}, "cuda");
  expect_clean_failure({"--lut-gain", "0"}, "lut_gain");
}

TEST_F(PipeCli, DumpWritesTheRequestedCyclesOnly) {
  const auto r = run_command({TRACKGRASP_CLI, "pipe", "--cycles", "20", "--dump",
                              (dir_ / "dump").string(), "--dump-cycles", "3:4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "dump" / "cycle_000003" / "contact_sheet.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "dump" / "cycle_000004" / "cam1_histograms.csv"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_ / "dump"), {}), 2);
}

TEST(CliHelp, EveryCommandHasHelpWithAnExample) {
  const auto top = run_command({TRACKGRASP_CLI, "--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("pipe"), std::string::npos);
  for (const char* sub : {"bench", "render", "calibrate"})
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"pipe"}, std::vector<std::string>{"bench", "pipe"},
        std::vector<std::string>{"calibrate"}, std::vector<std::string>{"render"},
        std::vector<std::string>{"bench", "render"}, std::vector<std::string>{"filter"}}) {
    std::vector<std::string> args = {TRACKGRASP_CLI};
    args.insert(args.end(), cmd.begin(), cmd.end());
    args.push_back("--help");
    const auto r = run_command(args);
    EXPECT_EQ(r.exit_code, 0) << cmd.front();
    EXPECT_NE(r.out.find("Example"), std::string::npos) << cmd.front() << ":\n" << r.out;
  }
}

}  // namespace
}  // namespace trackgrasp
