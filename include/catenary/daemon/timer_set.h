// The main loop's periodic deadlines, on one clock (seconds): each timer is due once per
// period. Pure: the time is an argument.
#pragma once

#include <cstddef>
#include <vector>

namespace catenary::daemon {

class TimerSet {
 public:
  // A timer of period_s, first due at first_due_s; returns its id.
  std::size_t add(double period_s, double first_due_s) {
    timers_.push_back({period_s, first_due_s});
    return timers_.size() - 1;
  }
  // True when timer `id` is due at now_s; it is then next due one period after now_s (a late
  // call does not make it fire twice).
  bool take(std::size_t id, double now_s) {
    Timer& t = timers_[id];
    if (now_s < t.due_s) return false;
    t.due_s = now_s + t.period_s;
    return true;
  }
  // When timer `id` is next due.
  double due_s(std::size_t id) const { return timers_[id].due_s; }
  // Moves timer `id`'s next deadline to one period after now_s.
  void restart(std::size_t id, double now_s) { timers_[id].due_s = now_s + timers_[id].period_s; }

 private:
  struct Timer {
    double period_s;
    double due_s;
  };
  std::vector<Timer> timers_;
};

}  // namespace catenary::daemon
