#include "catenary/estimate/rotation_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "catenary/model/resonance.h"

namespace catenary::estimate {

const char* to_string(OperatingState s) {
  switch (s) {
    case OperatingState::kStopped: return "stopped";
    case OperatingState::kAccelerating: return "accelerating";
    case OperatingState::kSteady: return "steady";
    case OperatingState::kDecelerating: return "decelerating";
  }
  return "?";
}

const char* to_string(RotationSource s) {
  switch (s) {
    case RotationSource::kNone: return "none";
    case RotationSource::kSpeed: return "speed";
    case RotationSource::kPosition: return "position";
    case RotationSource::kSpectrum: return "spectrum";
  }
  return "?";
}

OptionProblems RotationTrackerOptions::problems() const {
  OptionProblems out;
  check_range(out, "wheel_radius_m", wheel_radius_m, 0, 1e308, true);
  check_range(out, "history_s", history_s, 0, 1e308, true);
  check_range(out, "max_gap_s", max_gap_s, 0, 1e308, true);
  if (!(stopped_below_m_per_s >= 0 && moving_above_m_per_s >= stopped_below_m_per_s))
    out.push_back({"stopped_below_m_per_s", "need 0 <= stopped_below_m_per_s <= moving_above_m_per_s"});
  if (!(accel_leave_m_per_s2 >= 0 && accel_enter_m_per_s2 >= accel_leave_m_per_s2))
    out.push_back({"accel_leave_m_per_s2", "need 0 <= accel_leave_m_per_s2 <= accel_enter_m_per_s2"});
  check_range(out, "accel_window_s", accel_window_s, 0, 1e308, true);
  if (auto bad = rate.problem()) out.push_back({"rate", *bad});
  if (max_knots == 1) out.push_back({"max_knots", "expected 0 (derived) or at least 2"});
  return out;
}

RotationTracker::RotationTracker(RotationTrackerOptions options)
    : options_(options),
      max_knots_(options.max_knots > 0 ? options.max_knots : options.rate.max_samples(options.history_s) + 1) {
  state_.reason = "no speed or position sample yet";
}

void RotationTracker::add_knot(double t, double s, double c, bool gap_before) {
  if (gap_before) knots_.clear();  // the angle across a gap is unknown: start a new stretch
  if (knots_.empty()) stretch_start_s_ = t, resum_ = true;
  knots_.push_back({t, s, c});
  // Keep one knot older than the history so that its whole span can be interpolated.
  const double oldest = t - options_.history_s;
  while (knots_.size() > 2 && knots_[1].t_s < oldest) knots_.pop_front();
  while (knots_.size() > std::max<std::size_t>(2, max_knots_)) knots_.pop_front();
  update_state();
}

PushResult RotationTracker::push_speed(double t0, double dt, std::span<const double> c) {
  if (source_ == RotationSource::kPosition) knots_.clear();  // speed takes over from position
  source_ = RotationSource::kSpeed;
  return push_block(t0, dt, c, last_speed_t_s_, [this](double t, double v) {
    last_speed_t_s_ = t;
    if (knots_.empty()) return add_knot(t, 0.0, v, false);
    const Knot& k = knots_.back();
    if (t - k.t_s > options_.max_gap_s) return add_knot(t, k.position_m, v, true);
    add_knot(t, k.position_m + 0.5 * (k.speed_m_per_s + v) * (t - k.t_s), v, false);  // trapezoid
  }, &options_.rate);
}

PushResult RotationTracker::push_position(double t0, double dt, std::span<const double> s) {
  const bool use = source_ != RotationSource::kSpeed;
  if (use) source_ = RotationSource::kPosition;
  return push_block(t0, dt, s, last_position_t_s_, [this, use](double t, double v) {
    last_position_t_s_ = t;
    if (!use) return;
    if (knots_.empty()) return add_knot(t, v, 0.0, false);
    Knot& k = knots_.back();
    if (t - k.t_s > options_.max_gap_s) return add_knot(t, v, 0.0, true);
    const double c = (v - k.position_m) / (t - k.t_s);  // mean speed over the step
    if (knots_.size() == 1) k.speed_m_per_s = c, resum_ = true;  // a summed knot changed
    add_knot(t, v, c, false);
  }, &options_.rate);
}

// s between two knots. From speed: c linear between them, so
//   s(t) = s_a + c_a tau + (c_b - c_a) tau^2 / (2 dt), exact and consistent with the trapezoid.
// From position: linear (the knots are measured positions).
double RotationTracker::position_between(const Knot& a, const Knot& b, double t) const {
  const double tau = t - a.t_s, span = b.t_s - a.t_s;
  if (source_ == RotationSource::kSpeed)
    return a.position_m + a.speed_m_per_s * tau +
           (b.speed_m_per_s - a.speed_m_per_s) * tau * tau / (2 * span);
  return a.position_m + (b.position_m - a.position_m) * tau / span;
}

std::optional<double> RotationTracker::angle_rad(double t) const {
  if (knots_.empty() || !(t >= knots_.front().t_s) || t > knots_.back().t_s) return std::nullopt;
  if (knots_.size() == 1) return knots_.front().position_m / options_.wheel_radius_m;
  auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                             [](double x, const Knot& k) { return x < k.t_s; });
  if (it == knots_.end()) --it;
  return position_between(*(it - 1), *it, t) / options_.wheel_radius_m;
}

// Per knot interval, theta = c0 + tau (c1 + tau c2) with the coefficients of
// position_between divided by R, taken once per interval rather than once per sample.
void RotationTracker::angles_rad(std::span<const double> t, std::span<double> out) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t count = std::min(t.size(), out.size());
  if (knots_.size() < 2) {
    std::fill_n(out.begin(), count, nan);
    return;
  }
  const double inv_r = 1 / options_.wheel_radius_m;
  const double first_t = knots_.front().t_s, last_t = knots_.back().t_s;
  // The interval's knots a, b: a->t_s <= t <= b->t_s, found by bisection for the first
  // sample (the history holds thousands of knots; new samples are at its end), then stepped.
  const auto last = knots_.end() - 1;
  auto b = knots_.begin() + 1;
  if (count > 0 && t[0] > first_t)
    b = std::max(b, std::min(last, std::lower_bound(knots_.begin(), knots_.end(), t[0],
                                                    [](const Knot& k, double x) { return k.t_s < x; })));
  auto a = b - 1;
  double t_a = 0, t_b = -std::numeric_limits<double>::infinity(), c0 = 0, c1 = 0, c2 = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double ti = t[i];
    if (!(ti >= first_t) || ti > last_t) {
      out[i] = nan;
      continue;
    }
    if (ti > t_b) {
      while (b != last && b->t_s < ti) a = b, ++b;
      const Knot& ka = *a;
      const Knot& kb = *b;
      const double span = kb.t_s - ka.t_s;
      t_a = ka.t_s, c0 = ka.position_m * inv_r;
      if (source_ == RotationSource::kSpeed) {
        c1 = ka.speed_m_per_s * inv_r, c2 = (kb.speed_m_per_s - ka.speed_m_per_s) / (2 * span) * inv_r;
      } else {
        c1 = (kb.position_m - ka.position_m) / span * inv_r, c2 = 0;
      }
      t_b = kb.t_s;
    }
    const double tau = ti - t_a;
    out[i] = c0 + tau * (c1 + tau * c2);
  }
}

std::optional<double> RotationTracker::continuous_since_s() const {
  if (knots_.empty()) return std::nullopt;
  return stretch_start_s_;
}

// The slope sums over the knots within accel_window_s of the newest: the newest added, the
// ones that left the window subtracted, in x = t - origin and s - s_origin. Every
// kResumKnots knots (or when the knots changed under them) they are summed afresh around
// the newest knot, so that rounding cannot drift and x stays small.
void RotationTracker::slide_window() {
  constexpr std::size_t kResumKnots = 64;
  const Knot& last = knots_.back();
  const double from = last.t_s - options_.accel_window_s;
  const auto term = [this](const Knot& k, double sign) {
    const double x = k.t_s - origin_t_s_, c = k.speed_m_per_s, p = k.position_m - origin_position_m_;
    window_.n += sign, window_.x += sign * x, window_.xx += sign * x * x;
    window_.c += sign * c, window_.xc += sign * x * c, window_.s += sign * p, window_.xs += sign * x * p;
  };
  if (window_count_ > knots_.size() - 1) resum_ = true;  // the history cut into the window
  if (resum_ || ++since_resum_ >= kResumKnots) {
    window_ = {};
    origin_t_s_ = last.t_s, origin_position_m_ = last.position_m;
    window_count_ = 0;
    for (auto it = knots_.rbegin(); it != knots_.rend() && it->t_s >= from; ++it) term(*it, 1), ++window_count_;
    resum_ = false, since_resum_ = 0;
    return;
  }
  term(last, 1), ++window_count_;
  while (window_count_ > 0 && knots_[knots_.size() - window_count_].t_s < from)
    term(knots_[knots_.size() - window_count_], -1), --window_count_;
}

void RotationTracker::update_state() {
  const Knot& last = knots_.back();
  RotationState s = state_;
  s.source = source_;
  s.t_s = last.t_s;
  s.angle_rad = last.position_m / options_.wheel_radius_m;
  // Least-squares slopes over the window: of the knot speeds (dc/dt) and of the positions
  // (c, used for the position source, whose knot speeds are step differences).
  slide_window();
  const SlopeSums& w = window_;
  const double n = w.n, st = w.x, stt = w.xx, sc = w.c, stc = w.xc, ss = w.s, sts = w.xs;
  const double det = n * stt - st * st;
  const bool fit = n >= 2 && det > 0;
  s.accel_m_per_s2 = fit ? (n * stc - st * sc) / det : 0.0;
  if (source_ == RotationSource::kSpeed) {
    s.speed_m_per_s = last.speed_m_per_s;
  } else {
    s.speed_m_per_s = fit ? (n * sts - st * ss) / det : last.speed_m_per_s;
  }
  s.rotation_hz = model::rotation_frequency_hz(s.speed_m_per_s, options_.wheel_radius_m);
  // Operating state with hysteresis: g = d|c|/dt.
  const double speed = std::abs(s.speed_m_per_s);
  const double g = s.accel_m_per_s2 * (s.speed_m_per_s >= 0 ? 1.0 : -1.0);
  const OperatingState was = state_.valid ? state_.state : OperatingState::kStopped;
  if (speed < options_.stopped_below_m_per_s ||
      (was == OperatingState::kStopped && speed < options_.moving_above_m_per_s)) {
    s.state = OperatingState::kStopped;
  } else if (g > options_.accel_enter_m_per_s2 ||
             (was == OperatingState::kAccelerating && g > options_.accel_leave_m_per_s2)) {
    s.state = OperatingState::kAccelerating;
  } else if (g < -options_.accel_enter_m_per_s2 ||
             (was == OperatingState::kDecelerating && g < -options_.accel_leave_m_per_s2)) {
    s.state = OperatingState::kDecelerating;
  } else {
    s.state = OperatingState::kSteady;
  }
  s.valid = knots_.size() >= 2;
  s.reason = s.valid ? "" : "fewer than two samples since the last gap";
  state_ = s;
}

}  // namespace catenary::estimate
