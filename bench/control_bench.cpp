// The arm's trajectory tick under Google Benchmark (issue 5, Performance: transform equation +
// IK + selection ≤ 5 µs): every 20 ms the trajectory generator evaluates the functionally
// defined X_WO, solves X_WS·X_ST6·X_T6T = X_WO·X_OG for X_ST6, finds all IK solutions and picks
// the in-limits one nearest the joints it commanded last. The input is the default scene's
// train running a 0.15 m circle at 0.3 m/s with the tool hovering 0.08 m above it, pre-generated
// so only the tick is timed. `allocs_per_tick` counts global operator new calls in the timed
// loop (must be 0: the solutions live in a std::array).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "bench/alloc_counter.hpp"
#include "trackgrasp/control/ik.hpp"
#include "trackgrasp/control/transform_equation.hpp"

namespace trackgrasp::control {
namespace {

using core::Mat3;
using core::Pose;
using core::Vec3;

// X_WO of a train on a 0.15 m circle about the default track centre, heading along it.
std::vector<Pose> train_poses(int n) {
  std::vector<Pose> X;
  for (int k = 0; k < n; ++k) {
    const double a = 0.3 / 0.15 * 0.02 * k;  // 20 ms ticks
    X.push_back(core::make_pose(
        Eigen::AngleAxisd(a + std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix(),
        Vec3(0.58 + 0.15 * std::cos(a), 0.15 * std::sin(a), 0.01)));
  }
  return X;
}

// The hover grasp: tool pointing down, 0.06 + 0.08 m above the rail top, x along the heading.
Pose hover_X_OG() {
  Mat3 R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return core::make_pose(R, Vec3(0.0, 0.0, 0.14));
}

const TransformEquation& scene() {
  static const TransformEquation eq =
      TransformEquation::with_gripper(core::make_pose(Mat3::Identity(), Vec3(0, 0, 0.31)), 0.15);
  return eq;
}

// The starting joints: the hovering configuration (right arm, elbow up, no flip).
JointVector start_q(const Pose& X_WO0) {
  const IkSolutions all = puma560_ik(scene().solve_X_ST6(X_WO0, hover_X_OG()), kPuma560Qz);
  for (int k = 0; k < all.count; ++k) {
    const IkSolution& s = all.solution[static_cast<std::size_t>(k)];
    if (s.arm == Arm::kRight && s.elbow == Elbow::kUp && s.wrist == Wrist::kNoFlip) return s.q;
  }
  return kPuma560Qz;
}

void BM_TrajectoryTick(benchmark::State& state) {
  // One lap (157 ticks) of poses: q6 turns once per lap, so the lap is restarted from the
  // starting joints rather than run on into q6's limit.
  const auto X_WO = train_poses(157);
  const Pose X_OG = hover_X_OG();
  const JointVector q0 = start_q(X_WO[0]);
  JointVector q = q0;
  std::size_t k = 0;
  std::int64_t allocs = 0, not_ok = 0;
  for (auto _ : state) {
    const std::int64_t before = bench::operator_new_calls();
    const IkChoice c = ik_for_grasp(scene(), X_WO[k], X_OG, q);
    allocs += bench::operator_new_calls() - before;
    not_ok += c.status == IkStatus::kOk ? 0 : 1;
    q = c.q;
    benchmark::DoNotOptimize(q);
    if (++k == X_WO.size()) {
      k = 0;
      q = q0;
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["allocs_per_tick"] = benchmark::Counter(static_cast<double>(allocs) / n);
  state.counters["not_ok_per_tick"] = benchmark::Counter(static_cast<double>(not_ok) / n);
}
BENCHMARK(BM_TrajectoryTick);

// The parts, for the breakdown: the transform equation alone, all IK solutions, the choice.
void BM_TransformEquation(benchmark::State& state) {
  const auto X_WO = train_poses(157);
  const Pose X_OG = hover_X_OG();
  std::size_t k = 0;
  for (auto _ : state) {
    Pose X_ST6 = scene().solve_X_ST6(X_WO[k], X_OG);
    benchmark::DoNotOptimize(X_ST6);
    if (++k == X_WO.size()) k = 0;
  }
}
BENCHMARK(BM_TransformEquation);

void BM_IkAllSolutions(benchmark::State& state) {
  const auto X_WO = train_poses(157);
  std::vector<Pose> X_ST6;
  for (const Pose& X : X_WO) X_ST6.push_back(scene().solve_X_ST6(X, hover_X_OG()));
  const JointVector q = start_q(X_WO[0]);
  std::size_t k = 0;
  std::int64_t allocs = 0;
  for (auto _ : state) {
    const std::int64_t before = bench::operator_new_calls();
    IkSolutions all = puma560_ik(X_ST6[k], q);
    allocs += bench::operator_new_calls() - before;
    benchmark::DoNotOptimize(all);
    if (++k == X_ST6.size()) k = 0;
  }
  state.counters["allocs_per_call"] =
      benchmark::Counter(static_cast<double>(allocs) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_IkAllSolutions);

void BM_SelectNearest(benchmark::State& state) {
  const auto X_WO = train_poses(1);
  const JointVector q = start_q(X_WO[0]);
  const IkSolutions all = puma560_ik(scene().solve_X_ST6(X_WO[0], hover_X_OG()), q);
  for (auto _ : state) {
    IkChoice c = puma560_select_nearest(all, q);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_SelectNearest);

void BM_ForwardKinematics(benchmark::State& state) {
  JointVector q = {0.1, 0.6, -1.2, 0.3, 0.8, 0.2};
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    Pose X = puma560_fk(q);
    benchmark::DoNotOptimize(X);
  }
}
BENCHMARK(BM_ForwardKinematics);

}  // namespace
}  // namespace trackgrasp::control

BENCHMARK_MAIN();

// --- Appended: the joint servos (control/servo.hpp) --------------------------------------------
// Over one trajectory period (issue 5, Performance: ≤ 20 µs): one command (the lap's IK joints,
// rate-limited, with their velocity fed forward) and 20 steps of the 1 kHz servo. The commands
// are pre-generated so only the servo is timed; `allocs_per_period` must be 0.
#include "trackgrasp/control/servo.hpp"

namespace trackgrasp::control {
namespace {

void BM_ServoPeriod(benchmark::State& state) {
  constexpr core::Ticks kPeriod = 20 * core::kTicksPerMillisecond;
  const auto X_WO = train_poses(157);
  const JointVector q0 = start_q(X_WO[0]);
  std::vector<RateLimitedCommand> cmds;
  CommandRateLimiter shaper(q0);
  for (const Pose& X : X_WO)
    cmds.push_back(
        shaper.shape(ik_for_grasp(scene(), X, hover_X_OG(), shaper.previous()).q, kPeriod));
  JointServo servo({}, q0);
  std::size_t k = 0;
  std::int64_t allocs = 0;
  for (auto _ : state) {
    const std::int64_t before = bench::operator_new_calls();
    servo.set_command(cmds[k].q, cmds[k].qd_radps);
    servo.advance_to(servo.now() + kPeriod);
    allocs += bench::operator_new_calls() - before;
    benchmark::DoNotOptimize(servo.q());
    if (++k == cmds.size()) {
      k = 0;
      servo.reset(q0, servo.now());  // the lap again from the start, as BM_TrajectoryTick
    }
  }
  state.counters["allocs_per_period"] =
      benchmark::Counter(static_cast<double>(allocs) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ServoPeriod);

}  // namespace
}  // namespace trackgrasp::control
