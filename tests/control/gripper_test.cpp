// The parallel-jaw gripper (control/gripper.hpp): linear closing in the closing time, the same
// rate back open, stopping on an object, reversals, and the states at the exact ticks.
#include "trackgrasp/control/gripper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

using core::Ticks;

constexpr Ticks kT0 = 12'345;                       // not on any grid
const Ticks kClose = core::seconds_to_ticks(0.15);  // 900,000 ticks
constexpr double kWidthTol = 1e-15;                 // m: rounding of w0 + Δw·ratio
constexpr double kRateMps = 0.09 / 0.15;            // 0.6 m/s both ways

std::string field_of(const auto& f) {
  try {
    f();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.source(), "gripper");
    return e.field();
  }
  return "(no error)";
}

TEST(Gripper, StartsOpenAtTheDefaultWidth) {
  Gripper g({}, kT0);
  EXPECT_EQ(g.state(), GripperState::kOpen);
  EXPECT_EQ(g.opening_m(), 0.09);
  EXPECT_EQ(to_string(g.state()), "open");
  EXPECT_FALSE(g.holding());
}

TEST(Gripper, ClosesLinearlyInTheClosingTimeAndIsClosedExactlyThen) {
  Gripper g({}, kT0);
  g.command_close(kT0);
  EXPECT_EQ(g.state(), GripperState::kClosing);
  EXPECT_EQ(g.move_end(), kT0 + kClose);
  for (Ticks dt = 0; dt < kClose; dt += kClose / 10)
    EXPECT_NEAR(g.opening_m(kT0 + dt), 0.09 - kRateMps * core::ticks_to_seconds(dt), kWidthTol)
        << "dt " << dt;
  EXPECT_EQ(g.state_at(kT0 + kClose - 1), GripperState::kClosing);
  EXPECT_GT(g.opening_m(kT0 + kClose - 1), 0.0);
  EXPECT_EQ(g.state_at(kT0 + kClose), GripperState::kClosed);
  EXPECT_EQ(g.opening_m(kT0 + kClose), 0.0);
  g.advance_to(kT0 + kClose - 1);
  EXPECT_EQ(g.state(), GripperState::kClosing);
  g.advance_to(kT0 + kClose);
  EXPECT_EQ(g.state(), GripperState::kClosed);
  EXPECT_EQ(to_string(g.state()), "closed");
  EXPECT_FALSE(g.holding());  // nothing between the jaws
}

TEST(Gripper, OpensBackAtTheSameRate) {
  Gripper g({}, kT0);
  g.command_close(kT0);
  const Ticks t1 = kT0 + kClose + 5000;
  g.command_open(t1);
  EXPECT_EQ(g.state(), GripperState::kOpening);
  EXPECT_EQ(to_string(g.state()), "opening");
  EXPECT_EQ(g.move_end(), t1 + kClose);
  EXPECT_NEAR(g.opening_m(t1 + kClose / 3), kRateMps * core::ticks_to_seconds(kClose / 3),
              kWidthTol);
  g.advance_to(t1 + kClose);
  EXPECT_EQ(g.state(), GripperState::kOpen);
  EXPECT_EQ(g.opening_m(), 0.09);
}

TEST(Gripper, ClosingOnAnObjectStopsAtItsWidthAndHoldsIt) {
  // The 0.05 m train: the jaws travel 0.04 m at 0.6 m/s, 66.67 ms, to the nearest tick.
  Gripper g({}, kT0);
  g.command_close(kT0, 0.05);
  const Ticks expect_end = kT0 + std::llround(0.04 / 0.09 * double(kClose));
  EXPECT_EQ(g.move_end(), expect_end);
  EXPECT_EQ(g.state_at(expect_end - 1), GripperState::kClosing);
  g.advance_to(expect_end);
  EXPECT_EQ(g.state(), GripperState::kClosed);
  EXPECT_EQ(g.opening_m(), 0.05);
  EXPECT_EQ(g.opening_m(expect_end + core::kTicksPerSecond), 0.05);  // stays on the object
  EXPECT_TRUE(g.holding());
  // Releasing takes as long as the closing did.
  g.command_open(expect_end + 600);
  EXPECT_EQ(g.move_end(), expect_end + 600 + (expect_end - kT0));
}

TEST(Gripper, ReversalStartsFromWhereTheJawsAre) {
  Gripper g({}, kT0);
  g.command_close(kT0);
  const Ticks mid = kT0 + kClose / 2;
  const double w_mid = g.opening_m(mid);
  g.command_open(mid);
  EXPECT_EQ(g.state(), GripperState::kOpening);
  EXPECT_EQ(g.opening_m(mid), w_mid);  // continuous at the reversal
  EXPECT_EQ(g.move_end(), mid + kClose / 2);
  const Ticks quarter = mid + kClose / 4;
  g.command_close(quarter);
  EXPECT_NEAR(g.opening_m(quarter), 0.09 * 0.75, 1e-12);
  EXPECT_EQ(g.move_end(), quarter + 3 * kClose / 4);
}

TEST(Gripper, RepeatingACommandChangesNothing) {
  Gripper g({}, kT0);
  g.command_open(kT0 + 10);  // already open
  EXPECT_EQ(g.state(), GripperState::kOpen);
  EXPECT_EQ(g.move_end(), kT0);
  g.command_close(kT0 + 100);
  g.command_close(kT0 + 5000);
  EXPECT_EQ(g.move_end(), kT0 + 100 + kClose);
  // An object as wide as the opening: the jaws are already on it.
  Gripper h({}, kT0);
  h.command_close(kT0, 0.05);
  h.advance_to(kT0 + kClose);
  h.command_open(kT0 + kClose);
  const Ticks t = kT0 + kClose + kClose / 10;  // opened to 0.059 m
  h.command_close(t, 0.07);
  EXPECT_EQ(h.state(), GripperState::kClosed);
  EXPECT_NEAR(h.opening_m(), 0.05 + 0.009, 1e-12);
}

TEST(Gripper, OtherWidthsAndTimesScaleTheMotion) {
  Gripper g({0.12, 0.3}, 0);
  g.command_close(0);
  EXPECT_EQ(g.move_end(), core::seconds_to_ticks(0.3));
  EXPECT_NEAR(g.opening_m(core::seconds_to_ticks(0.1)), 0.08, 1e-15);
}

TEST(Gripper, BadParamsAndCommandsNameTheField) {
  EXPECT_EQ(field_of([] { Gripper g({0.0, 0.15}); }), "open_width_m");
  EXPECT_EQ(field_of([] { Gripper g({NAN, 0.15}); }), "open_width_m");
  EXPECT_EQ(field_of([] { Gripper g({0.09, 0.0}); }), "closing_time_s");
  EXPECT_EQ(field_of([] { Gripper g({0.09, 1e-9}); }), "closing_time_s");  // under one tick
  Gripper g({}, kT0);
  EXPECT_EQ(field_of([&] { g.command_close(kT0, 0.09); }), "closed_on_width_m");
  EXPECT_EQ(field_of([&] { g.command_close(kT0, -0.01); }), "closed_on_width_m");
  g.advance_to(kT0 + 100);
  EXPECT_EQ(field_of([&] { g.advance_to(kT0); }), "t");
  EXPECT_EQ(field_of([&] { g.command_close(kT0); }), "t");
  EXPECT_EQ(field_of([&] { (void)g.opening_m(kT0 - 1); }), "t");
}

}  // namespace
}  // namespace trackgrasp::control
