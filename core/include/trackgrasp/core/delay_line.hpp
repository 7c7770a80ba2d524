#pragma once
// Named delays of the loop (DESIGN §2–3): the blocks that make a signal late, on integer ticks.
//
//   CycleDelay<T>     a fixed latency of N calls: call n returns the value pushed at call n − N
//                     (nothing for n < N). The vision model's PIPE latency (N = 15 cycles).
//   DelayLine<T>      values released at their own due tick, first in first out: a packet held
//                     on the serial line by a delay burst (its due = send tick + extra delay).
//   ZeroOrderHold<T>  the last sample, held between sample instants: the trajectory task's
//                     command between its 20 ms periods (what the loop's rows read at 1/60 s).
//
// All three are plain state: no clock of their own, the caller's ticks decide. CycleDelay
// allocates only in its constructor; DelayLine grows with the values in flight.
#include <cstddef>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "trackgrasp/core/error.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::core {

/// A latency of `latency` calls (≥ 0): push(v) at call n returns the value pushed at call
/// n − latency, or nullopt while n < latency (the pipe is filling).
template <typename T>
class CycleDelay {
 public:
  explicit CycleDelay(std::size_t latency) : ring_(latency + 1) {}
  std::optional<T> push(const T& v) {
    ring_[static_cast<std::size_t>(count_ % ring_.size())] = v;
    ++count_;
    if (count_ < ring_.size()) return std::nullopt;
    return ring_[static_cast<std::size_t>(count_ % ring_.size())];
  }
  std::size_t latency() const { return ring_.size() - 1; }

 private:
  std::vector<T> ring_;
  std::size_t count_ = 0;
};

/// Values that leave at their due tick, in the order they were pushed (a value due earlier
/// than one pushed before it waits for it: one line, first in first out).
template <typename T>
class DelayLine {
 public:
  void push(Ticks due, T value) { queue_.emplace_back(due, std::move(value)); }
  /// Calls out(due, value) for every value at the head whose due tick is ≤ t, and drops it.
  template <typename Out>
  void release_until(Ticks t, Out&& out) {
    while (!queue_.empty() && queue_.front().first <= t) {
      out(queue_.front().first, queue_.front().second);
      queue_.pop_front();
    }
  }
  std::size_t size() const { return queue_.size(); }

 private:
  std::deque<std::pair<Ticks, T>> queue_;
};

/// The last sample, held: sample(t, v) at instants t0, t0 + period, …; value() between them.
/// A sample off that grid throws core::Error("hold", "t", …) — a block stepped at the wrong
/// rate is a scheduling error.
template <typename T>
class ZeroOrderHold {
 public:
  ZeroOrderHold(Ticks first_tick, Ticks period, T initial)
      : next_(first_tick), period_(period), value_(std::move(initial)) {}
  /// True when t is the next sample instant (the caller then computes and samples a value).
  bool due(Ticks t) const { return t == next_; }
  Ticks next_sample_tick() const { return next_; }
  void sample(Ticks t, T v) {
    if (t != next_) throw Error("hold", "t", "the next sample instant of the hold");
    value_ = std::move(v);
    last_ = t;
    next_ += period_;
  }
  const T& value() const { return value_; }
  /// The instant of the sample held (nullopt before the first).
  std::optional<Ticks> sample_tick() const { return last_; }

 private:
  Ticks next_, period_;
  T value_;
  std::optional<Ticks> last_;
};

}  // namespace trackgrasp::core
