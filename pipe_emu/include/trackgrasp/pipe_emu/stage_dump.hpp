#pragma once
// Stage dumps (DESIGN §4): every stage's image of one measurement as PNG, the histograms as
// CSV, and one labelled contact sheet per cycle with every stage of every camera.
//
// Usage (what `trackgrasp pipe --dump DIR --dump-cycles A:B` does, see run.cpp):
//     std::vector<StageImages> stages;                  // one per camera, allocated once
//     for (int c = 0; c < cams; ++c) stages.emplace_back(params, w, h);
//     StageDumpWriter dump(dir, params, w, h, cams);    // creates dir; throws core::Error
//     ...
//     pipe.step(frames, stages);                        // keeps the computed measurement's stages
//     dump.write(pipe.computed_cycle_captured(), stages);
//
// Layout of one call, with c the camera, NN the DESIGN §4 stage number and <stage> its
// stage_name() (docs/stage_dumps.md has the same table):
//     DIR/cycle_<NNNNNN>/                               cycle_captured, zero-padded to 6 digits
//       cam<c>_01_digitize_i0.png  _i1  _i2             stage 1, the frames of I0, I1, I2
//       cam<c>_02_smooth_i0.png    _i1  _i2             stages 2–3, the frame buffer I0, I1, I2
//       cam<c>_04_temporal.png                          It
//       cam<c>_05_spatial_ix.png   cam<c>_05_spatial_iy.png   signed, see signed_to_display
//       cam<c>_06_denominator.png  cam<c>_07_lut.png  cam<c>_08_threshold.png
//       cam<c>_09_isolated.png
//       cam<c>_10_ramp_and_x.png   cam<c>_10_ramp_and_y.png   wide: see ramp16_to_display
//       cam<c>_histograms.csv                           stage 11
//       contact_sheet.png                               every image above + a histogram tile
// The folder is named by `cycle_captured`, the capture cycle of I0 (DESIGN §4): it holds the
// frames captured at cycle_captured, +1 and +2 and what the measurement made of them — the
// measurement whose centroid comes out at cycle_captured + latency.total().
//
// PNGs are 8-bit grey, the same size as the image. Display mappings (exact):
//   u8 stages 1, 2, 4, 6–9 and pipe1993 ramps: the value itself (the PNG reads back as the plane)
//   Ix, Iy (i16, ±255):  signed_to_display(v) = clamp(128 + floor(v / 2), 0, 255),
//                        so 0 → 128 (mid-grey), −255 → 0, +255 → 255
//   wide ramps (u16, 0 .. side − 1):  ramp16_to_display(v, side) = round(255 · v / (side − 1)),
//                        side = width for X, height for Y
//
// Histogram CSV (stage 11): header `bin,x_count,y_count`, one row per bin b = 0 .. max(bins_x,
// bins_y) − 1; a cell is empty where that axis has no bin b (wide profile, width ≠ height).
// The counts are what the PIPE reads out: for pipe1993 each bin has wrapped modulo 2^16, so a
// column sums to width·height mod 2^16 (a 256 x 256 image's bin 0 reads 0 when nothing moves);
// for wide a column sums to width·height. Stage 12 follows from the file alone:
//     n_x = Σ_{b ≥ 1} x_count[b],   cx_px = Σ_{b ≥ 1} b · x_count[b] / n_x   (likewise y)
// bin 0 (still pixels and moving pixels of column / row 0) is ignored, and n_x = 0 or n_y = 0
// is "no measurement" — exactly centroid_from_histograms().
//
// Contact sheet: 8-bit grey, a title band (cycle, frames, profile, size), then one row per
// camera, one column per image above in the order listed plus a last column for stages 11–12
// (the X and Y histograms over bins ≥ 1 as bars, the centroid as a grey line and in text). Each
// tile has a label band above it ("cam0 05 spatial Ix"). Tiles are the image downscaled
// (INTER_AREA) so the longer side is at most 256 px; images with a longer side under 128 px are
// enlarged by an integer factor (nearest neighbour) so the labels stay legible. Size:
// contact_sheet_geometry().
//
// Errors: the constructor throws core::Error naming DIR when it cannot be created (e.g. a path
// below a regular file) or when params / sizes are invalid; write() throws core::Error naming
// the file it could not write, or "stage dump" and the field when `cameras` does not match the
// constructor's sizes. Every file is encoded in memory and written atomically (temporary +
// rename), so a file is either complete or absent; a failed write() may leave the files of that
// cycle written before the failure.
//
// Memory: the display scratch, the sheet and the encode buffers are allocated in the
// constructor; write() reuses them (libpng's internals aside). Not thread-safe: one writer per
// thread.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "trackgrasp/core/ticks.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/params.hpp"

namespace trackgrasp::pipe_emu {

/// Display value of a signed gradient (stage 5): clamp(128 + floor(v / 2), 0, 255).
/// 0 → 128, −255 → 0, +255 → 255; each grey level holds two adjacent values (−1 and −2 → 127,
/// 0 and 1 → 128), so the PNG loses the lowest bit of Ix, Iy but never their sign.
constexpr std::uint8_t signed_to_display(std::int16_t v) {
  const int g = 128 + (v >> 1);  // arithmetic shift: floor(v / 2), also for negative v
  return static_cast<std::uint8_t>(g < 0 ? 0 : (g > 255 ? 255 : g));
}

/// Display value of a 16-bit ramp-AND pixel (stage 10, wide profile) of an axis with `side`
/// pixels (width for X, height for Y): round(255 · v / (side − 1)), clamped to 255, so the last
/// column / row is white. Integer arithmetic, exact for every side ≤ kMaxWideSide.
constexpr std::uint8_t ramp16_to_display(std::uint16_t v, int side) {
  if (side < 2) return v == 0 ? 0 : 255;
  const int g = (static_cast<int>(v) * 255 + (side - 1) / 2) / (side - 1);
  return static_cast<std::uint8_t>(g > 255 ? 255 : g);
}

/// One image of a dump: its stage and, for stages with several images, which one.
struct DumpImage {
  Stage stage;
  std::string_view part;   // file-name suffix: "i0", "ix", "x", ... or "" for one image
  std::string_view label;  // on the contact sheet: "I0", "Ix", "X", ... or ""
};

/// The images of one camera, in file / contact-sheet column order (15 of them).
inline constexpr int kDumpImageCount = 15;
std::span<const DumpImage> dump_images();

/// "cycle_000123" (at least 6 digits). Throws core::Error for a negative cycle.
std::string dump_cycle_dir_name(core::Cycles cycle_captured);
/// "cam0_05_spatial_ix.png" for dump_images()[index] of camera `camera`.
std::string dump_image_file_name(int camera, int index);
/// "cam0_histograms.csv".
std::string dump_histogram_file_name(int camera);
inline constexpr std::string_view kContactSheetFileName = "contact_sheet.png";
inline constexpr std::string_view kHistogramCsvHeader = "bin,x_count,y_count";

/// Pixel layout of the contact sheet:
///   width  = columns · cell_width + (columns + 1) · kGutterPx
///   height = kTitleBandPx + rows · (kLabelBandPx + tile_height + kGutterPx) + kGutterPx
/// Cell (row r = camera, column k): label band at x = kGutterPx + k · (cell_width + kGutterPx),
/// y = kTitleBandPx + kGutterPx + r · (kLabelBandPx + tile_height + kGutterPx); the tile right
/// below it, centred in the cell (cell_width > tile_width only for very narrow images).
struct ContactSheetGeometry {
  static constexpr int kTitleBandPx = 28;
  static constexpr int kLabelBandPx = 18;
  static constexpr int kGutterPx = 4;
  static constexpr int kMaxTileSidePx = 256;
  static constexpr int kMinTileSidePx = 128;   // smaller images are enlarged up to this
  static constexpr int kMinCellWidthPx = 128;  // room for a label
  int tile_width = 0;
  int tile_height = 0;
  int cell_width = 0;
  int columns = 0;  // kDumpImageCount + 1 (the histogram tile)
  int rows = 0;     // cameras
  int width() const { return columns * cell_width + (columns + 1) * kGutterPx; }
  int height() const {
    return kTitleBandPx + rows * (kLabelBandPx + tile_height + kGutterPx) + kGutterPx;
  }
};

/// The sheet's layout for `cameras` images of width x height.
ContactSheetGeometry contact_sheet_geometry(int width, int height, int cameras);

class StageDumpWriter {
 public:
  /// Creates `dir` (and its parents) if needed. `params` / sizes as for PipeEmulator;
  /// `cameras` in 1..16. Throws core::Error (see the file comment).
  StageDumpWriter(std::filesystem::path dir, const PipeParams& params, int width, int height,
                  int cameras);
  ~StageDumpWriter();
  StageDumpWriter(const StageDumpWriter&) = delete;
  StageDumpWriter& operator=(const StageDumpWriter&) = delete;

  /// Writes DIR/cycle_<cycle_captured>/ for `cameras` (one StageImages per camera, each filled
  /// by PipeEmulator::step for the measurement of `cycle_captured`, sized as the constructor's).
  /// Overwrites a dump of the same cycle.
  void write(core::Cycles cycle_captured, std::span<const StageImages> cameras);

  const std::filesystem::path& dir() const;
  const ContactSheetGeometry& sheet_geometry() const;

 private:
  struct Impl;  // OpenCV stays out of the public header (pipe_emu links it privately)
  std::unique_ptr<Impl> impl_;
};

}  // namespace trackgrasp::pipe_emu
