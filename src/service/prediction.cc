#include "catenary/service/prediction.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "catenary/model/band_samples.h"
#include "catenary/model/natural_frequencies.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"

namespace catenary::service {

namespace {

std::vector<int> orders_present(const PredictionRequest& r, const CatenaryPredictionInput& cat) {
  std::vector<int> orders;
  for (const auto& h : cat.sheave) orders.push_back(h.order);
  for (const auto& h : r.drum) orders.push_back(h.order);
  return orders;
}

model::FastTripSettings fast_settings(const PredictionRequest& r) {
  model::FastTripSettings fs;
  fs.mode_count = r.settings.mode_count;
  fs.damping_ratio = r.settings.damping_ratio;
  fs.output_position = r.settings.output_position;
  fs.newmark_time_step_s = r.settings.time_step_s;
  fs.ramps = r.ramps;
  return fs;
}

std::string label(int catenary, double b) { return "catenary " + std::to_string(catenary) + "# at b = " + std::to_string(b); }

// One maximum over a band of one trip.
struct BandWorst {
  bool ok = true;
  std::string message;
  double amplitude_m = -1, b = 1, time_s = 0;
  model::TripPhase phase = model::TripPhase::kCruise;
  int runs = 0;
};

void offer(BandWorst& w, double amplitude, double b, double t, model::TripPhase phase) {
  if (amplitude > w.amplitude_m) w.amplitude_m = amplitude, w.b = b, w.time_s = t, w.phase = phase;
}

// The band by the full Newmark trip: where the fast trip has no modes (a band next to the
// critical speed, where the gyroscopic number grows without bound).
BandWorst newmark_band(const PredictionRequest& r, const PredictionTrip& t, const CatenaryPredictionInput& cat,
                       const std::vector<double>& samples, std::optional<double>* dominant) {
  BandWorst w;
  model::CatenaryCase cc;
  cc.hoist = r.hoist;
  cc.trip = t.trip;
  cc.speed = model::SpeedProfile::trapezoidal(t.trip);
  cc.payload_kg = t.payload_kg;
  cc.drum = model::GrooveExcitation(r.drum);
  cc.sheave = model::GrooveExcitation(cat.sheave);
  model::SimulationSettings st = r.settings;
  st.record_series = false;
  for (double b : samples) {
    cc.imbalance = b;
    const model::SimulationResult s = model::simulate_trip(cc, st);
    ++w.runs;
    if (!s.ok) {
      w.ok = false;
      w.message = label(cat.catenary, b) + ": " + s.message;
      return w;
    }
    if (s.max_abs_displacement_m > w.amplitude_m) *dominant = s.dominant_frequency_hz;
    offer(w, s.max_abs_displacement_m, b, s.time_of_max_s, model::TripPhase::kCruise);
  }
  return w;
}

}  // namespace

const char* to_string(TripProfileSource source) {
  switch (source) {
    case TripProfileSource::kStandard: return "standard";
    case TripProfileSource::kObserved: return "observed";
    case TripProfileSource::kCurrent: return "current";
  }
  return "standard";
}

model::EnvelopeRequest advisory_envelope_request(const PredictionRequest& r) {
  const AdvisoryRequest& a = *r.advisory;
  model::EnvelopeRequest e;
  e.hoist = r.hoist;
  e.clear_spacing_m = a.clear_spacing_m;
  e.distance_m = a.shape.distance_m;
  e.acceleration_m_per_s2 = a.shape.acceleration_m_per_s2;
  e.deceleration_m_per_s2 = a.shape.deceleration_m_per_s2;
  e.direction = a.shape.direction;
  e.creep_speed_m_per_s = a.creep_speed_m_per_s;
  e.max_speed_m_per_s = a.max_speed_m_per_s;
  e.speed_step_m_per_s = a.speed_step_m_per_s;
  e.drum = model::GrooveExcitation(r.drum);
  for (const CatenaryPredictionInput& c : r.catenaries)
    e.catenaries.push_back({c.catenary, std::min(c.imbalance_min, c.imbalance_max),
                            std::max(c.imbalance_min, c.imbalance_max), model::GrooveExcitation(c.sheave)});
  e.collision_warning_fraction = a.collision_warning_fraction;
  e.amplitude_warning_m = a.amplitude_warning_m;
  e.band_points = r.band_points;
  e.advisory_speed_m_per_s = a.present_speed_m_per_s;
  e.advisory_b_from = a.b_from;
  e.advisory_b_to = a.b_to;
  e.advisory_b_step = a.b_step;
  e.settings = fast_settings(r);
  return e;
}

std::vector<PredictionTrip> prediction_trips(const PredictionRequest& r) {
  if (!r.trips.empty()) return r.trips;
  return {PredictionTrip{r.trip, r.payload_kg, "", TripProfileSource::kStandard, std::nullopt}};
}

std::vector<double> band_samples(const PredictionRequest& r, const CatenaryPredictionInput& cat, size_t trip_index) {
  const std::vector<PredictionTrip> trips = prediction_trips(r);
  const PredictionTrip& t = trips.at(std::min(trip_index, trips.size() - 1));
  return model::band_samples(r.hoist, t.trip, t.payload_kg, cat.imbalance_min, cat.imbalance_max, r.band_points,
                             orders_present(r, cat));
}

PredictionResult predict(const PredictionRequest& r) {
  PredictionResult result;
  result.sequence = r.sequence;
  result.t_s = r.t_s;
  result.ok = true;
  const std::vector<PredictionTrip> trips = prediction_trips(r);
  const model::FastTripSettings fs = fast_settings(r);

  // One mode table for every band and trip of the request (the modes depend on the
  // gyroscopic number only); a band at the critical speed fails on its own below.
  double eps_lo = 0, eps_hi = 0;
  for (const PredictionTrip& t : trips)
    for (const CatenaryPredictionInput& cat : r.catenaries) {
      const double lo = std::min(cat.imbalance_min, cat.imbalance_max), hi = std::max(cat.imbalance_min, cat.imbalance_max);
      if (auto range = model::gyroscopic_range(r.hoist, t.trip, t.payload_kg, lo, hi, nullptr)) {
        eps_lo = std::min(eps_lo, range->first);
        eps_hi = std::max(eps_hi, range->second);
      }
    }
  std::shared_ptr<const model::ModeTable> table;
  if (fs.validate().empty()) table = model::shared_mode_table(fs, eps_lo, eps_hi, nullptr);

  for (const CatenaryPredictionInput& cat : r.catenaries) {
    CatenaryPrediction out;
    out.catenary = cat.catenary;
    out.ok = true;
    const model::GrooveExcitation drum(r.drum), sheave(cat.sheave);
    BandWorst best;
    // The worst trip's plan (or, without one, its Newmark dominant frequency): its cruise's
    // dominant frequency is taken once, after every trip.
    std::optional<model::TripPlan> best_plan;
    std::optional<double> best_dominant;
    for (size_t i = 0; i < trips.size() && out.ok; ++i) {
      const PredictionTrip& t = trips[i];
      const std::vector<double> samples = band_samples(r, cat, i);
      std::string why;
      model::PlanFailure failure = model::PlanFailure::kNone;
      auto plan = model::TripPlan::make(r.hoist, t.trip, t.payload_kg, drum, sheave, fs, samples.front(),
                                        samples.back(), &why, table, &failure);
      BandWorst w;
      std::optional<double> dominant;
      if (!plan && failure == model::PlanFailure::kNoModes) {
        w = newmark_band(r, t, cat, samples, &dominant);
      } else if (!plan) {
        w.ok = false;
        w.message = "catenary " + std::to_string(cat.catenary) + "#: " + why;
      } else {
        // The likeliest worst first; then each run needs resolving only what could beat
        // the worst so far of this catenary (over this trip's band and the trips before).
        for (double b : model::worst_first(samples, r.hoist, t.trip, t.payload_kg, orders_present(r, cat))) {
          const model::FastTripResult f = plan->run(b, false, std::max({0.0, w.amplitude_m, best.amplitude_m}));
          ++w.runs;
          if (!f.ok) {
            w.ok = false;
            w.message = label(cat.catenary, b) + ": " + f.message;
            break;
          }
          offer(w, f.max_abs_displacement_m, b, f.time_of_max_s, f.phase_of_max);
        }
      }
      out.runs += w.runs;
      if (!w.ok) {
        out.ok = false;
        out.message = w.message;
        break;
      }
      if (w.amplitude_m > best.amplitude_m) {
        best = w;
        out.trip_index = static_cast<int>(i);
        best_plan = std::move(plan);
        best_dominant = dominant;
      }
    }
    if (out.ok) {
      // The dominant frequency of the worst trip's cruise: one spectrum, for it alone.
      out.dominant_hz = best_plan ? best_plan->dominant_frequency_hz(best.b) : best_dominant;
      const PredictionTrip& t = trips[size_t(out.trip_index)];
      out.max_amplitude_m = best.amplitude_m;
      out.imbalance_at_max = best.b;
      out.time_of_max_s = best.time_s;
      out.phase_of_max = best.phase;
      out.trip = t.trip;
      out.payload_kg = t.payload_kg;
      out.trip_name = t.name;
      out.f1_hz_at_max = model::exact_natural_frequency_hz(
          1, best.b * model::cruise_mean_tension_n(r.hoist, t.trip, t.payload_kg), model::top_speed_m_per_s(t.trip),
          r.hoist.main_rope_density_kg_per_m, r.hoist.catenary_length_m);
    } else {
      result.ok = false;
      result.message = out.message;
    }
    result.catenaries.push_back(out);
  }
  // The advisory reuses the model's envelope (model/speed_envelope.h): the same fast trip
  // over every cruise speed of the grid and both loads.
  if (r.advisory) result.advisory = model::speed_envelope(advisory_envelope_request(r));
  return result;
}

}  // namespace catenary::service
