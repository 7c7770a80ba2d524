// The loop's named delays (core/delay_line.hpp): each test pins the sample times.
#include "trackgrasp/core/delay_line.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace trackgrasp::core {
namespace {

TEST(CycleDelay, CallNReturnsThePushOfCallNMinusTheLatency) {
  CycleDelay<int> pipe(15);  // the PIPE's 15 cycles
  EXPECT_EQ(pipe.latency(), 15u);
  for (int n = 0; n < 100; ++n) {
    const std::optional<int> out = pipe.push(n);
    if (n < 15)
      EXPECT_FALSE(out) << "call " << n << " is still in the pipe";
    else
      EXPECT_EQ(out, n - 15) << "call " << n;
  }
}

TEST(CycleDelay, ZeroLatencyPassesTheValueThrough) {
  CycleDelay<int> none(0);
  EXPECT_EQ(none.push(7), 7);
  EXPECT_EQ(none.push(8), 8);
}

TEST(DelayLine, ReleasesAtTheDueTickInPushOrder) {
  DelayLine<char> line;
  line.push(100, 'a');
  line.push(300, 'b');
  line.push(200, 'c');  // due earlier than 'b', pushed after it: waits for it (one FIFO line)
  std::vector<std::pair<Ticks, char>> out;
  const auto take = [&](Ticks due, char v) { out.emplace_back(due, v); };
  line.release_until(99, take);
  EXPECT_TRUE(out.empty());
  line.release_until(100, take);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], std::make_pair(Ticks{100}, 'a'));
  line.release_until(250, take);
  EXPECT_EQ(out.size(), 1u) << "'c' is due, but behind 'b'";
  EXPECT_EQ(line.size(), 2u);
  line.release_until(300, take);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1], std::make_pair(Ticks{300}, 'b'));
  EXPECT_EQ(out[2], std::make_pair(Ticks{200}, 'c'));
  EXPECT_EQ(line.size(), 0u);
}

TEST(ZeroOrderHold, HoldsEachSampleUntilTheNextInstantOfItsGrid) {
  const Ticks period = 120'000;  // the trajectory task's 20 ms
  ZeroOrderHold<int> hold(0, period, -1);
  EXPECT_EQ(hold.value(), -1);
  EXPECT_FALSE(hold.sample_tick());
  int k = 0;
  // Read at the vision rate (1/60 s): the value is the sample of the last period at or before.
  for (Ticks t = 0; t <= kTicksPerSecond; t += kTicksPerCycle) {
    while (hold.next_sample_tick() <= t) {
      EXPECT_TRUE(hold.due(hold.next_sample_tick()));
      hold.sample(hold.next_sample_tick(), k++);
    }
    EXPECT_EQ(*hold.sample_tick(), (t / period) * period) << "t " << t;
    EXPECT_EQ(hold.value(), static_cast<int>(t / period));
  }
  EXPECT_FALSE(hold.due(hold.next_sample_tick() - 1));
  EXPECT_THROW(hold.sample(hold.next_sample_tick() + 1, 0), Error);
}

}  // namespace
}  // namespace trackgrasp::core
