#include "catenary/ingest/health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>

namespace catenary::ingest {

namespace {

// Numbers in messages: three significant digits, whole numbers from 100 up.
std::string num(double v) { return std::fabs(v) >= 100 ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v); }

std::string plural(uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

HealthOptions HealthOptions::defaults() {
  HealthOptions h;
  auto set_range = [&](ChannelKind k, double lo, double hi, bool stuck) {
    KindHealthOptions& o = h.of(k);
    o.min_value = lo;
    o.max_value = hi;
    o.stuck_check = stuck;
  };
  set_range(ChannelKind::kSheaveDeflection, -50, 50, true);
  set_range(ChannelKind::kDrumDeflection, -50, 50, true);
  set_range(ChannelKind::kEqualizerPressure, 0, 40, true);
  set_range(ChannelKind::kWinderSpeed, -25, 25, false);
  set_range(ChannelKind::kWinderPosition, -50, 5000, false);
  set_range(ChannelKind::kWinderPayload, 0, 100000, false);
  set_range(ChannelKind::kCatenaryTransverse, -1000, 1000, true);
  h.of(ChannelKind::kWinderPayload).stale_check = false;  // once per trip
  return h;
}

bool HealthOptions::valid(std::string* error) const {
  for (size_t i = 0; i < kChannelKindCount; ++i) {
    const KindHealthOptions& o = kinds[i];
    const char* bad = nullptr;
    if (!(o.stale_factor > 0)) bad = "stale_factor: expected > 0";
    else if (!(o.min_stale_s >= 0)) bad = "min_stale_s: expected >= 0";
    else if (!(o.gap_window_s > 0)) bad = "gap_window_s: expected > 0";
    else if (!(o.max_missing_share >= 0 && o.max_missing_share <= 1)) bad = "max_missing_share: expected in [0, 1]";
    else if (!(o.stuck_window_s > 0)) bad = "stuck_window_s: expected > 0";
    else if (!(o.stuck_tolerance >= 0)) bad = "stuck_tolerance: expected >= 0";
    else if (!(o.min_value < o.max_value)) bad = "min_value: expected < max_value";
    else if (!(o.range_window_s > 0)) bad = "range_window_s: expected > 0";
    if (bad) {
      if (error) *error = "kind " + std::to_string(i) + ": " + bad;
      return false;
    }
  }
  return true;
}

bool ChannelHealth::has(HealthProblemKind kind) const {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const HealthProblem& p) { return p.kind == kind; });
}

ChannelHealth evaluate_health(const ChannelBuffer& buffer, ChannelId channel,
                              const KindHealthOptions& o, double t_s) {
  ChannelHealth h;
  h.channel = channel;
  h.name = channel_name(channel);
  const char* unit = unit_of(channel.kind);
  auto problem = [&](HealthProblemKind kind, std::string message, double value, double limit,
                     const char* problem_unit) {
    h.problems.push_back({kind, h.name + ": " + std::move(message), value, limit, problem_unit});
  };

  if (!buffer.ever_received()) {
    problem(HealthProblemKind::kNeverReceived, "never received", 0, 0, "s");
    h.valid = false;
    return h;
  }
  const double last = *buffer.latest_time_s();
  const auto& samples = buffer.samples();

  if (o.stale_check) {
    const std::optional<double> usual = buffer.usual_interval_s();
    const double threshold = std::max(o.stale_factor * usual.value_or(0), o.min_stale_s);
    const double age = t_s - last;
    if (age > threshold) {
      problem(HealthProblemKind::kStale,
              "no samples for " + num(age) + " s (" +
                  (usual ? "usual interval " + num(*usual) + " s" : std::string("usual interval not yet known")) + ")",
              age, threshold, "s");
    }
  }

  {  // gapped
    const double w0 = last - o.gap_window_s;
    uint64_t lost = 0, seq_jumps = 0, time_gaps = 0;
    const size_t first = buffer.lower_bound(w0);
    const uint64_t stored = samples.size() - first, nulls = buffer.summary(first, samples.size()).nulls;
    // The events are in time order (a block's start, and blocks start later and later).
    const auto& gaps = buffer.gap_events();
    const auto from = std::lower_bound(gaps.begin(), gaps.end(), w0,
                                       [](const GapEvent& g, double t) { return g.t_s < t; });
    for (auto it = from; it != gaps.end(); ++it) {
      const GapEvent& g = *it;
      lost += g.lost_samples;
      seq_jumps += g.seq_jump ? 1 : 0;
      time_gaps += g.time_gap ? 1 : 0;
    }
    const uint64_t expected = stored + lost;
    const double share = expected > 0 ? static_cast<double>(nulls + lost) / static_cast<double>(expected) : 0;
    if (share > o.max_missing_share) {
      problem(HealthProblemKind::kGapped,
              num(100 * share) + " % of samples missing over the last " + num(o.gap_window_s) + " s (" +
                  plural(seq_jumps, "seq jump", "seq jumps") + ", " +
                  plural(time_gaps, "time gap", "time gaps") + ", " +
                  plural(nulls, "null sample", "null samples") + ")",
              100 * share, 100 * o.max_missing_share, "%");
    }
  }

  if (o.stuck_check && !samples.empty()) {
    const double w0 = last - o.stuck_window_s;
    // The stored samples must reach back to the window's start (within half an interval),
    // so that a stream younger than the window is not judged.
    const double half_dt = 0.5 * buffer.sample_interval_s().value_or(0);
    if (samples.front().t_s <= w0 + half_dt) {
      const WindowSummary w = buffer.summary(buffer.lower_bound(w0), samples.size());
      const size_t present = w.present;
      const double lo = w.lo, hi = w.hi;
      if (present >= o.stuck_min_samples && hi - lo <= o.stuck_tolerance) {
        problem(HealthProblemKind::kStuck,
                "value stuck at " + num(lo) + " " + unit + " for " + num(o.stuck_window_s) + " s",
                o.stuck_window_s, o.stuck_window_s, "s");
      }
    }
  }

  {  // out of range: the value farthest outside the range in the window
    const double w0 = last - o.range_window_s;
    double worst = 0, excess = 0;
    const size_t first = buffer.lower_bound(w0);
    // The window's extremes say whether any value lies outside; only then is it searched.
    const WindowSummary w = buffer.summary(first, samples.size());
    const bool outside = w.present > 0 && (w.hi > o.max_value || w.lo < o.min_value);
    for (size_t i = outside ? first : samples.size(); i < samples.size(); ++i) {
      if (!samples[i].value) continue;
      const double v = *samples[i].value;
      const double e = v > o.max_value ? v - o.max_value : v < o.min_value ? o.min_value - v : 0;
      if (e > excess) {
        excess = e;
        worst = v;
      }
    }
    if (excess > 0) {
      problem(HealthProblemKind::kOutOfRange,
              num(worst) + " " + unit + " outside [" + num(o.min_value) + ", " + num(o.max_value) + "] " + unit,
              worst, worst > o.max_value ? o.max_value : o.min_value, unit);
    }
  }

  h.valid = h.problems.empty();
  return h;
}

}  // namespace catenary::ingest
