// The PIPE on real video: OpenCV's vtest.avi (a fixed camera, people walking), resized to
// 256 x 256 as the 1993 system's cameras would deliver it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "support/test_support.hpp"
#include "trackgrasp/pipe_emu/run.hpp"

namespace trackgrasp::pipe_emu {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Row {
  core::Cycles captured;
  bool valid;
  double cx, cy;
  std::int64_t count;
};

std::vector<Row> read_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kMeasurementCsvHeader);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() == 5) f.emplace_back();  // trailing empty cy
    EXPECT_EQ(f.size(), 6u) << line;
    if (f.size() != 6) continue;
    Row r{std::stoll(f[1]), !f[4].empty(), 0, 0, std::stoll(f[3])};
    if (r.valid) {
      r.cx = std::stod(f[4]);
      r.cy = std::stod(f[5]);
    }
    rows.push_back(r);
  }
  return rows;
}

PipeRunSummary run_video(const std::filesystem::path& video, const std::filesystem::path& csv,
                         BackendKind backend) {
  PipeRunRequest req;
  req.sources.push_back(open_video(video));
  req.backend = backend;
  req.csv = csv;
  return run_pipe(std::move(req));
}

TEST(RealVideo, MeasuresWalkingPeopleDeterministicallyAndInsideTheImage) {
  TRACKGRASP_REQUIRE_DATA_FILE(video, "vtest.avi");
  const auto dir = testing::make_scratch_dir("vtest");
  const auto s1 = run_video(video, dir / "a.csv", BackendKind::kFused);
  const auto s2 = run_video(video, dir / "b.csv", BackendKind::kFused);
  const auto s3 = run_video(video, dir / "c.csv", BackendKind::kScalar);
  EXPECT_EQ(s1.cycles, 795);
  const std::string a = slurp(dir / "a.csv");
  EXPECT_EQ(a, slurp(dir / "b.csv")) << "two runs of the same video differ";
  EXPECT_EQ(a, slurp(dir / "c.csv")) << "the scalar reference and the fused path differ";

  // Reference motion centroid per frame pair, independent of the PIPE: |f(k) − f(k+1)| > 12
  // on the same 256 x 256 grey, lightly smoothed frames, and its image moments.
  std::map<core::Cycles, cv::Point2d> reference;
  {
    cv::VideoCapture cap(video.string());
    cv::Mat f, g, prev, d;
    for (core::Cycles k = 0; cap.read(f); ++k) {
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
      cv::resize(g, g, {256, 256}, 0, 0, cv::INTER_AREA);
      cv::GaussianBlur(g, g, {3, 3}, 0);
      if (!prev.empty()) {
        cv::absdiff(prev, g, d);
        cv::threshold(d, d, 12, 255, cv::THRESH_BINARY);
        const cv::Moments m = cv::moments(d, true);
        if (m.m00 > 0) reference[k - 1] = {m.m10 / m.m00, m.m01 / m.m00};
      }
      prev = g.clone();
    }
  }
  const auto rows = read_rows(dir / "a.csv");
  ASSERT_EQ(rows.size(), 795u - 15u);
  std::vector<double> dist;
  int valid = 0;
  for (const auto& r : rows) {
    if (!r.valid) continue;
    ++valid;
    EXPECT_GE(r.cx, 0.0);
    EXPECT_LE(r.cx, 255.0);
    EXPECT_GE(r.cy, 0.0);
    EXPECT_LE(r.cy, 255.0);
    EXPECT_GT(r.count, 0);
    if (auto it = reference.find(r.captured); it != reference.end())
      dist.push_back(std::hypot(r.cx - it->second.x, r.cy - it->second.y));
  }
  // People walk through every frame of vtest.avi: nearly every cycle has a measurement.
  EXPECT_GE(valid, static_cast<int>(0.95 * static_cast<double>(rows.size())));
  ASSERT_FALSE(dist.empty());
  std::sort(dist.begin(), dist.end());
  const double median = dist[dist.size() / 2];
  const double p95 = dist[dist.size() * 95 / 100];
  // The PIPE keeps only normal flow ≥ T (about 1.25 px per frame) and drops isolated pixels,
  // so it is not the same set as a plain frame difference; measured: median 11 px, p95 24 px.
  EXPECT_LT(median, 20.0);
  EXPECT_LT(p95, 40.0);
  std::filesystem::remove_all(dir);
}

TEST(RealVideo, RepeatedStillFrameGivesNoMeasurement) {
  TRACKGRASP_REQUIRE_DATA_FILE(video, "vtest.avi");
  const auto dir = testing::make_scratch_dir("vtest_still");
  cv::VideoCapture cap(video.string());
  cv::Mat f;
  ASSERT_TRUE(cap.read(f));
  for (int i = 0; i < 20; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "still_%02d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), f));
  }
  PipeRunRequest req;
  req.sources.push_back(open_frames((dir / "still_*.png").string()));
  req.csv = dir / "still.csv";
  const auto s = run_pipe(std::move(req));
  EXPECT_EQ(s.cycles, 20);
  EXPECT_EQ(s.rows[0], 5);
  EXPECT_EQ(s.valid[0], 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::pipe_emu
