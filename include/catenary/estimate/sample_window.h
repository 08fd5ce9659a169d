// Timed samples as the estimators receive them: blocks of equally spaced values in event
// time (docs/interface.md), checked against the stream's rate limits, and kept over a
// sliding window bounded both in time and in samples.
#pragma once

#include <cmath>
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

// The sample rates a stream may arrive at. A block whose spacing dt lies outside
// [1 / max_hz, 1 / min_hz] is refused whole ("far from the channel's rate"), and so is a
// sample less than half of 1 / max_hz after the previous one (one-sample blocks have no dt;
// half an interval is the jitter the channel buffers tolerate). max_hz also bounds every
// window in samples: span * max_hz + 1, so a tiny dt cannot fill memory.
struct RateLimits {
  double min_hz = 0;  // 0: no lower limit (long dt accepted)
  double max_hz = 0;  // > 0
  std::optional<std::string> problem() const;
  // The most samples a window of span_s can hold at max_hz: floor(span_s * max_hz) + 1.
  std::size_t max_samples(double span_s) const;
  bool operator==(const RateLimits&) const = default;  // a reload compares them (service/window_inputs.h)
};

// Defaults per stream kind: the typical rates of docs/interface.md with a factor of 2 (or
// more) either side, so a site within the contract never meets them.
inline constexpr RateLimits kDeflectionRates{100, 2000};  // laser sensors, 200-1000 Hz
inline constexpr RateLimits kWinderRates{2, 200};         // speed, position: 10-50 Hz
inline constexpr RateLimits kPressureRates{2, 500};       // cylinder pressures: 10-100 Hz

// Why one sample (t_s, value) cannot follow a sample at last_t_s; nullopt when it can.
std::optional<std::string> check_sample(double t_s, double value, std::optional<double> last_t_s,
                                        const RateLimits* limits = nullptr);

// Calls accept(t_s, value) for each valid sample of a block t_i = t0_s + i dt_s; refuses the
// whole block when t0_s or dt_s is unusable (dt_s may be anything for a single value) or,
// with limits, when dt_s is outside them or a sample comes too soon after the previous one.
template <typename Accept>
PushResult push_block(double t0_s, double dt_s, std::span<const double> values,
                      std::optional<double> last_t_s, Accept&& accept,
                      const RateLimits* limits = nullptr);

// The samples of one stream over the last span_s seconds of event time (older ones drop out
// as new ones arrive), and never more than max_samples of them (the oldest drop out first):
// max_samples 0 means the limits' bound for the span, rate.max_samples(span_s).
class SampleWindow {
 public:
  explicit SampleWindow(double span_s, RateLimits rate = kDeflectionRates, std::size_t max_samples = 0);

  PushResult push(double t0_s, double dt_s, std::span<const double> values);
  PushResult push(double t_s, double value) { return push(t_s, 0.0, {&value, 1}); }

  const std::deque<TimedSample>& samples() const { return samples_; }
  std::optional<double> last_t_s() const;
  double span_s() const { return span_s_; }
  std::size_t max_samples() const { return max_samples_; }
  const RateLimits& rate() const { return rate_; }
  void clear() { samples_.clear(); }

 private:
  double span_s_;
  RateLimits rate_;
  std::size_t max_samples_;
  std::deque<TimedSample> samples_;
};

// ---- implementation of the template ----

std::optional<std::string> check_block(double t0_s, double dt_s, std::size_t count,
                                       const RateLimits* limits);

template <typename Accept>
PushResult push_block(double t0_s, double dt_s, std::span<const double> values,
                      std::optional<double> last_t_s, Accept&& accept, const RateLimits* limits) {
  PushResult result;
  if (auto bad = check_block(t0_s, dt_s, values.size(), limits)) {
    result.refused = values.size();
    result.reason = *bad;
    return result;
  }
  // The usual case inline (finite, later by at least min_spacing); the reason only on refusal.
  const double min_spacing = limits ? 0.5 / limits->max_hz : 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double t = t0_s + double(i) * dt_s;
    const bool usual = std::isfinite(values[i]) && (!last_t_s || (t > *last_t_s && t - *last_t_s >= min_spacing));
    if (!usual) {
      if (result.refused++ == 0) result.reason = check_sample(t, values[i], last_t_s, limits).value_or("");
      continue;
    }
    accept(t, values[i]);
    last_t_s = t;
    ++result.accepted;
  }
  return result;
}

}  // namespace catenary::estimate
