// Timed samples as the estimators receive them: blocks of equally spaced values in event
// time (docs/interface.md), checked, and kept over a sliding window of time.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>

namespace catenary::estimate {

// What became of a block of samples. Refused samples are counted, never thrown: a NaN
// (a missing sample, `null` in the payload) or a time that does not increase is dropped.
struct PushResult {
  std::size_t accepted = 0;
  std::size_t refused = 0;
  std::string reason;  // why the first refused sample was refused; empty when none was
  bool ok() const { return refused == 0; }
  void merge(const PushResult& other);
};

struct TimedSample {
  double t_s = 0;    // event time, s
  double value = 0;  // in the unit of the stream (mm, MPa, m/s, m)
};

// Why one sample (t_s, value) cannot follow a sample at last_t_s; nullopt when it can.
std::optional<std::string> check_sample(double t_s, double value, std::optional<double> last_t_s);

// Calls accept(t_s, value) for each valid sample of a block t_i = t0_s + i dt_s; refuses the
// whole block when t0_s or dt_s is unusable (dt_s may be anything for a single value).
template <typename Accept>
PushResult push_block(double t0_s, double dt_s, std::span<const double> values,
                      std::optional<double> last_t_s, Accept&& accept);

// The samples of one stream over the last span_s seconds of event time (older ones drop out
// as new ones arrive).
class SampleWindow {
 public:
  explicit SampleWindow(double span_s) : span_s_(span_s) {}

  PushResult push(double t0_s, double dt_s, std::span<const double> values);
  PushResult push(double t_s, double value) { return push(t_s, 0.0, {&value, 1}); }

  const std::deque<TimedSample>& samples() const { return samples_; }
  std::optional<double> last_t_s() const;
  double span_s() const { return span_s_; }
  void clear() { samples_.clear(); }

 private:
  double span_s_;
  std::deque<TimedSample> samples_;
};

// ---- implementation of the template ----

std::optional<std::string> check_block(double t0_s, double dt_s, std::size_t count);

template <typename Accept>
PushResult push_block(double t0_s, double dt_s, std::span<const double> values,
                      std::optional<double> last_t_s, Accept&& accept) {
  PushResult result;
  if (auto bad = check_block(t0_s, dt_s, values.size())) {
    result.refused = values.size();
    result.reason = *bad;
    return result;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double t = t0_s + double(i) * dt_s;
    if (auto bad = check_sample(t, values[i], last_t_s)) {
      if (result.refused++ == 0) result.reason = *bad;
      continue;
    }
    accept(t, values[i]);
    last_t_s = t;
    ++result.accepted;
  }
  return result;
}

}  // namespace catenary::estimate
