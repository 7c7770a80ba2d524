#pragma once
// Private: the fused schedule (backend.hpp, "fused") — stages 4–11 in one row-tiled Highway
// pass with no full-size intermediate, bit-identical to running the stage kernels one by one
// (tests/pipe_emu/fused_test.cpp).
//
// Usage: make_backend(BackendKind::kFused, ...) (backend_factory.cpp); tests construct it
// directly to see how many row bands it uses.
//
// Ingest (stages 1–2) smooths row by row through a padded u16 row buffer and copies each row
// into the frame buffer while it is still in L1. Measure, per row y of a band, with I1 the
// middle frame and A, B the temporal pair:
//   1. S(y) = [V ≥ T], stages 4–8 at once, as one bit per pixel. It = |A − B| goes to a u8
//      row; the Sobel of I1 goes through padded u16 / i16 row buffers (vertical pass, then
//      horizontal); D and V are never stored:
//      for 1 ≤ T ≤ 255 the threshold is folded into the LUT as a multiply-compare
//          V ≥ T  ⟺  D ≥ 1  and  K·It ≥ T·D − ⌊D/2⌋        (derivation in backend_fused.cpp)
//      whose operands fit u16; T ≤ 0 sets every pixel, T ≥ 256 none. A row (or vector) whose
//      It never reaches ⌈T/K⌉ — the smallest It the inequality admits — is all clear and
//      skips the Sobel. Dense rows (sensor noise puts an It ≥ 1 in nearly every vector) leave
//      the per-vector test out: a row that skipped fewer than 1 in 8 vectors makes the next
//      rows run without it, and every 8th row runs with it again to re-decide.
//   2. M(y), stage 9, from S(y − 1 .. y + 1) in a ring of S rows (u64 words: a shift per
//      neighbour), formed once S(y + 2) is done so that it never loads fresh stores.
//   3. Stages 10–11 without images: each set pixel of M adds 1 to its column's and its row's
//      count. X = M & x is then x where M is set and 0 elsewhere, so bin v ≥ 1 of the X
//      histogram is the sum of the counts of the columns whose ramp value is v, bin 0 holds
//      the rest of the W·H pixels, and the profile's wrap (2^16 for pipe1993) is applied last —
//      exactly scalar::histogram on the ramp-AND images. With a keep mask (FrameSet::keep) a
//      set bit of M whose keep byte is 0 is cleared first; only the (sparse) set bits look
//      at the mask, so a mask costs next to nothing when little moves.
// Bands: with row_threads > 1 and a large enough image, rows split into bands processed by
// tbb::parallel_for; a band recomputes the S rows of its two halo rows, owns its column
// counts, and the bands' counts are summed in a fixed order, so the result is the same for
// any thread count. Every buffer is allocated in the constructor.
#include <cstdint>
#include <vector>

#include "backend_stagewise.hpp"
#include "trackgrasp/pipe_emu/backend.hpp"
#include "trackgrasp/pipe_emu/kernels.hpp"

namespace trackgrasp::pipe_emu {

namespace fused {

/// Spare elements on both sides of every row buffer: one full vector of the widest target, so
/// loads at x − 1 .. x + lanes stay inside the allocation.
inline constexpr int kPad = 64;

/// One band's row buffers and counts. Plain pointers into the planes so the per-target code
/// (backend_fused.cpp) reads them without knowing the owner.
struct BandBuffers {
  explicit BandBuffers(int width);
  int width;
  int words;  // u64 words per bit row: ⌈width / 64⌉
  // Row buffers come in pairs (and S rows in a ring of four) so that no pass reads what the
  // pass just before it stored (see measure_rows in backend_fused.cpp).
  std::uint16_t* smooth_v[2];  // stage 2 vertical sums, padded
  std::uint16_t* sobel_vs[2];  // stage 5 vertical [1 2 1] sums, padded; index = row parity
  std::int16_t* sobel_vd[2];   // stage 5 vertical differences, padded; index = row parity
  std::uint8_t* it_row[2];     // stage 4, It of a row; index = row parity
  std::uint8_t* zero_row;      // ≥ width zeros: rows outside the image under Border::kZero
  std::uint64_t* s_rows[4];    // ring of S rows, one bit per pixel, a zero word on each side
  std::uint64_t* zero_bits;    // a clear S row (outside the image, or a row with nothing set)
  std::uint8_t* col8;          // per-column counts of set M pixels since the last flush (≤ 255)
  std::uint32_t* col32;        // per-column counts of set M pixels in this band

 private:
  core::Plane<std::uint16_t> rows16_;
  core::Plane<std::uint64_t> bits_;
  core::Plane<std::uint8_t> bytes_;
  core::Plane<std::uint32_t> col32_;
};

/// What is constant across one measure() call.
struct MeasureJob {
  core::ConstImageView<std::uint8_t> a, b;  // the temporal pair: It = |a − b|
  core::ConstImageView<std::uint8_t> i1;    // the gradient frame
  int width = 0;
  int height = 0;
  Border border = Border::kReplicate;
  int shift = 2;
  int gain = 16;
  int threshold = 10;
  int it_min = 1;  // max(⌈T/K⌉, it_floor): no pixel with a smaller It is set (1 ≤ T ≤ 255)
  bool floor_check =
      false;  // it_min > ⌈T/K⌉: the multiply-compare alone does not imply It ≥ it_min
  std::uint32_t* row_counts = nullptr;        // [height]: set M pixels per row (each band its rows)
  core::ConstImageView<std::uint8_t> keep{};  // stage 10's mask input (FrameSet::keep) or none
};

struct IngestJob {
  core::ConstImageView<std::uint8_t> captured;
  core::ImageView<std::uint8_t> digitized;
  core::ImageView<std::uint8_t> smoothed;
  SmoothKernel kernel = SmoothKernel::kBinomial3x3;
  Border border = Border::kReplicate;
};

/// Rows [y0, y1) of stages 1–2 (dispatched to the best Highway target).
void ingest_band(const IngestJob& job, BandBuffers& buf, int y0, int y1);
/// Rows [y0, y1) of stages 4–11: fills buf.col32 (zeroed first) and job.row_counts[y0, y1).
void measure_band(const MeasureJob& job, BandBuffers& buf, int y0, int y1);

}  // namespace fused

class FusedBackend final : public Backend {
 public:
  FusedBackend(const PipeParams& params, int width, int height, int row_threads);
  BackendKind kind() const override { return BackendKind::kFused; }
  void ingest(core::ConstImageView<std::uint8_t> captured, core::ImageView<std::uint8_t> digitized,
              core::ImageView<std::uint8_t> smoothed) override;
  void measure(const FrameSet& frames, Histograms& out) override;
  /// Stage by stage with the simd kernels (the dumps need every image); equal to measure().
  void measure_stages(const FrameSet& frames, StageImages& out) override;

  /// How many row bands ingest / measure split into (1 = no threading). For tests.
  int bands() const { return static_cast<int>(band_rows_.size()) - 1; }

 private:
  template <class Fn>
  void for_each_band(const Fn& fn);

  PipeParams params_;
  int width_;
  int height_;
  std::vector<int> band_rows_;  // band k is rows [band_rows_[k], band_rows_[k + 1])
  std::vector<fused::BandBuffers> buffers_;
  std::vector<std::uint32_t> row_counts_;
  // measure_stages: the simd stage kernels and their state.
  KernelSet kernels_;
  NormalFlowLut lut_;
  KernelScratch scratch_;
};

}  // namespace trackgrasp::pipe_emu
