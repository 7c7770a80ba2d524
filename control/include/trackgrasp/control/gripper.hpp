#pragma once
// The parallel-jaw gripper (DESIGN §7, issue 5 "Servo and gripper"): the distance between the
// jaws' inner faces (world/world.hpp's ArmState::jaw_opening_m) moves linearly in time.
//
//     Gripper g(GripperParams{}, t0);         // open, 0.09 m
//     g.command_close(t, train_width_m);      // GRASP: the jaws stop on the train, state closed
//     g.advance_to(t + dt);  g.state();       // kClosing until the jaws meet, then kClosed
//     g.opening_m(t_any);                     // the width at any tick ≥ the last command
//     g.command_open(t);                      // back to open_width_m at the same rate
//
// Motion: a command at tick t0 from width w0 towards w1 takes
//     T = round(|w1 − w0| / open_width_m · closing_ticks) ticks,  closing_ticks = closing_time_s
// so a full close takes exactly the closing time and every move runs at the same speed
// open_width_m / closing_time_s (to half a tick). w(t) = w0 + (w1 − w0)·(t − t0)/T for
// t0 ≤ t < t0 + T, and w1 from t0 + T on, when the state becomes kClosed (or kOpen). The target of
// a close is closed_on_width_m: 0 when nothing is between the jaws, the object's width when the
// jaws close on one (they stop there: kClosed with the jaws on the object). A command reverses
// a move in progress from where the jaws are; repeating the current command changes nothing.
// Time is integer ticks; the state depends only on the commands and their ticks.
#include <cstdint>
#include <string_view>

#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

struct GripperParams {
  /// Width between the jaws' inner faces when open, m (issue 5).
  double open_width_m = 0.09;
  /// Time from fully open to fully closed, s (issue 5); opening takes as long.
  double closing_time_s = 0.15;

  /// Throws core::Error("gripper", field, expected): 0 < open_width_m ≤ 0.5;
  /// 0 < closing_time_s ≤ 10 and at least one tick.
  void validate() const;
};

enum class GripperState : std::uint8_t { kOpen, kClosing, kClosed, kOpening };

/// "open", "closing", "closed", "opening".
std::string_view to_string(GripperState state);

class Gripper {
 public:
  /// Open at tick t0. Throws core::Error for bad params.
  explicit Gripper(const GripperParams& params = {}, core::Ticks t0 = 0);

  /// Start closing at t (≥ now()) from the current width towards closed_on_width_m
  /// (0 ≤ width < open_width_m; 0: the jaws meet each other). An object at least as wide as the
  /// current opening stops the jaws at once (kClosed at the current width). Throws
  /// core::Error("gripper", "closed_on_width_m" or "t", ...).
  void command_close(core::Ticks t, double closed_on_width_m = 0.0);
  /// Start opening at t (≥ now()) from the current width back to open_width_m.
  void command_open(core::Ticks t);

  /// Moves now() to t (≥ now(); throws core::Error("gripper", "t", ...) otherwise) and updates
  /// the state: a move that has ended by t has reached its target.
  void advance_to(core::Ticks t);

  /// The width at tick t, m. t may be any tick from the start of the current move on (also
  /// after now()); throws core::Error("gripper", "t", ...) for an earlier one.
  double opening_m(core::Ticks t) const;
  /// The state at tick t (same range as opening_m).
  GripperState state_at(core::Ticks t) const;
  /// The state and width at now().
  GripperState state() const { return state_; }
  double opening_m() const { return opening_m(now_); }
  core::Ticks now() const { return now_; }

  /// The tick at which the current move ends (reached, or will reach, its target).
  core::Ticks move_end() const { return t1_; }
  /// True when closed with an object between the jaws (a closed_on_width_m > 0).
  bool holding() const { return state_ == GripperState::kClosed && w1_ > 0.0; }

  const GripperParams& params() const { return params_; }

 private:
  void start_move(core::Ticks t, double target_m, GripperState moving, GripperState done);
  void check_not_before(core::Ticks t, core::Ticks earliest, const char* what) const;

  GripperParams params_;
  core::Ticks closing_ticks_ = 0;
  core::Ticks now_ = 0;
  GripperState state_ = GripperState::kOpen;
  // The current move: from w0_ at t0_ to w1_ at t1_; its states while moving and at the end.
  core::Ticks t0_ = 0, t1_ = 0;
  double w0_ = 0.0, w1_ = 0.0;
  GripperState moving_ = GripperState::kOpen, done_ = GripperState::kOpen;
};

}  // namespace trackgrasp::control
