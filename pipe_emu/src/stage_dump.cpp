#include "trackgrasp/pipe_emu/stage_dump.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <vector>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/pipe_emu/histogram.hpp"

namespace trackgrasp::pipe_emu {

namespace {

constexpr const char* kSource = "stage dump";
constexpr int kMaxCameras = 16;  // as PipeEmulator

// Column order of the files and of the contact sheet (DESIGN §4 stage order).
constexpr std::array<DumpImage, kDumpImageCount> kImages = {{
    {Stage::kDigitize, "i0", "I0"},
    {Stage::kDigitize, "i1", "I1"},
    {Stage::kDigitize, "i2", "I2"},
    {Stage::kSmooth, "i0", "I0"},
    {Stage::kSmooth, "i1", "I1"},
    {Stage::kSmooth, "i2", "I2"},
    {Stage::kTemporal, "", "It"},
    {Stage::kSpatial, "ix", "Ix"},
    {Stage::kSpatial, "iy", "Iy"},
    {Stage::kDenominator, "", "D"},
    {Stage::kLut, "", "V"},
    {Stage::kThreshold, "", "M"},
    {Stage::kIsolated, "", ""},
    {Stage::kRampAnd, "x", "X"},
    {Stage::kRampAnd, "y", "Y"},
}};

// DESIGN §4 numbers stages from 1; the enum counts from 0.
int stage_number(Stage s) { return static_cast<int>(s) + 1; }

// "cam<c>_NN_" / "cam<c> NN " built by appending: GCC 12 gives a false -Wrestrict on
// `"literal" + std::to_string(...)` (GCC bug 105329), which -Werror turns into a build failure.
std::string camera_stage_prefix(int camera, Stage s, char sep) {
  const int n = stage_number(s);
  std::string out = "cam";
  out += std::to_string(camera);
  out += sep;
  out += static_cast<char>('0' + n / 10);
  out += static_cast<char>('0' + n % 10);
  out += sep;
  return out;
}

// Sheet grey levels: tiles carry the data, everything around them is darker than any
// mid-grey data so the tile borders stay visible.
constexpr std::uint8_t kSheetBackground = 48;
constexpr std::uint8_t kBandBackground = 0;
constexpr std::uint8_t kText = 255;
constexpr std::uint8_t kCentroidLine = 128;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Mat wrap(core::ConstImageView<std::uint8_t> v) {
  // Read-only use only: OpenCV has no const Mat header, hence the const_cast.
  return cv::Mat(v.height, v.width, CV_8UC1, const_cast<std::uint8_t*>(v.data),
                 static_cast<std::size_t>(v.stride_bytes));
}

// Draws `text` left-aligned in `band`, shrinking the font until it fits (then clipped by the
// band, which is a sub-matrix: OpenCV's drawing clips to it).
void put_fitted_text(cv::Mat band, const std::string& text, double scale, int x, int baseline_y) {
  int base = 0;
  const int room = band.cols - 2 * x;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &base);
  if (size.width > room && size.width > 0) scale = std::max(0.25, scale * room / size.width);
  cv::putText(band, text, cv::Point(x, baseline_y), kFont, scale, cv::Scalar(kText), 1,
              cv::LINE_AA);
}

template <typename T>
bool sized(const core::Plane<T>& p, int width, int height) {
  return p.width() == width && p.height() == height;
}

}  // namespace

std::span<const DumpImage> dump_images() { return kImages; }

std::string dump_cycle_dir_name(core::Cycles cycle_captured) {
  if (cycle_captured < 0)
    throw core::Error(kSource, "cycle_captured " + std::to_string(cycle_captured), "expected ≥ 0");
  char buf[32];
  std::snprintf(buf, sizeof buf, "cycle_%06lld", static_cast<long long>(cycle_captured));
  return buf;
}

std::string dump_image_file_name(int camera, int index) {
  const DumpImage& img = kImages.at(static_cast<std::size_t>(index));
  std::string name = camera_stage_prefix(camera, img.stage, '_');
  name += stage_name(img.stage);
  if (!img.part.empty()) {
    name += '_';
    name += img.part;
  }
  name += ".png";
  return name;
}

std::string dump_histogram_file_name(int camera) {
  std::string name = "cam";
  name += std::to_string(camera);
  name += "_histograms.csv";
  return name;
}

ContactSheetGeometry contact_sheet_geometry(int width, int height, int cameras) {
  using G = ContactSheetGeometry;
  G g;
  const int side = std::max(width, height);
  if (side > G::kMaxTileSidePx) {
    // Downscale so the longer side is exactly kMaxTileSidePx; round the shorter one.
    g.tile_width = std::max(1, (width * G::kMaxTileSidePx + side / 2) / side);
    g.tile_height = std::max(1, (height * G::kMaxTileSidePx + side / 2) / side);
  } else {
    // Integer enlargement of small images (k · side < kMinTileSidePx + side ≤ 2 · 128 = 256).
    const int k = side < G::kMinTileSidePx ? (G::kMinTileSidePx + side - 1) / side : 1;
    g.tile_width = width * k;
    g.tile_height = height * k;
  }
  g.cell_width = std::max(g.tile_width, G::kMinCellWidthPx);
  g.columns = kDumpImageCount + 1;
  g.rows = cameras;
  return g;
}

struct StageDumpWriter::Impl {
  std::filesystem::path dir;
  PipeParams params;
  int width = 0;
  int height = 0;
  int cameras = 0;
  ContactSheetGeometry geometry;
  cv::Mat display;                    // width x height, for mapped (non-u8) stages
  cv::Mat sheet;                      // the contact sheet, redrawn every write()
  std::vector<std::uint8_t> encoded;  // PNG bytes of the file being written
  std::vector<std::uint8_t> csv;      // histogram CSV bytes
  std::vector<int> png_options = {cv::IMWRITE_PNG_COMPRESSION, 1};  // dumps favour speed

  void check(std::span<const StageImages> cams) const;
  cv::Mat display_of(const StageImages& s, int index);
  void write_png(const std::filesystem::path& path, const cv::Mat& image);
  void write_histograms(const std::filesystem::path& path, const Histograms& h);
  cv::Rect label_rect(int camera, int column) const;
  cv::Rect tile_rect(int camera, int column) const;
  void draw_label(int camera, int column, const std::string& text);
  void draw_tile(int camera, int column, const cv::Mat& image);
  void draw_histogram_tile(int camera, const Histograms& h);
  void draw_title(core::Cycles cycle_captured);
};

void StageDumpWriter::Impl::check(std::span<const StageImages> cams) const {
  if (static_cast<int>(cams.size()) != cameras)
    throw core::Error(kSource, "cameras",
                      "expected one StageImages per camera (" + std::to_string(cameras) + ")");
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  for (std::size_t c = 0; c < cams.size(); ++c) {
    const StageImages& s = cams[c];
    bool ok = sized(s.it, width, height) && sized(s.ix, width, height) &&
              sized(s.iy, width, height) && sized(s.d, width, height) &&
              sized(s.v, width, height) && sized(s.m, width, height) &&
              sized(s.isolated, width, height);
    for (int i = 0; i < 3; ++i)
      ok = ok && sized(s.digitized[static_cast<std::size_t>(i)], width, height) &&
           sized(s.smoothed[static_cast<std::size_t>(i)], width, height);
    if (params.profile == Profile::kPipe1993)
      ok = ok && sized(s.ramp_x8, width, height) && sized(s.ramp_y8, width, height);
    else
      ok = ok && sized(s.ramp_x16, width, height) && sized(s.ramp_y16, width, height);
    if (!ok)
      throw core::Error(kSource, "camera " + std::to_string(c) + " images",
                        "expected every plane " + size + " with the ramps of profile " +
                            std::string(profile_name(params.profile)));
    if (static_cast<int>(s.hist.x.size()) != params.bins_x(width) ||
        static_cast<int>(s.hist.y.size()) != params.bins_y(height))
      throw core::Error(kSource, "camera " + std::to_string(c) + " histograms",
                        "expected " + std::to_string(params.bins_x(width)) + " x bins and " +
                            std::to_string(params.bins_y(height)) + " y bins");
  }
}

cv::Mat StageDumpWriter::Impl::display_of(const StageImages& s, int index) {
  const auto map_signed = [&](const core::Plane<std::int16_t>& p) {
    for (int y = 0; y < height; ++y) {
      const std::int16_t* src = p.row(y);
      std::uint8_t* dst = display.ptr<std::uint8_t>(y);
      for (int x = 0; x < width; ++x) dst[x] = signed_to_display(src[x]);
    }
    return display;
  };
  const auto map_ramp16 = [&](const core::Plane<std::uint16_t>& p, int side) {
    for (int y = 0; y < height; ++y) {
      const std::uint16_t* src = p.row(y);
      std::uint8_t* dst = display.ptr<std::uint8_t>(y);
      for (int x = 0; x < width; ++x) dst[x] = ramp16_to_display(src[x], side);
    }
    return display;
  };
  const bool wide = params.profile == Profile::kWide;
  switch (index) {  // the order of kImages
    case 0:
    case 1:
    case 2:
      return wrap(s.digitized[static_cast<std::size_t>(index)].cview());
    case 3:
    case 4:
    case 5:
      return wrap(s.smoothed[static_cast<std::size_t>(index - 3)].cview());
    case 6:
      return wrap(s.it.cview());
    case 7:
      return map_signed(s.ix);
    case 8:
      return map_signed(s.iy);
    case 9:
      return wrap(s.d.cview());
    case 10:
      return wrap(s.v.cview());
    case 11:
      return wrap(s.m.cview());
    case 12:
      return wrap(s.isolated.cview());
    case 13:
      return wide ? map_ramp16(s.ramp_x16, width) : wrap(s.ramp_x8.cview());
    case 14:
      return wide ? map_ramp16(s.ramp_y16, height) : wrap(s.ramp_y8.cview());
    default:
      throw core::Error(kSource, "image index " + std::to_string(index),
                        "expected 0.." + std::to_string(kDumpImageCount - 1));
  }
}

void StageDumpWriter::Impl::write_png(const std::filesystem::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, encoded, png_options);
  } catch (const cv::Exception& e) {
    throw core::Error(path.string(), "", std::string("PNG encoding failed: ") + e.what());
  }
  if (!ok) throw core::Error(path.string(), "", "PNG encoding failed");
  core::write_file_atomically(path, encoded);
}

void StageDumpWriter::Impl::write_histograms(const std::filesystem::path& path,
                                             const Histograms& h) {
  csv.clear();  // keeps the capacity reserved in the constructor
  // push_back rather than vector::insert: GCC 12 reports a false -Wstringop-overflow for the
  // latter after clear().
  const auto put = [this](std::string_view s) {
    for (const char ch : s) csv.push_back(static_cast<std::uint8_t>(ch));
  };
  const auto put_number = [&put](std::uint64_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    put(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)));
  };
  put(kHistogramCsvHeader);
  put("\n");
  const std::size_t rows = std::max(h.x.size(), h.y.size());
  for (std::size_t b = 0; b < rows; ++b) {
    put_number(b);
    put(",");
    if (b < h.x.size()) put_number(h.x[b]);  // empty cell: this axis has no bin b
    put(",");
    if (b < h.y.size()) put_number(h.y[b]);
    put("\n");
  }
  core::write_file_atomically(path, csv);
}

cv::Rect StageDumpWriter::Impl::label_rect(int camera, int column) const {
  using G = ContactSheetGeometry;
  const int x = G::kGutterPx + column * (geometry.cell_width + G::kGutterPx);
  const int y = G::kTitleBandPx + G::kGutterPx +
                camera * (G::kLabelBandPx + geometry.tile_height + G::kGutterPx);
  return {x, y, geometry.cell_width, G::kLabelBandPx};
}

cv::Rect StageDumpWriter::Impl::tile_rect(int camera, int column) const {
  const cv::Rect l = label_rect(camera, column);
  return {l.x + (geometry.cell_width - geometry.tile_width) / 2, l.y + l.height,
          geometry.tile_width, geometry.tile_height};
}

void StageDumpWriter::Impl::draw_label(int camera, int column, const std::string& text) {
  cv::Mat band = sheet(label_rect(camera, column));
  band.setTo(cv::Scalar(kBandBackground));
  put_fitted_text(band, text, 0.42, 3, ContactSheetGeometry::kLabelBandPx - 5);
}

void StageDumpWriter::Impl::draw_tile(int camera, int column, const cv::Mat& image) {
  const cv::Rect r = tile_rect(camera, column);
  cv::Mat tile = sheet(r);  // a view into the sheet: resize / copyTo write in place
  if (r.width == image.cols && r.height == image.rows) {
    image.copyTo(tile);
  } else if (r.width < image.cols) {
    cv::resize(image, tile, r.size(), 0, 0, cv::INTER_AREA);
  } else {
    cv::resize(image, tile, r.size(), 0, 0, cv::INTER_NEAREST);  // integer enlargement
  }
}

// Stages 11–12 as one tile: X histogram in the top half, Y in the bottom, bins ≥ 1 as bars
// scaled to their maximum (bin 0, the still pixels, would dwarf them and is ignored by the
// centroid anyway), the centroid as a grey line.
void StageDumpWriter::Impl::draw_histogram_tile(int camera, const Histograms& h) {
  const cv::Rect r = tile_rect(camera, kDumpImageCount);
  cv::Mat tile = sheet(r);
  tile.setTo(cv::Scalar(0));
  const Centroid cen = centroid_from_histograms(h);
  const int half = r.height / 2;
  constexpr int kTextPx = 13;
  const auto plot = [&](const std::vector<std::uint32_t>& bins, int top, int rows, char axis,
                        double centre) {
    std::uint32_t peak = 0;
    for (std::size_t b = 1; b < bins.size(); ++b) peak = std::max(peak, bins[b]);
    // Very flat images (e.g. 8192 x 8) give tiles a few pixels high: draw what fits.
    const int text_h = std::min(kTextPx, rows);
    const int bars_top = top + text_h;
    const int bars_h = rows - text_h - 1;
    const auto n = static_cast<std::int64_t>(bins.size());
    if (peak > 0 && bars_h > 0) {
      for (int px = 0; px < r.width; ++px) {
        // Bins [b0, b1) fall on pixel column px; the tallest of them is drawn.
        const std::int64_t b0 = std::max<std::int64_t>(1, px * n / r.width);
        const std::int64_t b1 = std::max(b0 + 1, (px + 1) * n / r.width);
        std::uint32_t v = 0;
        for (std::int64_t b = b0; b < b1 && b < n; ++b)
          v = std::max(v, bins[static_cast<std::size_t>(b)]);
        const int bar = static_cast<int>(static_cast<std::int64_t>(v) * bars_h / peak);
        if (bar > 0)
          cv::line(tile, {px, bars_top + bars_h - bar}, {px, bars_top + bars_h - 1},
                   cv::Scalar(kText));
      }
    }
    std::string text = std::string(1, axis) + " max " + std::to_string(peak);
    if (cen.valid) {
      if (bars_h > 0) {
        // Bin b covers pixel columns [b, b + 1) · width / n; the line marks the centroid's.
        const int px = std::clamp(
            static_cast<int>((centre + 0.5) * r.width / static_cast<double>(n)), 0, r.width - 1);
        cv::line(tile, {px, bars_top}, {px, bars_top + bars_h - 1}, cv::Scalar(kCentroidLine));
      }
      char buf[48];
      std::snprintf(buf, sizeof buf, "  c%c %.2f", axis == 'X' ? 'x' : 'y', centre);
      text += buf;
    }
    if (text_h > 0)
      put_fitted_text(tile(cv::Rect(0, top, r.width, text_h)), text, 0.35, 2, kTextPx - 3);
  };
  plot(h.x, 0, half, 'X', cen.cx_px);
  plot(h.y, half, r.height - half, 'Y', cen.cy_px);
  if (!cen.valid) {
    const cv::Rect middle =
        cv::Rect(0, kTextPx + 2, r.width, kTextPx + 4) & cv::Rect(0, 0, r.width, r.height);
    if (middle.area() > 0) put_fitted_text(tile(middle), "no measurement", 0.4, 2, kTextPx);
  }
}

void StageDumpWriter::Impl::draw_title(core::Cycles n) {
  cv::Mat band = sheet(cv::Rect(0, 0, sheet.cols, ContactSheetGeometry::kTitleBandPx));
  band.setTo(cv::Scalar(kBandBackground));
  const std::string text = "trackgrasp PIPE stage dump  cycle_captured " + std::to_string(n) +
                           ": frames I0 " + std::to_string(n) + ", I1 " + std::to_string(n + 1) +
                           ", I2 " + std::to_string(n + 2) + "; centroid out at cycle " +
                           std::to_string(n + params.latency.total()) + "   " +
                           std::string(profile_name(params.profile)) + " " + std::to_string(width) +
                           "x" + std::to_string(height) + ", " + std::to_string(cameras) +
                           (cameras == 1 ? " camera" : " cameras");
  put_fitted_text(band, text, 0.55, 6, ContactSheetGeometry::kTitleBandPx - 9);
}

StageDumpWriter::StageDumpWriter(std::filesystem::path dir, const PipeParams& params, int width,
                                 int height, int cameras)
    : impl_(std::make_unique<Impl>()) {
  // Everything that can reject the input is checked before anything exists on disk.
  validate(params, width, height, kSource);
  if (cameras < 1 || cameras > kMaxCameras)
    throw core::Error(kSource, "cameras " + std::to_string(cameras),
                      "expected 1.." + std::to_string(kMaxCameras));
  Impl& s = *impl_;
  s.dir = std::move(dir);
  s.params = params;
  s.width = width;
  s.height = height;
  s.cameras = cameras;
  s.geometry = contact_sheet_geometry(width, height, cameras);
  s.display.create(height, width, CV_8UC1);
  s.sheet.create(s.geometry.height(), s.geometry.width(), CV_8UC1);
  // Room for an incompressible image plus PNG overhead; imencode then reuses the capacity.
  const std::size_t image_bytes =
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  s.encoded.reserve(std::max(image_bytes, s.sheet.total()) + (std::size_t{64} << 10));
  s.csv.reserve(
      static_cast<std::size_t>(std::max(params.bins_x(width), params.bins_y(height)) + 1) * 32);

  std::error_code ec;
  std::filesystem::create_directories(s.dir, ec);
  if (ec || !std::filesystem::is_directory(s.dir))
    throw core::Error(
        s.dir.string(), "",
        "cannot create the stage-dump folder" + (ec ? ": " + ec.message() : std::string()));
}

StageDumpWriter::~StageDumpWriter() = default;

const std::filesystem::path& StageDumpWriter::dir() const { return impl_->dir; }
const ContactSheetGeometry& StageDumpWriter::sheet_geometry() const { return impl_->geometry; }

void StageDumpWriter::write(core::Cycles cycle_captured, std::span<const StageImages> cameras) {
  Impl& s = *impl_;
  const std::filesystem::path cycle_dir = s.dir / dump_cycle_dir_name(cycle_captured);
  s.check(cameras);
  std::error_code ec;
  std::filesystem::create_directories(cycle_dir, ec);
  if (ec || !std::filesystem::is_directory(cycle_dir))
    throw core::Error(
        cycle_dir.string(), "",
        "cannot create the cycle folder" + (ec ? ": " + ec.message() : std::string()));

  s.sheet.setTo(cv::Scalar(kSheetBackground));
  s.draw_title(cycle_captured);
  for (int c = 0; c < s.cameras; ++c) {
    const StageImages& st = cameras[static_cast<std::size_t>(c)];
    for (int i = 0; i < kDumpImageCount; ++i) {
      const cv::Mat image = s.display_of(st, i);
      s.write_png(cycle_dir / dump_image_file_name(c, i), image);
      const DumpImage& d = kImages[static_cast<std::size_t>(i)];
      std::string label = camera_stage_prefix(c, d.stage, ' ');
      label += stage_name(d.stage);
      if (!d.label.empty()) {
        label += ' ';
        label += d.label;
      }
      s.draw_label(c, i, label);
      s.draw_tile(c, i, image);
    }
    s.write_histograms(cycle_dir / dump_histogram_file_name(c), st.hist);
    std::string label = "cam";
    label += std::to_string(c);
    label += " 11-12 histogram";
    s.draw_label(c, kDumpImageCount, label);
    s.draw_histogram_tile(c, st.hist);
  }
  s.write_png(cycle_dir / kContactSheetFileName, s.sheet);
}

}  // namespace trackgrasp::pipe_emu
