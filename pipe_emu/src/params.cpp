#include "trackgrasp/pipe_emu/params.hpp"

#include <numeric>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::pipe_emu {

using core::Error;

std::string_view stage_name(Stage s) {
  static constexpr std::array<std::string_view, kStageCount> kNames = {
      "digitize", "smooth",    "frame_buffer", "temporal", "spatial",   "denominator",
      "lut",      "threshold", "isolated",     "ramp_and", "histogram", "readout"};
  return kNames.at(static_cast<std::size_t>(s));
}

int StageLatencies::total() const { return std::accumulate(cycles.begin(), cycles.end(), 0); }

PipeParams default_params(Profile profile) {
  PipeParams p;
  p.profile = profile;
  return p;
}

Profile parse_profile(std::string_view text, const std::string& source) {
  if (text == "pipe1993") return Profile::kPipe1993;
  if (text == "wide") return Profile::kWide;
  throw Error(source, std::string(text), "unknown profile (expected pipe1993 or wide)");
}

std::string_view profile_name(Profile p) { return p == Profile::kPipe1993 ? "pipe1993" : "wide"; }

void validate(const PipeParams& params, int width, int height, const std::string& source) {
  const int max_side = params.profile == Profile::kPipe1993 ? kPipe1993MaxSide : kMaxWideSide;
  const std::string range = std::to_string(kMinSide) + ".." + std::to_string(max_side) +
                            " for profile " + std::string(profile_name(params.profile));
  if (width < kMinSide || width > max_side)
    throw Error(source, "width " + std::to_string(width), "expected " + range);
  if (height < kMinSide || height > max_side)
    throw Error(source, "height " + std::to_string(height), "expected " + range);
  if (params.gradient_shift < 0 || params.gradient_shift > 8)
    throw Error(source, "gradient_shift", "expected 0..8");
  if (params.lut_gain < 1 || params.lut_gain > 255)
    throw Error(source, "lut_gain", "expected 1..255");
  if (params.it_floor < 0 || params.it_floor > 255)
    throw Error(source, "it_floor", "expected 0..255");
  if (params.threshold < 0 || params.threshold > 256)
    throw Error(source, "threshold", "expected 0..256 (256 = nothing ever moves)");
  for (int i = 0; i < kStageCount; ++i) {
    if (params.latency.cycles[i] < 0 || params.latency.cycles[i] > 600)
      throw Error(source, "latency." + std::string(stage_name(static_cast<Stage>(i))),
                  "expected 0..600 cycles");
  }
  // The 3-frame buffer fills one frame per cycle: the two frames after I0 cannot be there
  // sooner than two cycles after it.
  if (params.latency[Stage::kFrameBuffer] < 2)
    throw Error(source, "latency.frame_buffer",
                "expected ≥ 2 (the two newer frames of the buffer arrive one per cycle)");
}

}  // namespace trackgrasp::pipe_emu
