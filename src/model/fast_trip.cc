#include "catenary/model/fast_trip.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <list>
#include <mutex>
#include <numbers>

#include "catenary/model/galerkin.h"
#include "catenary/model/newmark.h"
#include "catenary/model/spectrum_peak.h"
#include "catenary/model/tension.h"
#include "trip_instants.h"

namespace catenary::model {

namespace {

using std::numbers::pi;

// The cruise is cut into at most this many segments of constant tension.
constexpr int kMaxCruiseSegments = 256;
// The dominant frequency is taken from y every 10 ms over the cruise (as simulate_trip does).
constexpr double kSpectrumStepS = 0.01;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

const char* phase_name(TripPhase p) {
  switch (p) {
    case TripPhase::kAcceleration: return "acceleration";
    case TripPhase::kCruise: return "cruise";
    case TripPhase::kDeceleration: return "deceleration";
  }
  return "cruise";
}

std::string FastTripSettings::validate() const {
  if (mode_count < 1 || mode_count > 256) return "mode count must be 1..256";
  if (!(damping_ratio >= 0) || damping_ratio >= 1) return "damping ratio must be in [0, 1)";
  if (!(output_position >= 0 && output_position <= 1)) return "output position must be in [0, 1] of L";
  if (!(newmark_time_step_s > 0) || !std::isfinite(newmark_time_step_s)) return "time step must be > 0 s";
  if (!(cruise_phase_tolerance_rad > 0)) return "cruise phase tolerance must be > 0 rad";
  return {};
}

std::optional<std::pair<double, double>> gyroscopic_range(const HoistParameters& h, const TripProfile& trip,
                                                          double payload, double b_lo, double b_hi,
                                                          std::string* error) {
  (void)b_hi;  // eps is largest at the band's lowest tension
  const SpeedProfile speed = SpeedProfile::trapezoidal(trip);
  const double rho = h.main_rope_density_kg_per_m, length = h.catenary_length_m;
  double lo = 0, hi = 0;
  // Both sides of every knot (c' and with it P jump there) and the quarters of each segment:
  // eps = 4c/(L omega0) grows with |c| and falls with P, and along a segment |c| is linear
  // and P monotone (l is), the change of |c| dominating (by 2 p c'/(b kappa c^2) >> 1), so
  // its extremes are at the knots; the quarters guard the rest.
  std::vector<std::pair<double, double>> points;  // (t, c')
  const auto& knots = speed.knot_times_s();
  for (size_t i = 0; i + 1 < knots.size(); ++i) {
    const double accel = (speed.knot_speeds_m_per_s()[i + 1] - speed.knot_speeds_m_per_s()[i]) / (knots[i + 1] - knots[i]);
    for (int k = 0; k <= 4; ++k) points.push_back({knots[i] + (knots[i + 1] - knots[i]) * k / 4, accel});
  }
  for (const auto& [t, accel] : points) {
    const KinematicState k = speed.at(t);
    const double p = b_lo * mean_rope_tension_n(h, payload, hanging_length_m(h, trip, k.position_m), -accel);
    const double c = k.speed_m_per_s;
    if (!(p > rho * c * c)) {
      if (error)
        *error = "at b = " + number(b_lo) + " the rope speed " + number(std::abs(c)) +
                 " m/s reaches the critical speed sqrt(P/rho) = " + number(std::sqrt(std::max(0.0, p) / rho)) + " m/s";
      return std::nullopt;
    }
    const double eps = span_scales(length, rho, p, c).gyroscopic;
    lo = std::min(lo, eps);
    hi = std::max(hi, eps);
  }
  // A margin for the nodes between the points.
  return std::pair{lo * 1.001, hi * 1.001};
}

namespace {

// The tables of the last few requests. A daemon's predictions (and a replay's) ask for
// nearly the same eps range every time, the advisory's envelope for one range per
// configuration, and a table costs a few dozen eigen-solves: 6 % of a replay's time when
// each prediction built its own. The range is snapped outward to a grid of 1/8 octave so
// that nearby ranges share one table. A table meets its tolerance over any range it is
// built for, and it depends on the snapped range alone, so the results depend on the
// request only, never on what was asked before.
// At most four, and 4 MiB of them in all: a table of the default 16 modes and 16 nodes holds
// about 160 KiB, one of 64 modes several MiB (such a one is not kept).
constexpr size_t kCachedTables = 4;
constexpr size_t kCachedBytes = size_t(4) << 20;

struct CachedTable {
  int mode_count;
  double damping_ratio, output_position, lo, hi;
  std::shared_ptr<const ModeTable> table;
};

// What a table holds: per node, its right vectors (2N x N complex), its left ones when damped
// and 7 complex coefficients per mode.
size_t table_bytes(const ModeTable& t) {
  const size_t n = size_t(t.mode_count()), sides = t.damping_ratio() == 0 ? 1 : 2;
  return size_t(t.node_count()) * (sides * 4 * n * n + 14 * n) * sizeof(double);
}

std::mutex& table_cache_mutex() {
  static std::mutex m;
  return m;
}
std::list<CachedTable>& table_cache() {  // most recently used first
  static std::list<CachedTable> c;
  return c;
}

// The grid point at or beyond eps, away from 0 (0 stays 0).
double snap_out(double eps) {
  if (eps == 0) return 0;
  const double a = std::abs(eps), step = std::exp2(0.125);
  double mag = std::exp2(std::ceil(std::log2(a) * 8) / 8);
  while (mag < a) mag *= step;  // rounding of the logarithm
  return std::copysign(mag, eps);
}

}  // namespace

std::shared_ptr<const ModeTable> shared_mode_table(const FastTripSettings& st, double lo, double hi,
                                                   std::string* error) {
  const double want_lo = std::min(lo, 0.0), want_hi = std::max(hi, 0.0);
  const double snap_lo = snap_out(want_lo), snap_hi = snap_out(want_hi);
  auto same = [&](const CachedTable& c, double l, double h) {
    return c.mode_count == st.mode_count && c.damping_ratio == st.damping_ratio &&
           c.output_position == st.output_position && c.lo == l && c.hi == h;
  };
  auto lookup = [&](double l, double h) -> std::shared_ptr<const ModeTable> {
    const std::lock_guard<std::mutex> lock(table_cache_mutex());
    auto& cache = table_cache();
    const auto it = std::find_if(cache.begin(), cache.end(), [&](const CachedTable& c) { return same(c, l, h); });
    if (it == cache.end()) return nullptr;
    cache.splice(cache.begin(), cache, it);
    return cache.front().table;
  };
  auto keep = [&](double l, double h, std::shared_ptr<const ModeTable> t) {
    if (table_bytes(*t) > kCachedBytes) return t;
    const std::lock_guard<std::mutex> lock(table_cache_mutex());
    auto& cache = table_cache();
    if (std::none_of(cache.begin(), cache.end(), [&](const CachedTable& c) { return same(c, l, h); }))
      cache.push_front({st.mode_count, st.damping_ratio, st.output_position, l, h, t});
    auto total = [&] {
      size_t bytes = 0;
      for (const CachedTable& c : cache) bytes += table_bytes(*c.table);
      return bytes;
    };
    while (cache.size() > kCachedTables || total() > kCachedBytes) cache.pop_back();
    return t;
  };
  auto build = [&](double l, double h, std::string* why) -> std::shared_ptr<const ModeTable> {
    auto t = ModeTable::build(st.mode_count, st.damping_ratio, st.output_position, l, h, why);
    if (!t) return nullptr;
    return std::make_shared<const ModeTable>(std::move(*t));
  };
  if (auto t = lookup(snap_lo, snap_hi)) return t;
  // Built on the snapped range; on the requested one when the wider range has no table (a
  // damped mode that stops oscillating between the two), which is kept under its own range.
  std::string ignored;
  if (auto t = build(snap_lo, snap_hi, &ignored)) return keep(snap_lo, snap_hi, std::move(t));
  if (auto t = lookup(want_lo, want_hi)) return t;
  if (auto t = build(want_lo, want_hi, error)) return keep(want_lo, want_hi, std::move(t));
  return nullptr;
}

std::optional<TripPlan> TripPlan::make(const HoistParameters& h, const TripProfile& trip, double payload,
                                       const GrooveExcitation& drum, const GrooveExcitation& sheave,
                                       const FastTripSettings& st, double b_lo, double b_hi, std::string* error,
                                       std::shared_ptr<const ModeTable> table, PlanFailure* failure) {
  auto fail = [&](PlanFailure kind, std::string why) {
    if (error) *error = std::move(why);
    if (failure) *failure = kind;
    return std::nullopt;
  };
  if (failure) *failure = PlanFailure::kNone;
  if (std::string why = st.validate(); !why.empty()) return fail(PlanFailure::kInvalidInput, why);
  if (!(trip.distance_m > 0 && trip.cruise_speed_m_per_s > 0 && trip.acceleration_m_per_s2 > 0 &&
        trip.deceleration_m_per_s2 > 0))
    return fail(PlanFailure::kInvalidInput, "the trip needs a positive distance, cruise speed, acceleration and deceleration");
  if (!(b_lo > 0 && b_hi >= b_lo)) return fail(PlanFailure::kInvalidInput, "the imbalance band must be 0 < b_lo <= b_hi");
  if (!(h.wheel_radius_m > 0 && h.catenary_length_m > 0 && h.main_rope_density_kg_per_m > 0 && h.main_rope_count > 0))
    return fail(PlanFailure::kInvalidInput, "the hoist needs a positive wheel radius, span, rope density and rope count");
  std::string why;
  const auto range = gyroscopic_range(h, trip, payload, b_lo, b_hi, &why);
  if (!range) return fail(PlanFailure::kCriticalSpeed, why);
  if (table) {
    if (table->mode_count() != st.mode_count || table->damping_ratio() != st.damping_ratio ||
        table->output_position() != st.output_position)
      return fail(PlanFailure::kNoModes, "the shared mode table was built for other settings");
    if (!table->covers(range->first) || !table->covers(range->second))
      return fail(PlanFailure::kNoModes, "the shared mode table does not cover eps in [" + number(range->first) + ", " +
                                             number(range->second) + "]");
  } else {
    table = shared_mode_table(st, range->first, range->second, &why);
    if (!table) return fail(PlanFailure::kNoModes, why);
  }

  TripPlan plan;
  plan.hoist_ = h;
  plan.trip_ = trip;
  plan.payload_kg_ = payload;
  plan.drum_ = drum;
  plan.sheave_ = sheave;
  plan.settings_ = st;
  plan.b_lo_ = b_lo;
  plan.b_hi_ = b_hi;
  plan.speed_ = SpeedProfile::trapezoidal(trip);
  plan.table_ = std::move(table);

  const double rho = h.main_rope_density_kg_per_m, length = h.catenary_length_m, radius = h.wheel_radius_m;
  const int max_order = std::max(drum.max_order(), sheave.max_order());
  const auto& knots = plan.speed_.knot_times_s();
  const auto& speeds = plan.speed_.knot_speeds_m_per_s();
  double top_speed = 0;
  for (double c : speeds) top_speed = std::max(top_speed, std::abs(c));
  // Upper bounds over the band and the trip: the highest P_A is at rest or cruise.
  double pa_max = 0;
  for (double t : knots)
    for (double a : {-trip.acceleration_m_per_s2, 0.0, trip.deceleration_m_per_s2})
      pa_max = std::max(pa_max, mean_rope_tension_n(h, payload, hanging_length_m(h, trip, plan.speed_.at(t).position_m), a));
  const double wave_max = std::sqrt(b_hi * pa_max / rho);
  const double f1_max = wave_max / (2 * length);
  const double forcing_max = max_order * top_speed / radius;
  const double step = ramp_step_s(forcing_max, f1_max);

  for (size_t i = 0; i + 1 < knots.size(); ++i) {
    Phase ph;
    ph.t0_s = knots[i];
    ph.t1_s = knots[i + 1];
    if (!(ph.t1_s > ph.t0_s)) continue;
    if (speeds[i] == speeds[i + 1]) {
      ph.kind = TripPhase::kCruise;
      ph.speed_m_per_s = speeds[i];
      const double c = speeds[i];
      auto pa_at = [&](double t) {
        return mean_rope_tension_n(h, payload, hanging_length_m(h, trip, plan.speed_.at(t).position_m), 0.0);
      };
      const double duration = ph.t1_s - ph.t0_s;
      const double drift = std::abs(pa_at(ph.t1_s) - pa_at(ph.t0_s)) * b_hi / duration;  // dP/dt, N/s
      const double pa_min = std::min(pa_at(ph.t0_s), pa_at(ph.t1_s));
      const double p_eff = b_lo * pa_min - rho * c * c;
      const double omega_ref = 1.2 * std::max(forcing_max, pi * std::sqrt(b_hi * pa_max / rho) / length);
      // A constant P in a segment of length tau misses the phase by at most omega' tau^2 / 8.
      const double omega_rate = omega_ref * drift / (2 * p_eff);
      int segments = int(std::ceil(std::sqrt(omega_rate * duration * duration / (8 * st.cruise_phase_tolerance_rad))));
      segments = std::clamp(segments, 1, kMaxCruiseSegments);
      for (int s = 0; s < segments; ++s) {
        const double a = ph.t0_s + duration * s / segments, b = ph.t0_s + duration * (s + 1) / segments;
        ph.segment_start_s.push_back(a);
        ph.segment_mean_tension_n.push_back(pa_at(0.5 * (a + b)));
      }
      ph.segment_start_s.push_back(ph.t1_s);
    } else {
      ph.kind = std::abs(speeds[i + 1]) > std::abs(speeds[i]) ? TripPhase::kAcceleration : TripPhase::kDeceleration;
      if (st.ramps == RampMethod::kModal)
        ph.ramp = ramp_forcing(h, trip, plan.speed_, payload, drum, sheave, st.output_position, ph.t0_s, ph.t1_s, step);
    }
    plan.phases_.push_back(std::move(ph));
  }
  return plan;
}

double TripPlan::cruise_tension_n(double b) const {
  // Halfway along the cruise, or at the top speed of a triangular trip (a = 0 there too).
  for (const Phase& ph : phases_) {
    if (ph.kind != TripPhase::kCruise) continue;
    const double t = 0.5 * (ph.t0_s + ph.t1_s);
    return b * mean_rope_tension_n(hoist_, payload_kg_, hanging_length_m(hoist_, trip_, speed_.at(t).position_m), 0.0);
  }
  double t_top = 0, c_top = 0;
  for (size_t i = 0; i < speed_.knot_times_s().size(); ++i)
    if (std::abs(speed_.knot_speeds_m_per_s()[i]) > c_top)
      c_top = std::abs(speed_.knot_speeds_m_per_s()[i]), t_top = speed_.knot_times_s()[i];
  return b * mean_rope_tension_n(hoist_, payload_kg_, hanging_length_m(hoist_, trip_, speed_.at(t_top).position_m), 0.0);
}

bool TripPlan::run_newmark(const Phase& ph, double b, Eigen::VectorXd* q, Eigen::VectorXd* v, Peak* peak) const {
  const double length = hoist_.catenary_length_m;
  const GalerkinBasis basis(settings_.mode_count, length, hoist_.main_rope_density_kg_per_m);
  const long steps = std::max(1L, std::lround((ph.t1_s - ph.t0_s) / settings_.newmark_time_step_s));
  const double dt = (ph.t1_s - ph.t0_s) / double(steps);
  NewmarkIntegrator nm(basis, dt, settings_.damping_ratio);
  const double xi = settings_.output_position;
  nm.set_output_position(xi * length);
  TripInstants instants(hoist_, trip_, speed_, b, payload_kg_, drum_, sheave_);
  Instant in = instants.at(ph.t0_s);
  nm.start(in.span, in.e1, in.e2, *q, *v);
  auto observe = [&](double t) {
    const double y = nm.modal_displacement_at_output_m() + in.e1.displacement_m * (1 - xi) + in.e2.displacement_m * xi;
    if (std::abs(y) > peak->value_m) *peak = {std::abs(y), t};
    return std::isfinite(y);
  };
  *peak = {};
  observe(ph.t0_s);
  for (long k = 1; k <= steps; ++k) {
    const double t = k == steps ? ph.t1_s : ph.t0_s + double(k) * dt;
    in = instants.at(t);
    if (!(in.span.tension_n > hoist_.main_rope_density_kg_per_m * in.span.speed_m_per_s * in.span.speed_m_per_s)) return false;
    nm.step(in.span, in.e1, in.e2);
    if (!observe(t)) return false;
  }
  *q = nm.displacement();
  *v = nm.velocity();
  return true;
}

FastTripResult TripPlan::run(double b, bool dominant, double floor_m) const {
  return run_phases(b, dominant, floor_m, false);
}

std::optional<double> TripPlan::dominant_frequency_hz(double b) const {
  const FastTripResult r = run_phases(b, true, std::numeric_limits<double>::infinity(), true);
  if (!r.ok) return std::nullopt;
  return r.dominant_frequency_hz;
}

FastTripResult TripPlan::run_phases(double b, bool dominant, double floor_m, bool spectrum_only) const {
  FastTripResult r;
  const double slack = 1e-9 * std::max(1.0, b_hi_);
  if (!(b >= b_lo_ - slack && b <= b_hi_ + slack)) {
    r.message = "b = " + number(b) + " is outside the plan's band [" + number(b_lo_) + ", " + number(b_hi_) + "]";
    return r;
  }
  const HoistParameters& h = hoist_;
  const double rho = h.main_rope_density_kg_per_m, length = h.catenary_length_m;
  const ModeTable& table = *table_;
  Eigen::VectorXd q, v;
  std::vector<double> spectrum;
  auto take = [&](const Peak& p, TripPhase kind) {
    if (p.value_m > r.max_abs_displacement_m || (r.max_abs_displacement_m == 0 && p.value_m == 0)) {
      r.max_abs_displacement_m = p.value_m;
      r.time_of_max_s = p.time_s;
      r.phase_of_max = kind;
    }
  };
  auto critical = [&](double t) {
    return "at b = " + number(b) + " the rope speed reaches the critical speed sqrt(P/rho) (t = " + number(t) + " s)";
  };
  for (const Phase& ph : phases_) {
    if (ph.kind != TripPhase::kCruise) {
      if (settings_.ramps == RampMethod::kNewmark) {
        Peak p;
        if (!run_newmark(ph, b, &q, &v, &p)) {
          r.message = critical(ph.t0_s);
          return r;
        }
        take(p, ph.kind);
        continue;
      }
      const bool last = &ph == &phases_.back();
      const auto res = integrate_ramp(ph.ramp, b, table, length, rho, q, v, !last);
      if (!res) {
        r.message = critical(ph.t0_s);
        return r;
      }
      take(res->peak, ph.kind);
      q = res->q;
      v = res->v;
      continue;
    }
    // One set of modes for the whole cruise (at its middle segment's tension), projected on
    // exactly at its start and end; each segment of constant P its own exact eigenvalues, and
    // at the small tension steps between segments the adiabatic rescaling of each mode
    // (alpha_k *= (p'/p)^(a_share_k/2), p = P - rho c^2): the vectors move by O(dP/P) there,
    // which this leaves out (1e-3 of the tension at the paper's hoist).
    const size_t segments = ph.segment_start_s.size() - 1;
    const double c = ph.speed_m_per_s;
    std::vector<SpanScales> scales(segments);
    for (size_t s = 0; s < segments; ++s) {
      const double p = b * ph.segment_mean_tension_n[s];
      if (!(p > rho * c * c)) {
        r.message = critical(ph.segment_start_s[s]);
        return r;
      }
      scales[s] = span_scales(length, rho, p, c);
      if (!table.covers(scales[s].gyroscopic)) {
        r.message = "eps = " + number(scales[s].gyroscopic) + " is outside the mode table";
        return r;
      }
    }
    const size_t mid = segments / 2;
    const NormalizedModes modes = table.modes(scales[mid].gyroscopic);
    ModalCoefficients co;
    table.coefficients(scales[mid].gyroscopic, &co);
    const Eigen::VectorXcd a_share = co.a_share;
    Eigen::VectorXcd alpha = modal_state(modes, scales[0], q.size() ? q : Eigen::VectorXd::Zero(table.mode_count()),
                                         v.size() ? v : Eigen::VectorXd::Zero(table.mode_count()));
    for (size_t s = 0; s < segments; ++s) {
      const double t0 = ph.segment_start_s[s], t1 = ph.segment_start_s[s + 1];
      if (s > 0) {
        const double ratio = scales[s].omega0_rad_per_s / scales[s - 1].omega0_rad_per_s;  // sqrt(p'/p)
        for (int k = 0; k < alpha.size(); ++k) alpha(k) *= std::pow(ratio, a_share(k).real());
      }
      if (segments > 1) table.eigenvalues(scales[s].gyroscopic, &co.mu);
      CruiseInput in;
      in.duration_s = t1 - t0;
      in.speed_m_per_s = c;
      in.tension_n = b * ph.segment_mean_tension_n[s];
      in.wheel_radius_m = h.wheel_radius_m;
      in.theta0_rad = speed_.at(t0).position_m / h.wheel_radius_m;
      in.output_position = settings_.output_position;
      in.drum = &drum_;
      in.sheave = &sheave_;
      in.alpha0 = &alpha;
      const CruiseSolution sol(modes, co, length, rho, in);
      // A segment that cannot reach the peak found so far (or the caller's floor) is not
      // searched: its bound is below it, so the trip's maximum is the same either way.
      if (!(sol.bound_m() < std::max(floor_m, r.max_abs_displacement_m))) {
        Peak pk = sol.peak();
        pk.time_s += t0;
        take(pk, TripPhase::kCruise);
      }
      if (dominant) {
        // y every 10 ms on the cruise's own clock.
        const double first = std::ceil((t0 - ph.t0_s) / kSpectrumStepS - 1e-9) * kSpectrumStepS + ph.t0_s;
        size_t count = 0;
        for (double t = first; t < t1 || (s + 1 == segments && t <= t1); t += kSpectrumStepS) ++count;
        sol.sample_displacement(first - t0, kSpectrumStepS, count, &spectrum);
      }
      if (spectrum_only && s + 1 == segments) break;  // the record is whole: nothing after it counts
      alpha = sol.modal_state(in.duration_s);
      if (s + 1 == segments) physical_state(modes, scales[s], alpha, &q, &v);
    }
    if (spectrum_only) break;
  }
  r.cruise_tension_n = cruise_tension_n(b);
  if (dominant && spectrum.size() >= 8) r.dominant_frequency_hz = model::dominant_frequency_hz(spectrum, kSpectrumStepS);
  r.ok = std::isfinite(r.max_abs_displacement_m);
  if (!r.ok) r.message = "the response is not finite";
  return r;
}

}  // namespace catenary::model
