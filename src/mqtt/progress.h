// The network thread's progress, as the daemon's watchdog sees it (internal to catenary_mqtt).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

namespace catenary::mqtt::detail {

// A count bumped after every iteration of the network thread. While the thread is inside a
// library call that has a bound (libmosquitto's own name lookup before a TLS connect, which it
// does on the calling thread), the count also moves with the clock, one step per kStep, until
// the bound has passed: the watchdog sees a live thread during a call that is allowed to take
// that long, and a hung one after it. The value never goes back. Thread-safe; the time comes
// in as an argument.
class Progress {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr Clock::duration kStep = std::chrono::milliseconds(100);

  explicit Progress(Clock::time_point now) : last_(now) {}

  void bump(Clock::time_point now);
  // The calling thread enters a call that returns within `bound` unless something is hung.
  void enter_bounded_call(Clock::time_point now, Clock::duration bound);
  // ... and is back: the steps counted during the call are kept.
  void leave_bounded_call(Clock::time_point now);

  std::uint64_t value(Clock::time_point now) const;
  // The time of the last step.
  Clock::time_point last(Clock::time_point now) const;

 private:
  // Steps counted by the clock inside the current call at `now`.
  std::uint64_t call_steps(Clock::time_point now) const;

  mutable std::mutex mu_;
  std::uint64_t count_ = 0;
  Clock::time_point last_;
  std::optional<Clock::time_point> call_start_;
  Clock::duration call_bound_{};
  mutable Clock::time_point seen_{};  // the latest time a reader asked at
};

}  // namespace catenary::mqtt::detail
