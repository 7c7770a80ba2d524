// Stage dumps (DESIGN §4, stage_dump.hpp): the files a dump writes, their pixels against the
// StageImages they came from, the histogram CSV against stage 12, the contact sheet's layout,
// and the failure cases.
#include "trackgrasp/pipe_emu/stage_dump.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/emulator.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"
#include "trackgrasp/pipe_emu/synthetic_scene.hpp"

namespace trackgrasp::pipe_emu {
namespace {

namespace fs = std::filesystem;
using G = ContactSheetGeometry;

// ---- helpers ----------------------------------------------------------------------------------

cv::Mat read_png(const fs::path& p) {
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty()) << "cannot read " << p;
  return m;
}

// Empty string when every pixel of `png` equals map(plane pixel); otherwise the first mismatch.
template <typename T, typename Map>
std::string compare_png(const cv::Mat& png, const core::Plane<T>& plane, Map map) {
  if (png.type() != CV_8UC1)
    return "PNG is not 8-bit grey (type " + std::to_string(png.type()) + ")";
  if (png.cols != plane.width() || png.rows != plane.height())
    return "PNG is " + std::to_string(png.cols) + "x" + std::to_string(png.rows);
  for (int y = 0; y < plane.height(); ++y)
    for (int x = 0; x < plane.width(); ++x) {
      const int want = map(plane.row(y)[x]);
      const int got = png.at<std::uint8_t>(y, x);
      if (got != want) {
        std::ostringstream s;
        s << "pixel (" << x << ", " << y << "): PNG " << got << ", expected " << want
          << " from plane value " << static_cast<int>(plane.row(y)[x]);
        return s.str();
      }
    }
  return "";
}
const auto kIdentity = [](auto v) { return static_cast<int>(v); };

// The plane of StageImages that dump_images()[index] names.
struct PlaneRef {
  const core::Plane<std::uint8_t>* u8 = nullptr;
  const core::Plane<std::int16_t>* i16 = nullptr;
  const core::Plane<std::uint16_t>* u16 = nullptr;
};
PlaneRef plane_of(const StageImages& s, Profile profile, int index) {
  const bool wide = profile == Profile::kWide;
  switch (index) {
    case 0:
    case 1:
    case 2:
      return {&s.digitized[static_cast<std::size_t>(index)]};
    case 3:
    case 4:
    case 5:
      return {&s.smoothed[static_cast<std::size_t>(index - 3)]};
    case 6:
      return {&s.it};
    case 7:
      return {nullptr, &s.ix};
    case 8:
      return {nullptr, &s.iy};
    case 9:
      return {&s.d};
    case 10:
      return {&s.v};
    case 11:
      return {&s.m};
    case 12:
      return {&s.isolated};
    case 13:
      return wide ? PlaneRef{nullptr, nullptr, &s.ramp_x16} : PlaneRef{&s.ramp_x8};
    case 14:
      return wide ? PlaneRef{nullptr, nullptr, &s.ramp_y16} : PlaneRef{&s.ramp_y8};
    default:
      return {};
  }
}

// Checks every stage PNG of camera `c` in `cycle_dir` against `s`.
void expect_pngs_match(const fs::path& cycle_dir, int c, const StageImages& s, Profile profile,
                       int width, int height) {
  for (int i = 0; i < kDumpImageCount; ++i) {
    const fs::path file = cycle_dir / dump_image_file_name(c, i);
    SCOPED_TRACE(file.string());
    const cv::Mat png = read_png(file);
    const PlaneRef p = plane_of(s, profile, i);
    std::string diff;
    if (p.u8) diff = compare_png(png, *p.u8, kIdentity);
    if (p.i16)
      diff = compare_png(png, *p.i16, [](std::int16_t v) { return int{signed_to_display(v)}; });
    if (p.u16) {
      const int side = i == 13 ? width : height;
      diff = compare_png(png, *p.u16,
                         [side](std::uint16_t v) { return int{ramp16_to_display(v, side)}; });
    }
    EXPECT_EQ(diff, "");
  }
}

struct CsvHistograms {
  std::vector<std::optional<std::uint64_t>> x, y;  // nullopt: empty cell
};
std::optional<std::uint64_t> parse_cell(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  return std::stoull(cell);
}
CsvHistograms read_histogram_csv(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in) << "cannot read " << p;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, kHistogramCsvHeader);
  CsvHistograms h;
  std::size_t expect_bin = 0;
  while (std::getline(in, line)) {
    const auto c1 = line.find(',');
    const auto c2 = line.find(',', c1 + 1);
    EXPECT_NE(c2, std::string::npos) << line;
    if (c2 == std::string::npos) break;
    EXPECT_EQ(std::stoull(line.substr(0, c1)), expect_bin++) << line;
    h.x.push_back(parse_cell(line.substr(c1 + 1, c2 - c1 - 1)));
    h.y.push_back(parse_cell(line.substr(c2 + 1)));
  }
  return h;
}
// The bins of one axis: the leading filled cells; every cell after the first empty one is empty.
std::vector<std::uint32_t> bins_of(const std::vector<std::optional<std::uint64_t>>& col) {
  std::vector<std::uint32_t> bins;
  bool ended = false;
  for (const auto& v : col) {
    if (!v) {
      ended = true;
      continue;
    }
    EXPECT_FALSE(ended) << "a filled cell after an empty one";
    bins.push_back(static_cast<std::uint32_t>(*v));
  }
  return bins;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::set<std::string> expected_cycle_files(int cameras) {
  std::set<std::string> names{std::string(kContactSheetFileName)};
  for (int c = 0; c < cameras; ++c) {
    names.insert(dump_histogram_file_name(c));
    for (int i = 0; i < kDumpImageCount; ++i) names.insert(dump_image_file_name(c, i));
  }
  return names;
}

// Runs the synthetic scene through the scalar PIPE and dumps every computed measurement.
// On return `stages` holds the last dumped cycle's images.
struct SceneRun {
  SceneRun(const PipeParams& params, int width, int height, int cameras)
      : params(params),
        width(width),
        height(height),
        pipe(params, width, height, {.cameras = cameras, .backend = BackendKind::kScalar}) {
    for (int c = 0; c < cameras; ++c) {
      scenes.emplace_back(default_synthetic_scene(width, height, c));
      frames.emplace_back(width, height);
      stages.emplace_back(params, width, height);
    }
  }
  // Steps until `dumps` measurements have been computed and written; returns the last cycle.
  core::Cycles run(StageDumpWriter& writer, int dumps) {
    core::Cycles last = -1;
    for (int written = 0; written < dumps;) {
      std::vector<core::ConstImageView<std::uint8_t>> views;
      for (std::size_t c = 0; c < scenes.size(); ++c) {
        scenes[c].render(pipe.next_cycle(), frames[c].view());
        views.push_back(frames[c].cview());
      }
      pipe.step(views, stages);
      if (pipe.computed_cycle_captured() >= 0) {
        last = pipe.computed_cycle_captured();
        writer.write(last, stages);
        ++written;
      }
    }
    return last;
  }
  PipeParams params;
  int width, height;
  PipeEmulator pipe;
  std::vector<SyntheticScene> scenes;
  std::vector<core::Plane<std::uint8_t>> frames;
  std::vector<StageImages> stages;
};

class StageDump : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = testing::make_scratch_dir(std::string("stage_dump_") + info->name());
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(scratch_);  // kept for inspection when a test fails
  }
  fs::path scratch_;
};

// ---- pure functions ---------------------------------------------------------------------------

TEST(StageDumpMapping, SignedZeroIsMidGreyAndFullScaleIsBlackAndWhite) {
  static_assert(signed_to_display(0) == 128);
  EXPECT_EQ(signed_to_display(0), 128);
  EXPECT_EQ(signed_to_display(-255), 0);
  EXPECT_EQ(signed_to_display(255), 255);
  EXPECT_EQ(signed_to_display(1), 128);  // clamp(128 + floor(v / 2)): pairs {0, 1}, {-2, -1}
  EXPECT_EQ(signed_to_display(-1), 127);
  EXPECT_EQ(signed_to_display(-2), 127);
  EXPECT_EQ(signed_to_display(2), 129);
  EXPECT_EQ(signed_to_display(-32768), 0);  // out of the Sobel range: clamped, never wrapped
  EXPECT_EQ(signed_to_display(32767), 255);
  for (int v = -255; v < 255; ++v) {
    EXPECT_LE(signed_to_display(static_cast<std::int16_t>(v)),
              signed_to_display(static_cast<std::int16_t>(v + 1)))
        << v;
    EXPECT_EQ(signed_to_display(static_cast<std::int16_t>(v)) < 128, v < 0) << "sign lost at " << v;
  }
}

TEST(StageDumpMapping, WideRampSpansBlackToWhiteOverTheImageSide) {
  EXPECT_EQ(ramp16_to_display(0, 300), 0);
  EXPECT_EQ(ramp16_to_display(299, 300), 255);  // last column is white
  EXPECT_EQ(ramp16_to_display(199, 200), 255);
  EXPECT_EQ(ramp16_to_display(8191, kMaxWideSide), 255);
  EXPECT_EQ(ramp16_to_display(150, 301), 128);  // round(255 · 150 / 300) = round(127.5)
  for (int v = 0; v < 299; ++v)
    EXPECT_LE(ramp16_to_display(static_cast<std::uint16_t>(v), 300),
              ramp16_to_display(static_cast<std::uint16_t>(v + 1), 300));
}

TEST(StageDumpNames, FilesAreNamedByCameraStageNumberAndStageName) {
  const std::vector<std::string> want = {
      "cam1_01_digitize_i0.png", "cam1_01_digitize_i1.png", "cam1_01_digitize_i2.png",
      "cam1_02_smooth_i0.png",   "cam1_02_smooth_i1.png",   "cam1_02_smooth_i2.png",
      "cam1_04_temporal.png",    "cam1_05_spatial_ix.png",  "cam1_05_spatial_iy.png",
      "cam1_06_denominator.png", "cam1_07_lut.png",         "cam1_08_threshold.png",
      "cam1_09_isolated.png",    "cam1_10_ramp_and_x.png",  "cam1_10_ramp_and_y.png"};
  ASSERT_EQ(static_cast<int>(dump_images().size()), kDumpImageCount);
  ASSERT_EQ(want.size(), dump_images().size());
  for (int i = 0; i < kDumpImageCount; ++i)
    EXPECT_EQ(dump_image_file_name(1, i), want[static_cast<std::size_t>(i)]);
  EXPECT_EQ(dump_histogram_file_name(0), "cam0_histograms.csv");
  EXPECT_EQ(dump_cycle_dir_name(0), "cycle_000000");
  EXPECT_EQ(dump_cycle_dir_name(123), "cycle_000123");
  EXPECT_EQ(dump_cycle_dir_name(1234567), "cycle_1234567");
  EXPECT_THROW(dump_cycle_dir_name(-1), core::Error);
}

TEST(StageDumpGeometry, TilesAreAtMost256AndSmallImagesAreEnlarged) {
  auto g = contact_sheet_geometry(2048, 2048, 2);
  EXPECT_EQ(g.tile_width, 256);
  EXPECT_EQ(g.tile_height, 256);
  g = contact_sheet_geometry(300, 200, 1);
  EXPECT_EQ(g.tile_width, 256);
  EXPECT_EQ(g.tile_height, 171);  // round(200 · 256 / 300) = round(170.67)
  g = contact_sheet_geometry(64, 48, 1);
  EXPECT_EQ(g.tile_width, 128);  // x2
  EXPECT_EQ(g.tile_height, 96);
  g = contact_sheet_geometry(8, 256, 3);
  EXPECT_EQ(g.tile_width, 8);
  EXPECT_EQ(g.cell_width, G::kMinCellWidthPx);  // a narrow image still gets room for its label
  EXPECT_EQ(g.columns, kDumpImageCount + 1);
  EXPECT_EQ(g.rows, 3);
  EXPECT_EQ(g.width(), 16 * 128 + 17 * G::kGutterPx);
}

// ---- whole dumps ------------------------------------------------------------------------------

TEST_F(StageDump, Pipe1993DumpHasEveryStageOfEveryCameraAndPngsHoldTheExactPlanes) {
  constexpr int kW = 256, kH = 256, kCams = 2, kDumps = 5;
  const PipeParams params = default_params(Profile::kPipe1993);
  SceneRun run(params, kW, kH, kCams);
  const fs::path dir = scratch_ / "dump" / "nested";  // created by the writer
  StageDumpWriter writer(dir, params, kW, kH, kCams);
  const core::Cycles last = run.run(writer, kDumps);
  ASSERT_EQ(last, kDumps - 1);  // the first measurement is that of cycle_captured 0

  // One folder per cycle_captured, each with exactly the expected files (no temporaries).
  std::set<std::string> cycles;
  for (core::Cycles n = 0; n < kDumps; ++n) cycles.insert(dump_cycle_dir_name(n));
  EXPECT_EQ(listing(dir), cycles);
  for (const auto& name : cycles)
    EXPECT_EQ(listing(dir / name), expected_cycle_files(kCams)) << name;

  const fs::path cycle_dir = dir / dump_cycle_dir_name(last);
  for (int c = 0; c < kCams; ++c) {
    SCOPED_TRACE("camera " + std::to_string(c));
    const StageImages& s = run.stages[static_cast<std::size_t>(c)];
    // The scene must exercise the mapping: gradients of both signs, and a valid centroid.
    int lo = 0, hi = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        lo = std::min<int>(lo, s.ix.row(y)[x]);
        hi = std::max<int>(hi, s.ix.row(y)[x]);
      }
    EXPECT_LT(lo, -16);
    EXPECT_GT(hi, 16);
    const Centroid want = centroid_from_histograms(s.hist);
    ASSERT_TRUE(want.valid) << "the synthetic block should be moving by cycle " << last;

    expect_pngs_match(cycle_dir, c, s, params.profile, kW, kH);

    // Histogram CSV: the exact bins; pipe1993 bins wrap at 2^16, so each column sums to
    // 256 · 256 mod 2^16 = 0; stage 12 from the file gives the same centroid bit for bit.
    const CsvHistograms csv = read_histogram_csv(cycle_dir / dump_histogram_file_name(c));
    Histograms from_csv;
    from_csv.x = bins_of(csv.x);
    from_csv.y = bins_of(csv.y);
    EXPECT_EQ(from_csv.x, s.hist.x);
    EXPECT_EQ(from_csv.y, s.hist.y);
    std::uint64_t sum_x = 0, sum_y = 0;
    for (auto v : from_csv.x) sum_x += v;
    for (auto v : from_csv.y) sum_y += v;
    EXPECT_EQ(sum_x % 65536, (kW * kH) % 65536);
    EXPECT_EQ(sum_y % 65536, (kW * kH) % 65536);
    const Centroid got = centroid_from_histograms(from_csv);
    EXPECT_EQ(got.valid, want.valid);
    EXPECT_EQ(got.count, want.count);
    EXPECT_EQ(got.cx_px, want.cx_px);
    EXPECT_EQ(got.cy_px, want.cy_px);
    // The formula the header documents, by hand.
    double n = 0, sx = 0;
    for (std::size_t b = 1; b < from_csv.x.size(); ++b) {
      n += from_csv.x[b];
      sx += static_cast<double>(b) * from_csv.x[b];
    }
    EXPECT_EQ(sx / n, want.cx_px);
  }

  // Contact sheet: rows = cameras, one column per image + the histogram tile, 256 px tiles.
  const cv::Mat sheet = read_png(cycle_dir / kContactSheetFileName);
  const ContactSheetGeometry& g = writer.sheet_geometry();
  EXPECT_EQ(g.rows, kCams);
  EXPECT_EQ(sheet.type(), CV_8UC1);
  EXPECT_EQ(sheet.cols, 16 * 256 + 17 * G::kGutterPx);
  EXPECT_EQ(sheet.rows,
            G::kTitleBandPx + kCams * (G::kLabelBandPx + 256 + G::kGutterPx) + G::kGutterPx);
  EXPECT_EQ(sheet.cols, g.width());
  EXPECT_EQ(sheet.rows, g.height());
  cv::Scalar mean, stddev;
  cv::meanStdDev(sheet, mean, stddev);
  EXPECT_GT(stddev[0], 20.0) << "the sheet looks blank";
  // Tile (camera 1, digitize I0) is the digitized frame itself at this size (no resampling),
  // and its label band carries text.
  const int tile_y =
      G::kTitleBandPx + G::kGutterPx + 1 * (G::kLabelBandPx + 256 + G::kGutterPx) + G::kLabelBandPx;
  const cv::Mat tile = sheet(cv::Rect(G::kGutterPx, tile_y, 256, 256));
  EXPECT_EQ(compare_png(tile.clone(), run.stages[1].digitized[0], kIdentity), "");
  double label_max = 0;
  cv::minMaxLoc(sheet(cv::Rect(G::kGutterPx, tile_y - G::kLabelBandPx, 256, G::kLabelBandPx)),
                nullptr, &label_max);
  EXPECT_GT(label_max, 200.0) << "label band without text";
  double title_max = 0;
  cv::minMaxLoc(sheet(cv::Rect(0, 0, sheet.cols, G::kTitleBandPx)), nullptr, &title_max);
  EXPECT_GT(title_max, 200.0) << "title band without text";
  // Every tile of every row has content (no column was skipped).
  for (int c = 0; c < kCams; ++c)
    for (int k = 0; k < g.columns; ++k) {
      const int x = G::kGutterPx + k * (g.cell_width + G::kGutterPx);
      const int y = G::kTitleBandPx + G::kGutterPx +
                    c * (G::kLabelBandPx + g.tile_height + G::kGutterPx) + G::kLabelBandPx;
      double mn = 0, mx = 0;
      cv::minMaxLoc(sheet(cv::Rect(x, y, g.tile_width, g.tile_height)), &mn, &mx);
      EXPECT_GT(mx, mn) << "tile camera " << c << " column " << k << " is uniform";
    }
}

TEST_F(StageDump, WideNonSquareDumpMapsRampsAndKeepsAllBins) {
  constexpr int kW = 300, kH = 200, kCams = 2;
  const PipeParams params = default_params(Profile::kWide);
  SceneRun run(params, kW, kH, kCams);
  StageDumpWriter writer(scratch_, params, kW, kH, kCams);
  const core::Cycles last = run.run(writer, 5);
  const fs::path cycle_dir = scratch_ / dump_cycle_dir_name(last);
  EXPECT_EQ(listing(cycle_dir), expected_cycle_files(kCams));

  for (int c = 0; c < kCams; ++c) {
    SCOPED_TRACE("camera " + std::to_string(c));
    const StageImages& s = run.stages[static_cast<std::size_t>(c)];
    ASSERT_TRUE(centroid_from_histograms(s.hist).valid);
    expect_pngs_match(cycle_dir, c, s, params.profile, kW, kH);

    // One bin per column / row: 300 rows, the y column empty past bin 199; wide bins do not
    // wrap, so each column sums to width · height.
    const CsvHistograms csv = read_histogram_csv(cycle_dir / dump_histogram_file_name(c));
    ASSERT_EQ(csv.x.size(), 300u);
    EXPECT_TRUE(csv.y[199].has_value());
    EXPECT_FALSE(csv.y[200].has_value());
    Histograms from_csv;
    from_csv.x = bins_of(csv.x);
    from_csv.y = bins_of(csv.y);
    EXPECT_EQ(from_csv.x, s.hist.x);
    EXPECT_EQ(from_csv.y, s.hist.y);
    std::uint64_t sum_x = 0, sum_y = 0;
    for (auto v : from_csv.x) sum_x += v;
    for (auto v : from_csv.y) sum_y += v;
    EXPECT_EQ(sum_x, std::uint64_t{kW} * kH);
    EXPECT_EQ(sum_y, std::uint64_t{kW} * kH);
    const Centroid got = centroid_from_histograms(from_csv),
                   want = centroid_from_histograms(s.hist);
    EXPECT_EQ(got.cx_px, want.cx_px);
    EXPECT_EQ(got.cy_px, want.cy_px);
  }

  // 300 x 200 → tiles of 256 x 171, each the INTER_AREA reduction of the stage's PNG.
  const cv::Mat sheet = read_png(cycle_dir / kContactSheetFileName);
  const ContactSheetGeometry& g = writer.sheet_geometry();
  ASSERT_EQ(g.tile_width, 256);
  ASSERT_EQ(g.tile_height, 171);
  EXPECT_EQ(sheet.cols, g.width());
  EXPECT_EQ(sheet.rows,
            G::kTitleBandPx + kCams * (G::kLabelBandPx + 171 + G::kGutterPx) + G::kGutterPx);
  const int k = 7;  // column of 05 spatial Ix
  const cv::Mat png = read_png(cycle_dir / dump_image_file_name(0, k));
  cv::Mat small;
  cv::resize(png, small, cv::Size(256, 171), 0, 0, cv::INTER_AREA);
  const cv::Rect tile(G::kGutterPx + k * (g.cell_width + G::kGutterPx),
                      G::kTitleBandPx + G::kGutterPx + G::kLabelBandPx, 256, 171);
  EXPECT_EQ(cv::norm(sheet(tile), small, cv::NORM_INF), 0.0);
}

TEST_F(StageDump, SmallImagesAreEnlargedOnTheSheetByNearestNeighbour) {
  constexpr int kW = 64, kH = 48;
  const PipeParams params = default_params(Profile::kPipe1993);
  SceneRun run(params, kW, kH, 1);
  StageDumpWriter writer(scratch_, params, kW, kH, 1);
  const core::Cycles last = run.run(writer, 3);
  const cv::Mat sheet = read_png(scratch_ / dump_cycle_dir_name(last) / kContactSheetFileName);
  const ContactSheetGeometry& g = writer.sheet_geometry();
  EXPECT_EQ(sheet.cols, g.width());
  EXPECT_EQ(sheet.rows, g.height());
  const cv::Mat tile =
      sheet(cv::Rect(G::kGutterPx, G::kTitleBandPx + G::kGutterPx + G::kLabelBandPx, 128, 96));
  const core::Plane<std::uint8_t>& src = run.stages[0].digitized[0];
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x)
      ASSERT_EQ(tile.at<std::uint8_t>(y, x), src.row(y / 2)[x / 2]) << x << "," << y;
}

TEST_F(StageDump, RandomPlanesOfTheFullRangeRoundTripThroughThePngs) {
  // Independent of the scene: every plane random over its whole value range.
  constexpr std::uint32_t kSeed = 20240611;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (const Profile profile : {Profile::kPipe1993, Profile::kWide}) {
    const int w = profile == Profile::kWide ? 203 : 97, h = profile == Profile::kWide ? 131 : 61;
    const PipeParams params = default_params(profile);
    std::vector<StageImages> cams;
    cams.emplace_back(params, w, h);
    StageImages& s = cams[0];
    std::uint32_t seed = kSeed;
    for (auto& p : s.digitized) p = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    for (auto& p : s.smoothed) p = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    s.it = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    s.ix = testing::random_plane<std::int16_t>(w, h, seed++, -255, 255);
    s.iy = testing::random_plane<std::int16_t>(w, h, seed++, -255, 255);
    s.d = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    s.v = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    s.m = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    s.isolated = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    if (profile == Profile::kWide) {
      s.ramp_x16 = testing::random_plane<std::uint16_t>(w, h, seed++, 0, w - 1);
      s.ramp_y16 = testing::random_plane<std::uint16_t>(w, h, seed++, 0, h - 1);
    } else {
      s.ramp_x8 = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
      s.ramp_y8 = testing::random_plane<std::uint8_t>(w, h, seed++, 0, 255);
    }
    const fs::path dir = scratch_ / std::string(profile_name(profile));
    StageDumpWriter writer(dir, params, w, h, 1);
    writer.write(42, cams);
    expect_pngs_match(dir / "cycle_000042", 0, s, profile, w, h);
  }
}

TEST_F(StageDump, DirectoryBelowARegularFileThrowsNamingItAndLeavesNoFiles) {
  const fs::path blocker = scratch_ / "not_a_folder";
  { std::ofstream(blocker) << "x"; }
  const fs::path dir = blocker / "dump";
  const PipeParams params = default_params(Profile::kPipe1993);
  try {
    StageDumpWriter writer(dir, params, 256, 256, 2);
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(listing(scratch_), std::set<std::string>{"not_a_folder"});
  EXPECT_EQ(fs::file_size(blocker), 1u);
}

TEST_F(StageDump, UnwritableCycleFolderThrowsNamingItAndWritesNothing) {
  constexpr int kW = 32, kH = 32;
  const PipeParams params = default_params(Profile::kPipe1993);
  std::vector<StageImages> cams;
  cams.emplace_back(params, kW, kH);
  StageDumpWriter writer(scratch_, params, kW, kH, 1);
  const fs::path blocker = scratch_ / dump_cycle_dir_name(7);  // a file where the folder goes
  { std::ofstream(blocker) << "x"; }
  try {
    writer.write(7, cams);
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find(blocker.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(listing(scratch_), std::set<std::string>{"cycle_000007"});
  EXPECT_TRUE(fs::is_regular_file(blocker));
}

TEST_F(StageDump, MismatchedInputIsRejectedBeforeAnythingIsWritten) {
  const PipeParams params = default_params(Profile::kPipe1993);
  StageDumpWriter writer(scratch_, params, 64, 64, 2);
  std::vector<StageImages> one;
  one.emplace_back(params, 64, 64);
  EXPECT_THROW(writer.write(0, one), core::Error);  // one camera, writer expects two
  std::vector<StageImages> wrong_size;
  wrong_size.emplace_back(params, 64, 64);
  wrong_size.emplace_back(params, 64, 32);
  EXPECT_THROW(writer.write(0, wrong_size), core::Error);
  std::vector<StageImages> wrong_profile;
  for (int c = 0; c < 2; ++c) wrong_profile.emplace_back(default_params(Profile::kWide), 64, 64);
  EXPECT_THROW(writer.write(0, wrong_profile), core::Error);
  EXPECT_THROW(writer.write(-1, wrong_profile), core::Error);
  EXPECT_TRUE(listing(scratch_).empty());
  EXPECT_THROW(StageDumpWriter(scratch_ / "x", params, 300, 300, 1), core::Error);  // > 256
  EXPECT_THROW(StageDumpWriter(scratch_ / "y", params, 64, 64, 0), core::Error);
  EXPECT_TRUE(listing(scratch_).empty()) << "a rejected writer created its folder";
}

}  // namespace
}  // namespace trackgrasp::pipe_emu
