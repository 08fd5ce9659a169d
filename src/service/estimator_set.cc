#include "catenary/service/estimator_set.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "catenary/estimate/groove_rotation.h"

namespace catenary::service {

namespace {

using ingest::ChannelKind;

// A speed older than this (clock time) no longer tells the operating state.
constexpr double kRotationStaleS = 3.0;
// A measured transverse displacement older than this (clock time) is no longer current.
constexpr double kTransverseCurrentS = 10;
// One mean-tension sample for the fallback at most this often: the pressure blocks of the
// cylinders come at about the same times, and the fallback needs increasing times.
constexpr double kMeanTensionIntervalS = 0.05;
// A cylinder whose newest sample is older than this (against the one just pushed) is not
// part of a mean: the set must be current.
constexpr double kMeanTensionSpreadS = 0.5;

alarm::OperatingState from_estimator(estimate::OperatingState s) {
  switch (s) {
    case estimate::OperatingState::kStopped: return alarm::OperatingState::kStopped;
    case estimate::OperatingState::kAccelerating: return alarm::OperatingState::kAccelerating;
    case estimate::OperatingState::kSteady: return alarm::OperatingState::kSteady;
    case estimate::OperatingState::kDecelerating: return alarm::OperatingState::kDecelerating;
  }
  return alarm::OperatingState::kUnknown;
}

estimate::FallbackOptions fallback_options(const config::MonitorConfig& c) {
  estimate::FallbackOptions o;
  o.hoist = c.hoist.parameters;
  // Faster than the hoist can go, with a margin: a "ramp" integrating beyond is a load change.
  o.max_speed_m_per_s = 1.5 * c.hoist.standard_trip.cruise_speed_m_per_s;
  return o;
}

}  // namespace

const char* to_string(StateSource source) {
  switch (source) {
    case StateSource::kNone: return "none";
    case StateSource::kSpeed: return "speed";
    case StateSource::kFallback: return "fallback";
  }
  return "none";
}

alarm::OperatingState operating_state(const estimate::RotationState& r, double now_s) {
  if (!r.valid || now_s - r.t_s > kRotationStaleS) return alarm::OperatingState::kUnknown;
  return from_estimator(r.state);
}

EstimatorSet::EstimatorSet(const config::MonitorConfig& config)
    : config_(&config),
      rotation_(config.estimation.rotation),
      drum_harmonics_(config.estimation.harmonics),
      tension_(config.estimation.tension),
      end_stop_(static_cast<size_t>(config.hoist.rope_count()), config.estimation.end_stop),
      pressure_bins_(static_cast<size_t>(config.hoist.rope_count())),
      fallback_(fallback_options(config)) {
  const size_t n = static_cast<size_t>(config.hoist.rope_count());
  for (size_t k = 0; k < n; ++k) sheave_harmonics_.emplace_back(config.estimation.harmonics);
  estimates_.sheaves.resize(n);
  estimates_.measured_transverse_mm.assign(n, 0.0);
  estimates_.transverse_last_t_s.assign(n, std::nullopt);
  estimates_.transverse_current.assign(n, false);
  transverse_.resize(n);
}

void EstimatorSet::take_windows(EstimatorSet&& old) {
  const config::MonitorConfig* mine = config_;
  *this = std::move(old);
  config_ = mine;
}

void EstimatorSet::count(ingest::ChannelId channel, const estimate::PushResult& r) {
  if (r.refused == 0) return;
  estimates_.refused_samples += r.refused;
  estimates_.last_refusal = ingest::channel_name(channel) + ": " + r.reason;
}

// The mean rope tension P_A from every cylinder's newest pressure, for the fallback state.
void EstimatorSet::push_mean_tension(double t_s) {
  if (last_mean_tension_t_s_ && t_s < *last_mean_tension_t_s_ + kMeanTensionIntervalS) return;
  const auto p = tension_.latest_pressures_mpa();
  const auto times = tension_.latest_times_s();
  if (!p || !times) return;
  for (double t : *times)
    if (t_s - t > kMeanTensionSpreadS) return;
  const auto& cylinders = config_->estimation.tension.cylinders;
  double sum_n = 0;
  for (size_t k = 0; k < p->size(); ++k) sum_n += estimate::tension_from_pressure_n(cylinders[k], (*p)[k]);
  const double mean_n = sum_n / double(p->size());
  last_mean_tension_t_s_ = t_s;
  fallback_.push_mean_tension(t_s, 0, std::span<const double>(&mean_n, 1));
}

// The largest |y| over the harmonic window, kept as a monotonic deque (amortised O(1)).
void EstimatorSet::keep_transverse(size_t i, double t_s, double amplitude_mm) {
  auto& d = transverse_[i];
  while (!d.empty() && d.back().second <= amplitude_mm) d.pop_back();
  d.emplace_back(t_s, amplitude_mm);
  while (d.front().first < t_s - config_->estimation.harmonics.window_s) d.pop_front();
}

void EstimatorSet::push_run(ingest::ChannelId channel, double t0, double dt, const std::vector<double>& run) {
  const int k = channel.index;
  switch (channel.kind) {
    case ChannelKind::kWinderSpeed:
      count(channel, rotation_.push_speed(t0, dt, run));
      trips_.push_speed(t0, dt, run);
      break;
    case ChannelKind::kWinderPosition:
      count(channel, rotation_.push_position(t0, dt, run));
      trips_.push_position(t0, dt, run);
      break;
    case ChannelKind::kSheaveDeflection:
      count(channel, sheave_harmonics_[static_cast<size_t>(k - 1)].push(t0, dt, run));
      break;
    case ChannelKind::kDrumDeflection: count(channel, drum_harmonics_.push(t0, dt, run)); break;
    case ChannelKind::kEqualizerPressure:
      count(channel, tension_.push_pressure(static_cast<size_t>(k - 1), t0, dt, run));
      for (const auto& snapshot : pressure_bins_.push(static_cast<size_t>(k - 1), t0, dt, run))
        end_stop_.push(snapshot.t_s, snapshot.pressure_mpa);  // a refused one: out of order
      push_mean_tension(t0 + dt * double(run.size() - 1));
      break;
    case ChannelKind::kWinderPayload: estimates_.payload_kg = run.back(); break;
    case ChannelKind::kCatenaryTransverse: {
      const size_t i = static_cast<size_t>(k - 1);
      for (size_t j = 0; j < run.size(); ++j) keep_transverse(i, t0 + dt * double(j), std::abs(run[j]));
      estimates_.measured_transverse_mm[i] = transverse_[i].front().second;
      estimates_.transverse_last_t_s[i] = t0 + dt * double(run.size() - 1);
      break;
    }
  }
}

void EstimatorSet::feed(ingest::ChannelId channel, const ingest::ChannelBuffer& buffer, size_t new_samples,
                        const ingest::KindHealthOptions& range) {
  const auto& samples = buffer.samples();
  new_samples = std::min(new_samples, samples.size());
  const size_t first = samples.size() - new_samples;
  std::vector<double>& run = run_;  // reused: no allocation per block
  run.clear();
  double run_t0 = 0, run_dt = 0;
  auto flush = [&] {
    if (run.empty()) return;
    push_run(channel, run_t0, run_dt, run);
    run.clear();
  };
  for (size_t i = first; i < samples.size(); ++i) {
    const ingest::Sample& s = samples[i];
    if (!s.value || *s.value < range.min_value || *s.value > range.max_value) {
      flush();
      continue;
    }
    if (run.empty()) {
      run_t0 = s.t_s;
      run_dt = (i + 1 < samples.size()) ? samples[i + 1].t_s - s.t_s : run_dt;
    } else if (run.size() == 1) {
      run_dt = s.t_s - run_t0;
    }
    run.push_back(*s.value);
  }
  flush();
}

const Estimates& EstimatorSet::refresh(double now_s, const ingest::Ingestor& ingestor) {
  Estimates& e = estimates_;
  const model::HoistParameters& hoist = config_->hoist.parameters;
  const int n = config_->hoist.rope_count();
  e.t_s = now_s;
  e.rotation = rotation_.state();
  e.operating_state = operating_state(e.rotation, now_s);
  e.state_source = e.operating_state == alarm::OperatingState::kUnknown ? StateSource::kNone : StateSource::kSpeed;
  e.degraded.clear();
  for (size_t i = 0; i < e.transverse_current.size(); ++i)
    e.transverse_current[i] = e.transverse_last_t_s[i] && now_s - *e.transverse_last_t_s[i] < kTransverseCurrentS;

  for (int k = 1; k <= n; ++k)
    e.sheaves[static_cast<size_t>(k - 1)] = sheave_harmonics_[static_cast<size_t>(k - 1)].estimate(rotation_);
  e.drum = drum_harmonics_.estimate(rotation_);
  // Without a usable speed (or position) stream the rotation frequency comes from the
  // deflection spectrum itself (constant speed assumed over the window), and the estimates
  // say so (source "spectrum").
  e.spectrum_rotation_hz.reset();
  if (e.operating_state == alarm::OperatingState::kUnknown) {
    // The search goes to 1.5 times the standard trip's rotation frequency.
    const double max_hz =
        1.5 * config_->hoist.standard_trip.cruise_speed_m_per_s / (2 * std::numbers::pi * hoist.wheel_radius_m);
    const auto f = estimate::rotation_from_grooves(sheave_harmonics_, max_hz, spectrum_);
    if (f) {
      e.spectrum_rotation_hz = f;
      for (int k = 1; k <= n; ++k)
        e.sheaves[static_cast<size_t>(k - 1)] = sheave_harmonics_[static_cast<size_t>(k - 1)].estimate_at_rotation_hz(*f);
      e.drum = drum_harmonics_.estimate_at_rotation_hz(*f);
    }
    fallback_.push_spectrum_rotation(now_s, config_->estimation.harmonics.window_s, f);
  }
  // Without a current speed (or position) stream, the state comes from the fallback: a
  // missing helper stream may lower confidence, it never hides a hazard.
  e.fallback = fallback_.estimate(now_s);
  if (e.state_source == StateSource::kNone && e.fallback.valid) {
    e.operating_state = from_estimator(e.fallback.state);
    e.state_source = StateSource::kFallback;
    e.degraded = "no current speed stream: the state comes from the groove spectrum and the cylinder pressures (" +
                 std::string(estimate::to_string(e.fallback.confidence)) + " confidence: " + e.fallback.reason + ")";
  }
  // Trips: the speed or position stream's; the fallback's only while those are silent.
  e.completed_trips = trips_.take_completed();
  std::vector<estimate::Trip> fallback_trips = fallback_.take_completed_trips();
  if (trips_.phase(now_s) == estimate::TripPhase::kUnknown && e.completed_trips.empty())
    e.completed_trips = std::move(fallback_trips);
  e.trip_phase = trips_.phase(now_s);
  e.trip_in_progress = trips_.current();

  e.health = ingestor.health(config_->health, now_s);
  e.pressures_ok = true;
  for (const auto& h : e.health)
    if (h.channel.kind == ChannelKind::kEqualizerPressure && !h.valid) e.pressures_ok = false;
  e.tension = tension_.estimate();
  if (!e.pressures_ok) {
    // A faulty pressure sensor must not look like a cylinder that stopped equalising: the
    // end-stop window starts afresh once every cylinder reads healthy again.
    e.tension.valid = false;
    e.tension.reason = "a pressure sensor is faulty (see estimate/health)";
    end_stop_ = estimate::EndStopDetector(static_cast<size_t>(n), config_->estimation.end_stop);
  }
  e.equalisation = end_stop_.evaluate();
  if (e.payload_kg) {
    e.load = estimate::load_from_payload(hoist, *e.payload_kg);
  } else if (e.tension.valid && e.rotation.valid) {
    estimate::LoadStateEstimate l = estimate::load_from_tension(hoist, e.tension.total_tension_n, e.rotation.state);
    if (l.valid || !e.load.valid) e.load = l;  // keep the last decision while it cannot decide
  }

  if (e.tension.valid && e.spectrum_rotation_hz) {
    const double speed = 2 * std::numbers::pi * hoist.wheel_radius_m * *e.spectrum_rotation_hz;  // |c|
    e.modal = estimate::modal_state(hoist, e.tension, speed, *e.spectrum_rotation_hz,
                                    estimate::RotationSource::kSpectrum, e.sheaves, &e.drum);
  } else if (e.tension.valid && e.rotation.valid) {
    e.modal = estimate::modal_state(hoist, e.tension, e.rotation.speed_m_per_s, e.rotation.rotation_hz,
                                    e.rotation.source, e.sheaves, &e.drum);
  } else {
    e.modal = {};
    e.modal.reason = !e.tension.valid ? "no valid tension: " + e.tension.reason
                                      : "no valid rotation: " + e.rotation.reason;
  }
  return e;
}

}  // namespace catenary::service
