#include "catenary/estimate/trip_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace catenary::estimate {

namespace {

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

// Least-squares line v = mean_v + slope (t - mean_t) through points.
struct Line {
  bool valid = false;
  double mean_t = 0, mean_v = 0, slope = 0;
  std::size_t n = 0;
  double t_at(double v) const { return mean_t + (v - mean_v) / slope; }
};

Line fit_line(const std::vector<double>& t, const std::vector<double>& v, std::size_t from, std::size_t to,
              double v_low, double v_high) {
  Line l;
  double n = 0, st = 0, sv = 0;
  for (std::size_t i = from; i < to; ++i)
    if (v[i] >= v_low && v[i] <= v_high) n += 1, st += t[i], sv += v[i];
  if (n < 3) return l;
  l.mean_t = st / n, l.mean_v = sv / n;
  double stt = 0, stv = 0;
  for (std::size_t i = from; i < to; ++i) {
    if (!(v[i] >= v_low && v[i] <= v_high)) continue;
    stt += (t[i] - l.mean_t) * (t[i] - l.mean_t), stv += (t[i] - l.mean_t) * (v[i] - l.mean_v);
  }
  if (!(stt > 0)) return l;
  l.slope = stv / stt, l.n = std::size_t(n), l.valid = true;
  return l;
}

double median_of(std::vector<double> v) {
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

const char* to_string(TripPhase p) {
  switch (p) {
    case TripPhase::kUnknown: return "unknown";
    case TripPhase::kStopped: return "stopped";
    case TripPhase::kAccelerating: return "accelerating";
    case TripPhase::kCruising: return "cruising";
    case TripPhase::kDecelerating: return "decelerating";
  }
  return "?";
}

const char* to_string(TripSource s) {
  switch (s) {
    case TripSource::kSpeed: return "speed";
    case TripSource::kPosition: return "position";
    case TripSource::kSpectrum: return "spectrum";
  }
  return "?";
}

const char* direction_name(const std::optional<model::TripDirection>& d) {
  if (!d) return nullptr;
  return *d == model::TripDirection::kDescending ? "down" : "up";
}

std::optional<std::string> TripDetectorOptions::problem() const {
  if (!(stopped_below_m_per_s > 0 && moving_above_m_per_s >= stopped_below_m_per_s))
    return "need 0 < stopped_below_m_per_s <= moving_above_m_per_s";
  if (!(stop_hold_s >= 0)) return "stop_hold_s must be >= 0";
  if (!(bin_s > 0)) return "bin_s must be > 0";
  if (max_bins < 16) return "max_bins must be >= 16";
  if (!(cruise_band > 0 && cruise_band < 0.5)) return "cruise_band must be in (0, 0.5)";
  if (!(noise_floor_m_per_s >= 0)) return "noise_floor_m_per_s must be >= 0";
  if (!(min_cruise_s >= 0)) return "min_cruise_s must be >= 0";
  if (!(ramp_low > 0 && ramp_high > ramp_low && ramp_high < 1)) return "need 0 < ramp_low < ramp_high < 1";
  if (!(phase_window_s > 0)) return "phase_window_s must be > 0";
  if (!(accel_leave_m_per_s2 >= 0 && accel_enter_m_per_s2 >= accel_leave_m_per_s2))
    return "need 0 <= accel_leave_m_per_s2 <= accel_enter_m_per_s2";
  if (!(max_gap_s > 0 && max_bridge_s >= max_gap_s)) return "need 0 < max_gap_s <= max_bridge_s";
  if (!(position_diff_s > 0)) return "position_diff_s must be > 0";
  if (!(stale_after_s > 0)) return "stale_after_s must be > 0";
  if (auto bad = rate.problem()) return "rate: " + *bad;
  if (max_completed < 1) return "max_completed must be >= 1";
  return std::nullopt;
}

TripDetector::TripDetector(TripDetectorOptions options) : options_(options) {}

PushResult TripDetector::push_speed(double t0, double dt, std::span<const double> c) {
  return push_block(t0, dt, c, last_speed_t_s_, [this](double t, double v) {
    last_speed_t_s_ = t;
    feed(t, v, TripSource::kSpeed, true);
  }, &options_.rate);
}

PushResult TripDetector::push_position(double t0, double dt, std::span<const double> s) {
  return push_block(t0, dt, s, last_position_t_s_, [this](double t, double v) {
    last_position_t_s_ = t;
    positions_.push_back({t, v});
    const double keep_s = options_.position_diff_s + options_.stop_hold_s + 2 * options_.max_gap_s;
    while (positions_.size() > 2 && positions_[1].first <= t - keep_s) positions_.pop_front();
    if (open_ && open_->start_position_pending && t >= open_->start_t_s) {
      open_->start_position_m = position_at(open_->start_t_s);
      open_->start_position_pending = false;
    }
    const bool speed_present = last_speed_t_s_ && t - *last_speed_t_s_ <= options_.max_gap_s;
    if (speed_present) return;
    // Speed by the difference over position_diff_s (at least half of it; none across a gap).
    auto old = positions_.rbegin();
    while (old + 1 != positions_.rend() && old->first > t - options_.position_diff_s) ++old;
    const double span = t - old->first;
    if (span < 0.5 * options_.position_diff_s || span > options_.position_diff_s + options_.max_gap_s) return;
    feed(0.5 * (t + old->first), (v - old->second) / span, TripSource::kPosition, true);
  }, &options_.rate);
}

// The position at t_s, linear between the samples around it, or the nearest sample within
// max_gap_s when t_s is outside them; nullopt otherwise.
std::optional<double> TripDetector::position_at(double t) const {
  if (positions_.empty()) return std::nullopt;
  if (t <= positions_.front().first) {
    if (positions_.front().first - t > options_.max_gap_s) return std::nullopt;
    return positions_.front().second;
  }
  if (t >= positions_.back().first) {
    if (t - positions_.back().first > options_.max_gap_s) return std::nullopt;
    return positions_.back().second;
  }
  auto b = std::lower_bound(positions_.begin(), positions_.end(), t,
                            [](const std::pair<double, double>& p, double x) { return p.first < x; });
  const auto a = b - 1;
  if (b->first - a->first > options_.max_gap_s) return std::nullopt;
  return a->second + (b->second - a->second) * (t - a->first) / (b->first - a->first);
}

PushResult TripDetector::push_estimated_speed(double t, double c, bool is_signed) {
  return push_block(t, 0.0, std::span(&c, 1), last_estimate_t_s_, [&](double ts, double v) {
    last_estimate_t_s_ = ts;
    const auto recent = [&](const std::optional<double>& last) { return last && ts - *last <= options_.max_gap_s; };
    if (recent(last_speed_t_s_) || recent(last_position_t_s_)) return;  // a measured stream wins
    feed(ts, v, TripSource::kSpectrum, is_signed);
  }, &options_.rate);
}

void TripDetector::start_trip(double t, TripSource source, bool is_signed, double start_t) {
  Open o;
  o.start_t_s = start_t;
  o.source = source;
  o.direction_known = is_signed;
  o.bin_s = options_.bin_s;
  if (last_position_t_s_ && *last_position_t_s_ >= start_t)
    o.start_position_m = position_at(start_t);
  else if (last_position_t_s_ && start_t - *last_position_t_s_ <= options_.max_gap_s)
    o.start_position_pending = true;  // the next position sample brackets it
  if (start_t == t) o.notes.push_back("began before any sample at rest (no rest seen within max_gap_s)");
  open_ = std::move(o);
}

void TripDetector::feed(double t, double c, TripSource source, bool is_signed) {
  if (last_fed_t_s_ && !(t > *last_fed_t_s_)) return;  // covered by another stream already
  const double speed = std::abs(c);
  const double gap = last_fed_t_s_ ? t - *last_fed_t_s_ : 0.0;
  if (open_ && gap > options_.max_bridge_s) {
    open_->notes.push_back("the stream stopped for " + seconds(gap) + ": the trip was cut at its last sample");
    end_trip(*last_fed_t_s_);
    last_rest_t_s_.reset();  // what happened in the silence is unknown
  }
  if (open_ && is_signed && open_->direction_known && speed > options_.moving_above_m_per_s &&
      open_->signed_distance_m != 0 && (c > 0) != (open_->signed_distance_m > 0)) {
    open_->notes.push_back("the speed reversed without a stop");
    end_trip(*last_fed_t_s_);
    last_rest_t_s_ = *last_fed_t_s_;
  }
  if (open_) {
    Open& o = *open_;
    if (source != o.source && !o.mixed) {
      o.mixed = true;
      o.notes.push_back(std::string("continued from the ") + to_string(source) + " stream");
    }
    o.longest_gap_s = std::max(o.longest_gap_s, gap);
    o.distance_m += 0.5 * (last_fed_speed_ + speed) * gap;  // trapezoid, bridging any gap
    o.signed_distance_m += 0.5 * (last_fed_c_ + c) * gap;
    auto index = std::size_t(std::max(0.0, std::floor((t - o.start_t_s) / o.bin_s)));
    while (index >= options_.max_bins) {  // halve the resolution: merge bins pairwise
      std::vector<Bin> merged((o.bins.size() + 1) / 2);
      for (std::size_t i = 0; i < o.bins.size(); ++i) {
        merged[i / 2].t_sum += o.bins[i].t_sum, merged[i / 2].speed_sum += o.bins[i].speed_sum;
        merged[i / 2].n += o.bins[i].n;
      }
      o.bins = std::move(merged);
      o.bin_s *= 2;
      index = std::size_t(std::max(0.0, std::floor((t - o.start_t_s) / o.bin_s)));
    }
    if (index >= o.bins.size()) o.bins.resize(index + 1);
    Bin& b = o.bins[index];
    b.t_sum += t, b.speed_sum += speed, ++b.n;
    o.peak_speed = std::max(o.peak_speed, b.speed());
    if (speed < options_.stopped_below_m_per_s) {
      if (!o.rest_since_s) o.rest_since_s = t;
      if (t - *o.rest_since_s >= options_.stop_hold_s) {
        const double end = *o.rest_since_s;
        end_trip(end);
        last_rest_t_s_ = t;
      }
    } else {
      o.rest_since_s.reset();
    }
  } else if (speed > options_.moving_above_m_per_s) {
    const bool rest_seen = last_rest_t_s_ && t - *last_rest_t_s_ <= options_.max_gap_s;
    const double start = rest_seen ? *last_rest_t_s_ : t;
    start_trip(t, source, is_signed, start);
    Open& o = *open_;
    if (rest_seen && last_fed_t_s_ && *last_fed_t_s_ == start) {
      o.distance_m = 0.5 * (last_fed_speed_ + speed) * gap;
      o.signed_distance_m = 0.5 * (last_fed_c_ + c) * gap;
    }
    o.bins.resize(std::size_t(std::max(0.0, std::floor((t - o.start_t_s) / o.bin_s))) + 1);
    Bin& b = o.bins.back();
    b.t_sum += t, b.speed_sum += speed, ++b.n;
    o.peak_speed = speed;
  } else if (speed <= options_.stopped_below_m_per_s) {
    last_rest_t_s_ = t;
  }
  last_fed_t_s_ = t, last_fed_speed_ = speed, last_fed_c_ = c;
  update_phase(t, speed);
}

void TripDetector::update_phase(double t, double speed) {
  recent_.push_back({t, speed});
  while (recent_.size() > 2 && recent_.front().first < t - options_.phase_window_s) recent_.pop_front();
  if (!open_ || speed < options_.stopped_below_m_per_s) {
    phase_ = TripPhase::kStopped;
    return;
  }
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (const auto& [ti, vi] : recent_) {
    if (ti < t - options_.phase_window_s) continue;
    const double x = ti - t;
    n += 1, st += x, sv += vi, stt += x * x, stv += x * vi;
  }
  const double det = n * stt - st * st;
  const double g = n >= 2 && det > 0 ? (n * stv - st * sv) / det : options_.accel_enter_m_per_s2 * 2;
  const TripPhase was = phase_;
  if (g > options_.accel_enter_m_per_s2 || (was == TripPhase::kAccelerating && g > options_.accel_leave_m_per_s2))
    phase_ = TripPhase::kAccelerating;
  else if (g < -options_.accel_enter_m_per_s2 || (was == TripPhase::kDecelerating && g < -options_.accel_leave_m_per_s2))
    phase_ = TripPhase::kDecelerating;
  else
    phase_ = TripPhase::kCruising;
}

void TripDetector::end_trip(double end_t) {
  if (!open_) return;
  completed_.push_back(analyse(*open_, end_t));
  while (completed_.size() > options_.max_completed) completed_.pop_front();
  open_.reset();
  phase_ = TripPhase::kStopped;
}

Trip TripDetector::analyse(const Open& o, double end_t) const {
  Trip trip;
  trip.start_t_s = o.start_t_s;
  trip.end_t_s = end_t;
  trip.source = o.source;
  trip.distance_m = o.distance_m;
  if (o.direction_known && o.signed_distance_m != 0)
    trip.direction = o.signed_distance_m > 0 ? model::TripDirection::kDescending : model::TripDirection::kAscending;
  std::vector<double> t, v;
  for (const Bin& b : o.bins)
    if (b.n > 0 && b.t() <= end_t) t.push_back(b.t()), v.push_back(b.speed());
  std::vector<std::string> notes = o.notes;
  if (o.longest_gap_s > options_.max_gap_s)
    notes.push_back("gaps in the stream were bridged (longest " + seconds(o.longest_gap_s) + ")");
  if (o.source == TripSource::kSpectrum)
    notes.push_back("no speed or position stream: from the groove spectrum and the cylinder pressures");
  if (t.empty()) t.push_back(o.start_t_s), v.push_back(0.0);
  const std::size_t peak = std::size_t(std::max_element(v.begin(), v.end()) - v.begin());
  trip.peak_speed_m_per_s = v[peak];
  // The cruise: the longest run of bins within the band of a level, the level being the
  // run's median (two passes, starting from the peak).
  const auto band = [&](double level) { return options_.cruise_band * level + options_.noise_floor_m_per_s; };
  double level = v[peak];
  std::size_t run_first = peak, run_last = peak;
  for (int pass = 0; pass < 3; ++pass) {
    std::size_t best_first = peak, best_last = peak, first = 0;
    bool in_run = false;
    double best_len = -1;
    for (std::size_t i = 0; i <= v.size(); ++i) {
      const bool inside = i < v.size() && std::abs(v[i] - level) <= band(level);
      if (inside && !in_run) first = i, in_run = true;
      if (!inside && in_run) {
        in_run = false;
        if (t[i - 1] - t[first] > best_len) best_len = t[i - 1] - t[first], best_first = first, best_last = i - 1;
      }
    }
    run_first = best_first, run_last = best_last;
    level = median_of(std::vector<double>(v.begin() + std::ptrdiff_t(run_first), v.begin() + std::ptrdiff_t(run_last) + 1));
  }
  // A plateau, not the top of a triangle: each half of the run moves by less than half the
  // band (the top of a triangle moves by about the band in each half).
  const double run_s = t[run_last] - t[run_first];
  bool flat = run_s >= options_.min_cruise_s && run_last - run_first + 1 >= 6;
  if (flat) {
    const std::size_t mid = (run_first + run_last + 1) / 2;
    const double inf = std::numeric_limits<double>::infinity();
    const Line a = fit_line(t, v, run_first, mid, -inf, inf);
    const Line b = fit_line(t, v, mid, run_last + 1, -inf, inf);
    flat = a.valid && b.valid && std::abs(a.slope) * 0.5 * run_s < 0.5 * band(level) &&
           std::abs(b.slope) * 0.5 * run_s < 0.5 * band(level);
  }
  const double reference = flat ? level : v[peak];
  const std::size_t rise_end = flat ? run_first : peak, fall_begin = flat ? run_last + 1 : peak + 1;
  const Line rise = fit_line(t, v, 0, rise_end, options_.ramp_low * reference, options_.ramp_high * reference);
  const Line fall = fit_line(t, v, fall_begin, v.size(), options_.ramp_low * reference, options_.ramp_high * reference);
  if (rise.valid && rise.slope > 0) trip.accel_m_per_s2 = rise.slope;
  if (fall.valid && fall.slope < 0) trip.decel_m_per_s2 = -fall.slope;
  trip.cruise_speed_m_per_s = reference;
  if (flat) {
    // Where the ramps' lines meet the cruise level (exact for a trapezoid, the equivalent
    // corner of a rounded one), kept within the trip and the run.
    double start = t[run_first], end = t[run_last];
    if (trip.accel_m_per_s2) start = std::clamp(rise.t_at(level), o.start_t_s, t[run_last]);
    if (trip.decel_m_per_s2) end = std::clamp(fall.t_at(level), start, end_t);
    trip.cruise_start_t_s = start, trip.cruise_end_t_s = end;
  }
  if (!trip.accel_m_per_s2) notes.push_back("no acceleration ramp seen");
  if (!trip.decel_m_per_s2) notes.push_back("no deceleration ramp seen");
  // The position difference, when the position stream covers both ends.
  const std::optional<double> end_position = o.start_position_m ? position_at(end_t) : std::nullopt;
  if (end_position) {
    trip.distance_m = std::abs(*end_position - *o.start_position_m);
    trip.distance_from_position = true;
  }
  if (!notes.empty()) {
    std::string text;
    for (const auto& n : notes) text += (text.empty() ? "" : "; ") + n;
    trip.degraded = text;
  }
  return trip;
}

TripPhase TripDetector::phase(double now_s) const {
  if (!last_fed_t_s_ || now_s - *last_fed_t_s_ > options_.stale_after_s) return TripPhase::kUnknown;
  return phase_;
}

std::optional<TripInProgress> TripDetector::current() const {
  if (!open_) return std::nullopt;
  TripInProgress p;
  p.start_t_s = open_->start_t_s;
  p.peak_speed_m_per_s = open_->peak_speed;
  p.distance_m = open_->distance_m;
  p.source = open_->source;
  if (open_->direction_known && open_->signed_distance_m != 0)
    p.direction = open_->signed_distance_m > 0 ? model::TripDirection::kDescending : model::TripDirection::kAscending;
  return p;
}

void TripDetector::discard_current() {
  open_.reset();
  phase_ = TripPhase::kStopped;
}

std::vector<Trip> TripDetector::take_completed() {
  std::vector<Trip> out(completed_.begin(), completed_.end());
  completed_.clear();
  return out;
}

TripProfileConversion to_trip_profile(const Trip& trip, const model::TripProfile& fallback) {
  TripProfileConversion r;
  if (!(trip.distance_m > 0)) {
    r.reason = "the trip covered no distance";
    return r;
  }
  if (!(trip.cruise_speed_m_per_s > 0)) {
    r.reason = "the trip has no cruise speed";
    return r;
  }
  model::TripProfile p;
  p.distance_m = trip.distance_m;
  p.cruise_speed_m_per_s = trip.cruise_speed_m_per_s;
  if (trip.accel_m_per_s2) {
    p.acceleration_m_per_s2 = *trip.accel_m_per_s2;
  } else {
    p.acceleration_m_per_s2 = fallback.acceleration_m_per_s2;
    r.defaulted.push_back("acceleration_m_per_s2");
  }
  if (trip.decel_m_per_s2) {
    p.deceleration_m_per_s2 = *trip.decel_m_per_s2;
  } else {
    p.deceleration_m_per_s2 = fallback.deceleration_m_per_s2;
    r.defaulted.push_back("deceleration_m_per_s2");
  }
  if (trip.direction) {
    p.direction = *trip.direction;
  } else {
    p.direction = fallback.direction;
    r.defaulted.push_back("direction");
  }
  if (!(p.acceleration_m_per_s2 > 0 && p.deceleration_m_per_s2 > 0)) {
    r.reason = "no positive acceleration and deceleration (neither measured nor in the fallback)";
    return r;
  }
  r.profile = p;
  return r;
}

}  // namespace catenary::estimate
