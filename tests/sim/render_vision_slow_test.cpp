// The render vision mode's accuracy table (docs/render_vision.md) at 10, 20 and 30 cm/s with
// the arm parked, following 0.08 m above the train and descending onto it, with the defaults
// (search window around a prediction 2 cm ahead; the arm mask only while acquiring): 10 s per
// case. Prints the table it checks.
#include <gtest/gtest.h>

#include <cstdio>

#include "render_vision_eval.hpp"

namespace trackgrasp::sim {
namespace {

using testing::ArmMotion;

TEST(RenderVisionAccuracy, DefaultSceneAtTenToThirtyCentimetresPerSecond) {
  // Bounds from the measured table with margin: every output triangulates (measured 100 %);
  // mean error per axis within 25 mm (measured worst: −15 mm vertical, the parked arm at
  // 20 cm/s: the motion centroid sits low); RMS per axis within 25 mm (measured worst 19 mm).
  constexpr double kMinValid = 0.98;
  constexpr double kMaxBiasMm = 25.0;
  constexpr double kMaxRmsMm = 25.0;
  std::printf("%-5s %-8s %6s | %7s %7s %7s | %7s %7s %7s | %6s\n", "v", "arm", "valid", "b_cross",
              "b_along", "b_vert", "r_cross", "r_along", "r_vert", "us");
  for (const double v : {0.1, 0.2, 0.3})
    for (const ArmMotion arm : {ArmMotion::kParked, ArmMotion::kFollow, ArmMotion::kDescend}) {
      testing::EvalConfig cfg;
      cfg.speed_mps = v;
      cfg.arm = arm;
      cfg.cycles = 600;
      const testing::EvalResult r = testing::evaluate(cfg);
      const char* name = arm == ArmMotion::kParked   ? "parked"
                         : arm == ArmMotion::kFollow ? "follow"
                                                     : "descend";
      std::printf("%-5.2f %-8s %6.3f | %7.1f %7.1f %7.1f | %7.1f %7.1f %7.1f | %6.0f\n", v, name,
                  r.valid_fraction(), r.bias_mm.y(), r.bias_mm.x(), r.bias_mm.z(), r.rms_mm.y(),
                  r.rms_mm.x(), r.rms_mm.z(), r.us_per_cycle);
      SCOPED_TRACE(std::string(name) + " at " + std::to_string(v) + " m/s");
      EXPECT_GE(r.valid_fraction(), kMinValid);
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT(std::abs(r.bias_mm[i]), kMaxBiasMm) << "axis " << i;
        EXPECT_LT(r.rms_mm[i], kMaxRmsMm) << "axis " << i;
      }
    }
}

}  // namespace
}  // namespace trackgrasp::sim
