#include "catenary/model/speed_envelope.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "catenary/model/band_samples.h"
#include "catenary/model/tension.h"
#include "trip_evaluator.h"

namespace catenary::model {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::vector<int> orders(const GrooveExcitation& drum, const GrooveExcitation& sheave) {
  std::vector<int> o;
  for (const auto& h : drum.harmonics()) o.push_back(h.order);
  for (const auto& h : sheave.harmonics()) o.push_back(h.order);
  return o;
}

TripProfile trip_at(const EnvelopeRequest& r, double speed) {
  return {r.distance_m, speed, r.acceleration_m_per_s2, r.deceleration_m_per_s2, r.direction};
}

// The worst over one band: +inf when the speed reaches the critical speed for some b of it.
struct BandWorst {
  double max_m = 0, b = 1;
};

}  // namespace

std::string EnvelopeRequest::validate() const {
  if (std::string why = settings.validate(); !why.empty()) return why;
  if (!(distance_m > 0 && acceleration_m_per_s2 > 0 && deceleration_m_per_s2 > 0))
    return "the trip needs a positive distance, acceleration and deceleration";
  if (!(creep_speed_m_per_s > 0 && max_speed_m_per_s >= creep_speed_m_per_s && speed_step_m_per_s > 0))
    return "the speeds need 0 < creep speed <= maximum speed and a positive step";
  if ((max_speed_m_per_s - creep_speed_m_per_s) / speed_step_m_per_s > 100000) return "too many speeds (over 100000)";
  if (catenaries.empty()) return "the envelope needs at least one catenary";
  for (const auto& c : catenaries)
    if (!(c.imbalance_min > 0 && c.imbalance_max >= c.imbalance_min))
      return "catenary " + std::to_string(c.catenary) + "#: the band needs 0 < b_min <= b_max";
  if (!(clear_spacing_m > 0)) return "the clear spacing must be > 0";
  if (!(collision_warning_fraction > 0)) return "the collision warning must be > 0 % of the clear spacing";
  if (!(amplitude_warning_m > 0)) return "the amplitude warning must be > 0";
  if (!(advisory_b_from > 0 && advisory_b_to >= advisory_b_from && advisory_b_step > 0))
    return "the advisory b grid needs 0 < from <= to and a positive step";
  if (advisory_speed_m_per_s < 0) return "the advisory speed must be >= 0";
  return {};
}

SpeedEnvelope speed_envelope(const EnvelopeRequest& r) {
  SpeedEnvelope env;
  if (std::string why = r.validate(); !why.empty()) {
    env.message = why;
    return env;
  }
  const HoistParameters& h = r.hoist;
  for (long i = 0;; ++i) {
    const double c = r.creep_speed_m_per_s + double(i) * r.speed_step_m_per_s;
    if (c > r.max_speed_m_per_s + 1e-9 * r.max_speed_m_per_s) break;
    env.speeds_m_per_s.push_back(std::min(c, r.max_speed_m_per_s));
  }
  if (r.max_speed_m_per_s - env.speeds_m_per_s.back() > 1e-6 * r.speed_step_m_per_s)
    env.speeds_m_per_s.push_back(r.max_speed_m_per_s);

  // One mode table for every speed, load, band and the advisory grid: eps is largest at the
  // top speed and the lowest b (the table spans 0 to it).
  double b_lo = r.advisory_b_from;
  for (const auto& c : r.catenaries) b_lo = std::min(b_lo, c.imbalance_min);
  std::shared_ptr<const ModeTable> table;
  if (r.evaluation == TripEvaluation::kFast) {
    double lo = 0, hi = 0;
    for (double c : env.speeds_m_per_s)
      for (Load load : {Load::kEmpty, Load::kFull})
        if (auto range = gyroscopic_range(h, trip_at(r, c), payload_kg(h, load), b_lo, b_lo, nullptr)) {
          lo = std::min(lo, range->first);
          hi = std::max(hi, range->second);
        }
    std::string why;
    table = shared_mode_table(r.settings, lo, hi, &why);
    if (!table) {
      env.message = why;
      return env;
    }
  }

  // The worst of catenary k over [lo, hi] (its band samples) at speed c and load.
  auto band_worst = [&](const EnvelopeCatenary& cat, double c, Load load, std::string* error) -> std::optional<BandWorst> {
    const TripProfile trip = trip_at(r, c);
    const double payload = payload_kg(h, load);
    // Sorted for the plan's band; run the likeliest worst first, so that the others' runs
    // can skip what cannot reach it.
    const std::vector<int> present = orders(r.drum, cat.sheave);
    const std::vector<double> samples =
        band_samples(h, trip, payload, cat.imbalance_min, cat.imbalance_max, r.band_points, present);
    PlanFailure failure = PlanFailure::kNone;
    const auto eval = TripEvaluator::make(h, trip, payload, r.drum, cat.sheave, r.settings, r.evaluation,
                                          samples.front(), samples.back(), table, error, &failure);
    if (!eval) {
      if (failure == PlanFailure::kCriticalSpeed) return BandWorst{kInfinity, samples.front()};
      return std::nullopt;
    }
    BandWorst w{-1, 1};
    for (double b : worst_first(samples, h, trip, payload, present)) {
      const TripEvaluator::Outcome o = eval->run(b, std::max(0.0, w.max_m));
      ++env.trips;
      if (!o.ok) {
        *error = o.message;
        return std::nullopt;
      }
      if (o.max_m > w.max_m) w = {o.max_m, b};
    }
    return w;
  };
  auto fail = [&](const EnvelopeCatenary& cat, double c, const std::string& why) {
    env.message = "catenary " + std::to_string(cat.catenary) + "# at " + std::to_string(c) + " m/s: " + why;
    env.rows.clear();
    return env;
  };

  const double collision_limit = r.collision_warning_fraction * r.clear_spacing_m;
  const size_t n = r.catenaries.size();
  for (double c : env.speeds_m_per_s) {
    for (Load load : {Load::kEmpty, Load::kFull}) {
      EnvelopeRow row;
      row.speed_m_per_s = c;
      row.load = load;
      for (const auto& cat : r.catenaries) {
        std::string why;
        const auto w = band_worst(cat, c, load, &why);
        if (!w) return fail(cat, c, why);
        row.catenary_max_m.push_back(w->max_m);
        row.worst_imbalance.push_back(w->b);
      }
      row.within_limits = true;
      for (size_t k = 0; k < n; ++k) {
        if (!(row.catenary_max_m[k] < r.amplitude_warning_m)) row.within_limits = false;
        if (k + 1 < n) {
          row.pair_sum_m.push_back(row.catenary_max_m[k] + row.catenary_max_m[k + 1]);
          if (!(row.pair_sum_m.back() < collision_limit)) row.within_limits = false;
        }
      }
      env.rows.push_back(std::move(row));
    }
  }
  // Speeds within limits for both loads, as runs of the grid.
  double advisory = r.advisory_speed_m_per_s;
  for (size_t i = 0; i < env.speeds_m_per_s.size(); ++i) {
    const bool safe = env.rows[2 * i].within_limits && env.rows[2 * i + 1].within_limits;
    if (!safe) continue;
    const double c = env.speeds_m_per_s[i];
    if (!env.safe_speeds.empty() && i > 0 && env.safe_speeds.back().to_m_per_s == env.speeds_m_per_s[i - 1])
      env.safe_speeds.back().to_m_per_s = c;
    else
      env.safe_speeds.push_back({c, c});
  }
  if (!(advisory > 0)) advisory = env.safe_speeds.empty() ? r.max_speed_m_per_s : env.safe_speeds.back().to_m_per_s;
  env.advisory_speed_m_per_s = advisory;

  // The advisory: each rope's b on the grid that keeps it under the amplitude warning and,
  // with the worst of its neighbours over their bands, its pairs under the collision
  // warning, for both loads.
  const std::vector<double> grid = imbalance_grid(r.advisory_b_from, r.advisory_b_to, r.advisory_b_step);
  std::vector<std::vector<char>> safe(n, std::vector<char>(grid.size(), 1));
  for (Load load : {Load::kEmpty, Load::kFull}) {
    std::vector<double> worst(n);
    for (size_t k = 0; k < n; ++k) {
      std::string why;
      const auto w = band_worst(r.catenaries[k], advisory, load, &why);
      if (!w) return fail(r.catenaries[k], advisory, why);
      worst[k] = w->max_m;
    }
    const TripProfile trip = trip_at(r, advisory);
    const double payload = payload_kg(h, load);
    for (size_t k = 0; k < n; ++k) {
      const auto& cat = r.catenaries[k];
      double neighbour = 0;
      if (k > 0) neighbour = std::max(neighbour, worst[k - 1]);
      if (k + 1 < n) neighbour = std::max(neighbour, worst[k + 1]);
      std::string why;
      PlanFailure failure = PlanFailure::kNone;
      // The grid's b at or past the critical speed are unsafe; the plan covers the rest.
      size_t first = 0;
      while (first < grid.size() && !gyroscopic_range(h, trip, payload, grid[first], grid[first], nullptr)) {
        safe[k][first] = 0;
        ++first;
      }
      if (first == grid.size()) continue;
      const auto eval = TripEvaluator::make(h, trip, payload, r.drum, cat.sheave, r.settings, r.evaluation, grid[first],
                                            grid.back(), table, &why, &failure);
      if (!eval) return fail(cat, advisory, why);
      // Below both limits is all a grid point needs to be shown: its run need not resolve
      // anything under them.
      const double floor = std::max(0.0, std::min(r.amplitude_warning_m, collision_limit - neighbour));
      for (size_t i = first; i < grid.size(); ++i) {
        const TripEvaluator::Outcome o = eval->run(grid[i], floor);
        ++env.trips;
        if (!o.ok) return fail(cat, advisory, o.message);
        if (!(o.max_m < r.amplitude_warning_m && o.max_m + neighbour < collision_limit)) safe[k][i] = 0;
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    SafeImbalance s;
    s.catenary = r.catenaries[k].catenary;
    for (size_t i = 0; i < grid.size(); ++i) {
      if (!safe[k][i]) continue;
      if (!s.ranges.empty() && i > 0 && safe[k][i - 1]) s.ranges.back().second = grid[i];
      else s.ranges.push_back({grid[i], grid[i]});
    }
    env.safe_imbalance.push_back(std::move(s));
  }
  env.ok = true;
  return env;
}

}  // namespace catenary::model
