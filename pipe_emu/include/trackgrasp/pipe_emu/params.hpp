#pragma once
// What the emulated PIPE computes: the twelve stages of DESIGN §4 and every parameter of them.
//
// A default marked (a) is the paper's; one marked (i) is our reading where the paper is silent,
// and each (i) is a named field here so that it can be changed and its effect measured.
//
//  #  stage                      data        default                                     cycles
//  1  digitize                   u8          frame → frame buffer (i)                    1
//  2  smooth                     u8 → u8     3x3 binomial /16, round to nearest,         1
//                                            replicate border (i); 5x5 option
//  3  frame buffer               u8          I0 (oldest), I1, I2 smoothed frames (a)     2
//  4  temporal derivative It     u8          |I0 − I1| (a); option |I1 − I2|, |I0 − I2|  1 (4 ∥ 5)
//  5  spatial gradients of I1    i16         3x3 Sobel, sign(G)·(|G| >> 2) (i)           1
//  (transfer) 6  denominator D              u8          sat8(|Ix| + |Iy|) (i) 1 7  two-input LUT
//  V(It, D)     u8          sat8(round(K·It / D)), D = 0 → 0, K = 16 (i) 1 8  threshold M u8 255
//  where V ≥ T, T = 10 (a; units i)         1 9  remove isolated pixels     u8          clear a set
//  pixel with no set 8-neighbour;  2
//                                            outside the image is clear (a, i)
// 10  ramp-AND                   u8 / u16    X = M & x, Y = M & y (a)                    1
// 11  histogram                  u32 bins    per coordinate; pipe1993 wraps at 2^16 (a)  1
// 12  readout + host centroid    double      mean of bins ≥ 1 (bin 0 = still pixels, i)  2
//                                                                                 total 15
// Timing contract (DESIGN §4): `cycle_captured` is the capture cycle of the oldest frame a
// measurement uses (I0); its centroid is out at cycle_captured + latency.total() (15 by default).
// Stages 4 and 5 compute concurrently within the cycle counted under stage 4; the cycle counted
// under stage 5 is the paper's transfer of It, Ix, Iy into the buffers that feed the LUT.
#include <array>
#include <string>
#include <string_view>

#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::pipe_emu {

/// `pipe1993`: 256 x 256 at most, 8-bit ramps, 256-bin histograms with 16-bit wrapping bins —
/// what the 1993 hardware would compute. `wide`: any size up to kMaxWideSide, 16-bit ramps,
/// one 32-bit bin per column / row.
enum class Profile { kPipe1993, kWide };
enum class SmoothKernel { kBinomial3x3, kBinomial5x5 };
/// How stencils (smooth, Sobel) see pixels outside the image.
enum class Border { kReplicate, kZero };
/// Which two of the three buffered frames the temporal derivative differences.
enum class TemporalPair { kI0I1, kI1I2, kI0I2 };
/// The mean capture time of the two frames a measurement differenced, after its I0's capture
/// (DESIGN §4: a measurement is time-stamped there): I0−I1 ½ cycle, I0−I2 1, I1−I2 1½.
inline core::Ticks measurement_offset_ticks(TemporalPair pair) {
  return pair == TemporalPair::kI0I2   ? core::kTicksPerCycle
         : pair == TemporalPair::kI0I1 ? core::kTicksPerCycle / 2
                                       : 3 * core::kTicksPerCycle / 2;
}

enum class Stage : int {
  kDigitize = 0,
  kSmooth,
  kFrameBuffer,
  kTemporal,
  kSpatial,
  kDenominator,
  kLut,
  kThreshold,
  kIsolated,
  kRampAnd,
  kHistogram,
  kReadout,
};
inline constexpr int kStageCount = 12;

/// Short machine name of a stage ("digitize", "smooth", ...), used in dumps and flags.
std::string_view stage_name(Stage s);

/// Per-stage latency in whole vision cycles. Defaults: DESIGN §4, sum 15.
struct StageLatencies {
  std::array<int, kStageCount> cycles = {1, 1, 2, 1, 1, 1, 1, 1, 2, 1, 1, 2};
  int& operator[](Stage s) { return cycles[static_cast<int>(s)]; }
  int operator[](Stage s) const { return cycles[static_cast<int>(s)]; }
  int total() const;
};

inline constexpr int kMinSide = 8;            // smallest image the kernels accept
inline constexpr int kPipe1993MaxSide = 256;  // 8-bit ramps: x, y ≤ 255
inline constexpr int kMaxWideSide = 8192;     // bounded before anything is allocated

struct PipeParams {
  Profile profile = Profile::kPipe1993;
  SmoothKernel smooth_kernel = SmoothKernel::kBinomial3x3;  // (i)
  Border border = Border::kReplicate;                       // (i)
  TemporalPair temporal_pair = TemporalPair::kI0I1;         // (a) "I0 − I1"
  int gradient_shift = 2;                                   // (i) |G| >> 2 keeps 8 bits
  int lut_gain = 16;                                        // (i) K in V = K·It/D
  int threshold = 10;                                       // (a) "10 px per 60 ms"; units (i)
  /// (i) The LUT's noise floor: V = 0 where It < it_floor (the 64K table is programmable, so
  /// the PIPE pays nothing for it). 0 or 1 changes nothing (It = 0 gives V = 0 anyway); 2
  /// ignores the ±1 flips of a rounded, smoothed noisy pixel (docs/render_vision.md).
  int it_floor = 1;
  StageLatencies latency;  // (a) sums to 15

  /// Number of histogram bins per axis for an image of this size.
  int bins_x(int width) const { return profile == Profile::kPipe1993 ? 256 : width; }
  int bins_y(int height) const { return profile == Profile::kPipe1993 ? 256 : height; }
  /// Bins wrap modulo 2^bin_bits (16 for pipe1993, 32 for wide).
  int bin_bits() const { return profile == Profile::kPipe1993 ? 16 : 32; }
};

/// The parameters of a profile with every other field at its default.
PipeParams default_params(Profile profile);

/// Parses "pipe1993" / "wide"; throws core::Error naming `source` (e.g. "--profile") otherwise.
Profile parse_profile(std::string_view text, const std::string& source);
std::string_view profile_name(Profile p);

/// Checks `params` for an image of width x height; throws core::Error naming `source` and the
/// offending field (e.g. "--size", "width") with what was expected.
void validate(const PipeParams& params, int width, int height, const std::string& source);

}  // namespace trackgrasp::pipe_emu
