// The render vision mode's accuracy tables (docs/render_vision.md) at 10, 20 and 30 cm/s with
// the arm parked, following 0.08 m above the train and descending onto it (search window around
// a prediction 2 cm ahead), 10 s per case, for the open-loop tuning and the defaults. Prints the
// tables it checks.
#include <gtest/gtest.h>

#include <cstdio>

#include "render_vision_eval.hpp"

namespace trackgrasp::sim {
namespace {

using testing::ArmMotion;

struct Bounds {
  double min_valid, max_bias_mm, max_rms_mm;
};

void check_table(const RenderVisionParams& vision, const Bounds& bounds) {
  std::printf("%-5s %-8s %6s | %7s %7s %7s | %7s %7s %7s | %6s\n", "v", "arm", "valid", "b_cross",
              "b_along", "b_vert", "r_cross", "r_along", "r_vert", "us");
  for (const double v : {0.1, 0.2, 0.3})
    for (const ArmMotion arm : {ArmMotion::kParked, ArmMotion::kFollow, ArmMotion::kDescend}) {
      testing::EvalConfig cfg;
      cfg.speed_mps = v;
      cfg.arm = arm;
      cfg.cycles = 600;
      cfg.vision = vision;
      const testing::EvalResult r = testing::evaluate(cfg);
      const char* name = arm == ArmMotion::kParked   ? "parked"
                         : arm == ArmMotion::kFollow ? "follow"
                                                     : "descend";
      std::printf("%-5.2f %-8s %6.3f | %7.1f %7.1f %7.1f | %7.1f %7.1f %7.1f | %6.0f\n", v, name,
                  r.valid_fraction(), r.bias_mm.y(), r.bias_mm.x(), r.bias_mm.z(), r.rms_mm.y(),
                  r.rms_mm.x(), r.rms_mm.z(), r.us_per_cycle);
      SCOPED_TRACE(std::string(name) + " at " + std::to_string(v) + " m/s");
      EXPECT_GE(r.valid_fraction(), bounds.min_valid);
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT(std::abs(r.bias_mm[i]), bounds.max_bias_mm) << "axis " << i;
        EXPECT_LT(r.rms_mm[i], bounds.max_rms_mm) << "axis " << i;
      }
    }
}

// The open-loop tuning (the first render-vision defaults: window 0.07 / 0.09 m, min_pixels 6,
// no ego render; the harness always gives a prediction, so no ego-motion mask applied) — the table
// of docs/render_vision.md. Bounds from that table with margin: every output triangulates (measured
// 100 %); mean error per axis within 25 mm (measured worst −15 mm vertical); RMS per axis within 25
// mm (worst 19 mm).
TEST(RenderVisionAccuracy, OpenLoopTuningAtTenToThirtyCentimetresPerSecond) {
  RenderVisionParams p = default_render_vision_params();
  p.ego_render = false;
  p.window_radius_m = 0.07;
  p.window_half_length_m = 0.09;
  p.min_pixels = 6;
  check_table(p, {0.98, 25.0, 25.0});
}

// The defaults (the rendered ego-motion mask, window 0.12 / 0.1 m, min_pixels 30), chosen for
// the closed loop, where the arm and its shadow move with the prediction: in this open-loop
// harness (the arm following the *true* train) they are less accurate — measured 2026-12-15:
// valid 0.90–1.0, bias up to −31 mm (vertical, descending), RMS up to 60 mm (along, descending
// at 30 cm/s). Bounds with margin; a regression beyond them fails.
TEST(RenderVisionAccuracy, DefaultsAtTenToThirtyCentimetresPerSecond) {
  check_table(default_render_vision_params(), {0.85, 40.0, 70.0});
}

}  // namespace
}  // namespace trackgrasp::sim
