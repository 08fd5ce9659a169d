#include "catenary/wire/estimate_payloads.h"

#include <numbers>

#include "catenary/json/text.h"

namespace catenary::wire {

namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

json number(double v) { return catenary::json::number_or_null(v); }

}  // namespace

json rotation_json(const estimate::RotationState& r, bool valid, const OperatingStateView& state) {
  json fallback;
  if (state.fallback) {
    const estimate::FallbackEstimate& f = *state.fallback;
    fallback = {{"valid", f.valid},
                {"state", f.valid ? json(estimate::to_string(f.state)) : json()},
                {"speed_m_per_s", f.speed_known ? number(f.speed_m_per_s) : json()},
                {"confidence", estimate::to_string(f.confidence)},
                {"reason", f.reason}};
  }
  return {{"t", number(r.t_s)},
          {"valid", valid},
          {"reason", r.reason},
          {"source", estimate::to_string(r.source)},
          {"speed_m_per_s", number(r.speed_m_per_s)},
          {"accel_m_per_s2", number(r.accel_m_per_s2)},
          {"rotation_hz", number(r.rotation_hz)},
          {"state", state.state},
          {"state_source", state.source},
          {"degraded", state.degraded.empty() ? json() : json(state.degraded)},
          {"fallback", fallback}};
}

json trip_json(const estimate::Trip& trip, const std::optional<model::Load>& load) {
  auto optional = [](const std::optional<double>& v) { return v ? number(*v) : json(); };
  const char* direction = estimate::direction_name(trip.direction);
  return {{"start_t", number(trip.start_t_s)},
          {"end_t", number(trip.end_t_s)},
          {"cruise_start_t", optional(trip.cruise_start_t_s)},
          {"cruise_end_t", optional(trip.cruise_end_t_s)},
          {"direction", direction ? json(direction) : json()},
          {"load", load ? json(*load == model::Load::kFull ? "full" : "empty") : json()},
          {"cruise_speed_m_per_s", number(trip.cruise_speed_m_per_s)},
          {"peak_speed_m_per_s", number(trip.peak_speed_m_per_s)},
          {"accel_m_per_s2", optional(trip.accel_m_per_s2)},
          {"decel_m_per_s2", optional(trip.decel_m_per_s2)},
          {"distance_m", number(trip.distance_m)},
          {"source", estimate::to_string(trip.source)},
          {"degraded", trip.degraded ? json(*trip.degraded) : json()}};
}

json transverse_json(double t_s, bool valid, double amplitude_mm, double window_s) {
  return {{"t", number(t_s)}, {"valid", valid}, {"amplitude_mm", valid ? number(amplitude_mm) : json()},
          {"window_s", number(window_s)}};
}

json groove_json(const estimate::HarmonicEstimate& e, double t_s, double limit_mm) {
  json list = json::array();
  for (const auto& h : e.harmonics)
    list.push_back({{"n", h.order}, {"amplitude_mm", number(h.amplitude_mm)},
                    {"phase_deg", number(h.phase_rad * kRadToDeg)}});
  return {{"valid", e.valid},
          {"reason", e.reason},
          {"source", estimate::to_string(e.angle_source)},
          {"deflection_amplitude_mm", e.deflection.valid ? number(e.deflection.amplitude_mm) : json()},
          {"rotation_hz", number(e.rotation_hz)},
          {"turns", number(e.turns)},
          {"residual_rms_mm", number(e.residual_rms_mm)},
          {"samples", e.sample_count},
          {"harmonics", list},
          {"t", number(t_s)},
          {"limit_mm", number(limit_mm)}};
}

json tension_json(const estimate::TensionEstimate& tension, const estimate::LoadStateEstimate& load,
                  const estimate::EqualisationEstimate& equalisation) {
  json ropes = json::array();
  for (size_t i = 0; i < tension.tension_n.size(); ++i) {
    ropes.push_back({{"rope", i + 1}, {"tension_n", number(tension.tension_n[i])},
                     {"imbalance", number(tension.imbalance[i])},
                     {"imbalance_min", number(tension.imbalance_min[i])},
                     {"imbalance_max", number(tension.imbalance_max[i])}});
  }
  json cylinders = json::array();
  for (size_t i = 0; i < equalisation.cylinders.size(); ++i) {
    const auto& c = equalisation.cylinders[i];
    cylinders.push_back({{"cylinder", i + 1}, {"decidable", c.decidable},
                         {"stopped_equalising", c.stopped_equalising},
                         {"elasticity", number(c.elasticity)}, {"correlation", number(c.correlation)}});
  }
  return {{"t", number(tension.t_s)},
          {"valid", tension.valid},
          {"reason", tension.reason},
          {"mean_tension_n", number(tension.mean_tension_n)},
          {"band_covered_s", number(tension.band_covered_s)},
          {"ropes", ropes},
          {"load", load.valid ? json(load.load == model::Load::kFull ? "full" : "empty") : json()},
          {"load_source", estimate::to_string(load.source)},
          {"equalizer_valid", equalisation.valid},
          {"equalizer_reason", equalisation.reason},
          {"cylinders", cylinders}};
}

json modal_json(const estimate::ModalState& modal, const estimate::CatenaryModalState& cat, double t_s) {
  json modes = json::array();
  for (const auto& m : cat.modes) {
    modes.push_back({{"mode", m.pair.mode}, {"f_hz", number(m.pair.natural_hz)},
                     {"harmonic", m.pair.harmonic}, {"excitation_hz", number(m.pair.excitation_hz)},
                     {"margin_pct", number(100 * m.pair.relative_margin)},
                     {"sheave_amplitude_mm", m.sheave_amplitude_mm ? number(*m.sheave_amplitude_mm) : json()},
                     {"drum_amplitude_mm", m.drum_amplitude_mm ? number(*m.drum_amplitude_mm) : json()}});
  }
  return {{"t", number(t_s)},
          {"valid", modal.valid},
          {"tension_n", number(cat.tension_n)},
          {"rotation_source", estimate::to_string(modal.rotation_source)},
          {"speed_m_per_s", number(modal.speed_m_per_s)},
          {"rotation_hz", number(modal.rotation_hz)},
          {"f_hz", cat.natural_hz},
          {"modes", modes}};
}

json health_json(const ingest::IngestCounters& c, const std::vector<HealthProblemLine>& problems, double t_s,
                 std::uint64_t predictions_applied, std::uint64_t alarm_transitions,
                 const EstimatorRefusals& refusals, const ClientDrops& dropped) {
  json rejected = json::object();
  for (size_t r = 0; r < ingest::kRejectionCount; ++r)
    if (c.rejected[r]) rejected[ingest::rejection_name(static_cast<ingest::Rejection>(r))] = c.rejected[r];
  json list = json::array();
  for (const auto& p : problems) list.push_back({{"channel", p.channel}, {"problem", p.problem}});
  return {{"t", number(t_s)},
          {"messages", c.messages},
          {"accepted_messages", c.accepted_messages},
          {"accepted_samples", c.accepted_samples},
          {"rejected", rejected},
          {"seq_gaps", c.seq_gaps},
          {"time_gaps", c.time_gaps},
          {"problems", list},
          {"predictions_applied", predictions_applied},
          {"alarm_transitions", alarm_transitions},
          {"refused_samples", refusals.samples},
          {"last_refusal", refusals.last.empty() ? json() : json(refusals.last)},
          {"dropped", {{"oversize", dropped.oversize}, {"inbox_full", dropped.inbox_full}}}};
}

}  // namespace catenary::wire
