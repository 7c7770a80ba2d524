#pragma once
// Private: the cold start and bookkeeping shared by the filters that estimate a heading in the
// XY plane (ctrv, imm). One point gives a position but no heading, so:
//   stage 0 → the first measurement is held (and starts the altitude filter);
//   stage 1 → a second measurement at a later time lets the caller initialise its model from
//             the two points (a repeat at the same time is averaged into the first);
//   stage 2 → running.
// A gap longer than kMaxCoastS restarts at stage 0. Altitude z runs its own 1-D
// constant-velocity filter throughout, so predictions have z from the first point on.
//
//     double T = 0.0;
//     switch (start_.begin(name(), t, z, T)) {
//       case PlanarStart::Step::kSkip: return;
//       case PlanarStart::Step::kInitialise: init_from(start_.first(), z->head<2>(), T);
//                                            start_.running(t); return;
//       case PlanarStart::Step::kRun: break;
//     }
//     ... predict by T, correct with z ...;  start_.running(t);
#include <optional>
#include <string_view>

#include "filters_internal.hpp"
#include "kalman_poly.hpp"

namespace trackgrasp::tracking::detail {

class PlanarStart {
 public:
  enum class Step { kSkip, kInitialise, kRun };

  PlanarStart(double q_z, double r_m) : z_(q_z, r_m) {}

  void reset() { stage_ = 0; }

  /// Checks the input (check_update), restarts after a long gap, runs the altitude filter and
  /// says what the caller does with `z`; `T` is the time since the last accepted measurement.
  Step begin(std::string_view filter, core::Ticks t, const std::optional<core::Vec3>& z,
             double& T) {
    check_update(filter, t_last_, stage_ > 0, t, z);
    if (!z) return Step::kSkip;
    if (stage_ > 0 && seconds_between(t_last_, t) > kMaxCoastS) stage_ = 0;
    T = stage_ > 0 ? seconds_between(t_last_, t) : 0.0;
    const Eigen::Matrix<double, 1, 1> zz(z->z());
    if (stage_ == 0) {
      first_ = z->head<2>();
      z_.start(zz, Eigen::Vector2d(0.0, 0.5));
      stage_ = 1;
      t_last_ = t;
      return Step::kSkip;
    }
    z_.advance(T);
    z_.correct(zz);
    if (stage_ == 1) {
      if (T <= 0.0) {
        first_ = 0.5 * (first_ + z->head<2>());
        return Step::kSkip;
      }
      return Step::kInitialise;
    }
    return Step::kRun;
  }

  /// The model is (now) running and has taken the measurement of time t.
  void running(core::Ticks t) {
    stage_ = 2;
    t_last_ = t;
  }

  /// The part of predict() that does not depend on the model: nothing before the first point,
  /// the held point (with predicted altitude) before the second. Returns true when the caller's
  /// model must fill out.p_W.xy and the velocity; `tau` is the time past the last measurement
  /// and `z` the altitude and its rate there.
  bool begin_predict(core::Ticks t_future, FilterOutput& out, double& tau,
                     Eigen::Vector2d& z) const {
    if (stage_ == 0) return false;
    tau = seconds_between(t_last_, t_future);
    out.initialised = true;
    z = z_.extrapolated(tau);
    if (stage_ == 1) {
      out.p_W << first_.x(), first_.y(), z(0);
      return false;
    }
    return true;
  }

  const Eigen::Vector2d& first() const { return first_; }

  /// What the two points of the start (first(), then m after T > 0 s) say, with the
  /// variances both planar filters start from: position r², each velocity component
  /// 2 r²/T² (a difference of two noisy points) + (0.1 m/s)² (the motion may not be straight).
  struct TwoPointStart {
    Eigen::Vector2d p, v;
    double var_p, var_v;
  };
  TwoPointStart two_point_start(const Eigen::Vector2d& m, double T, double r_m) const {
    const double r2 = r_m * r_m;
    return {m, (m - first_) / T, r2, 2.0 * r2 / (T * T) + 0.01};
  }

 private:
  PolyKalman<2, 1> z_;
  int stage_ = 0;
  core::Ticks t_last_ = 0;
  Eigen::Vector2d first_ = Eigen::Vector2d::Zero();
};

}  // namespace trackgrasp::tracking::detail
