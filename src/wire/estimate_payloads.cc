#include "catenary/wire/estimate_payloads.h"

#include <algorithm>
#include <numbers>
#include <utility>

#include "catenary/wire/detail/json_writer.h"

namespace catenary::wire {

namespace {

using detail::JsonWriter;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

const char* load_name(model::Load load) { return load == model::Load::kFull ? "full" : "empty"; }

// A string, or null when null_if is true.
JsonWriter& string_or_null(JsonWriter& w, bool null_if, std::string_view text) {
  return null_if ? w.null() : w.string(text);
}

}  // namespace

// Every payload's members are written in the order nlohmann-json sorts them (json_writer.h).

std::string rotation_json(const estimate::RotationState& r, bool valid, const OperatingStateView& state) {
  JsonWriter w;
  w.object();
  w.key("accel_m_per_s2").number(r.accel_m_per_s2);
  string_or_null(w.key("degraded"), state.degraded.empty(), state.degraded);
  w.key("fallback");
  if (state.fallback) {
    const estimate::FallbackEstimate& f = *state.fallback;
    w.object();
    w.key("confidence").string(estimate::to_string(f.confidence));
    w.key("reason").string(f.reason);
    w.key("speed_m_per_s");
    if (f.speed_known) w.number(f.speed_m_per_s);
    else w.null();
    string_or_null(w.key("state"), !f.valid, estimate::to_string(f.state));
    w.key("valid").boolean(f.valid);
    w.end();
  } else {
    w.null();
  }
  w.key("reason").string(r.reason);
  w.key("rotation_hz").number(r.rotation_hz);
  w.key("source").string(estimate::to_string(r.source));
  w.key("speed_m_per_s").number(r.speed_m_per_s);
  w.key("state").string(state.state);
  w.key("state_source").string(state.source);
  w.key("t").number(r.t_s);
  w.key("valid").boolean(valid);
  w.end();
  return w.take();
}

std::string trip_json(const estimate::Trip& trip, const std::optional<model::Load>& load) {
  const char* direction = estimate::direction_name(trip.direction);
  JsonWriter w;
  w.object();
  w.key("accel_m_per_s2").number(trip.accel_m_per_s2);
  w.key("cruise_end_t").number(trip.cruise_end_t_s);
  w.key("cruise_speed_m_per_s").number(trip.cruise_speed_m_per_s);
  w.key("cruise_start_t").number(trip.cruise_start_t_s);
  w.key("decel_m_per_s2").number(trip.decel_m_per_s2);
  string_or_null(w.key("degraded"), !trip.degraded, trip.degraded ? *trip.degraded : std::string());
  string_or_null(w.key("direction"), !direction, direction ? direction : "");
  w.key("distance_m").number(trip.distance_m);
  w.key("end_t").number(trip.end_t_s);
  string_or_null(w.key("load"), !load, load ? load_name(*load) : "");
  w.key("peak_speed_m_per_s").number(trip.peak_speed_m_per_s);
  w.key("source").string(estimate::to_string(trip.source));
  w.key("start_t").number(trip.start_t_s);
  w.end();
  return w.take();
}

std::string transverse_json(double t_s, bool valid, double amplitude_mm, double window_s) {
  JsonWriter w;
  w.object();
  w.key("amplitude_mm");
  if (valid) w.number(amplitude_mm);
  else w.null();
  w.key("t").number(t_s);
  w.key("valid").boolean(valid);
  w.key("window_s").number(window_s);
  w.end();
  return w.take();
}

std::string groove_json(const estimate::HarmonicEstimate& e, double t_s, double limit_mm) {
  JsonWriter w;
  w.object();
  w.key("deflection_amplitude_mm");
  if (e.deflection.valid) w.number(e.deflection.amplitude_mm);
  else w.null();
  w.key("harmonics").array();
  for (const auto& h : e.harmonics) {
    w.object();
    w.key("amplitude_mm").number(h.amplitude_mm);
    w.key("n").integer(h.order);
    w.key("phase_deg").number(h.phase_rad * kRadToDeg);
    w.end();
  }
  w.end();
  w.key("limit_mm").number(limit_mm);
  w.key("reason").string(e.reason);
  w.key("residual_rms_mm").number(e.residual_rms_mm);
  w.key("rotation_hz").number(e.rotation_hz);
  w.key("samples").count(e.sample_count);
  w.key("source").string(estimate::to_string(e.angle_source));
  w.key("t").number(t_s);
  w.key("turns").number(e.turns);
  w.key("valid").boolean(e.valid);
  w.end();
  return w.take();
}

std::string tension_json(const estimate::TensionEstimate& tension, const estimate::LoadStateEstimate& load,
                         const estimate::EqualisationEstimate& equalisation) {
  JsonWriter w;
  w.object();
  w.key("band_covered_s").number(tension.band_covered_s);
  w.key("cylinders").array();
  for (size_t i = 0; i < equalisation.cylinders.size(); ++i) {
    const auto& c = equalisation.cylinders[i];
    w.object();
    w.key("correlation").number(c.correlation);
    w.key("cylinder").count(i + 1);
    w.key("decidable").boolean(c.decidable);
    w.key("elasticity").number(c.elasticity);
    w.key("stopped_equalising").boolean(c.stopped_equalising);
    w.end();
  }
  w.end();
  w.key("equalizer_reason").string(equalisation.reason);
  w.key("equalizer_valid").boolean(equalisation.valid);
  string_or_null(w.key("load"), !load.valid, load_name(load.load));
  w.key("load_source").string(estimate::to_string(load.source));
  w.key("mean_tension_n").number(tension.mean_tension_n);
  w.key("reason").string(tension.reason);
  w.key("ropes").array();
  for (size_t i = 0; i < tension.tension_n.size(); ++i) {
    w.object();
    w.key("imbalance").number(tension.imbalance[i]);
    w.key("imbalance_max").number(tension.imbalance_max[i]);
    w.key("imbalance_min").number(tension.imbalance_min[i]);
    w.key("rope").count(i + 1);
    w.key("tension_n").number(tension.tension_n[i]);
    w.end();
  }
  w.end();
  w.key("t").number(tension.t_s);
  w.key("valid").boolean(tension.valid);
  w.end();
  return w.take();
}

std::string modal_json(const estimate::ModalState& modal, const estimate::CatenaryModalState& cat, double t_s) {
  JsonWriter w;
  w.object();
  w.key("f_hz").array();
  for (double f : cat.natural_hz) w.number(f);
  w.end();
  w.key("modes").array();
  for (const auto& m : cat.modes) {
    w.object();
    w.key("drum_amplitude_mm").number(m.drum_amplitude_mm);
    w.key("excitation_hz").number(m.pair.excitation_hz);
    w.key("f_hz").number(m.pair.natural_hz);
    w.key("harmonic").integer(m.pair.harmonic);
    w.key("margin_pct").number(100 * m.pair.relative_margin);
    w.key("mode").integer(m.pair.mode);
    w.key("sheave_amplitude_mm").number(m.sheave_amplitude_mm);
    w.end();
  }
  w.end();
  w.key("rotation_hz").number(modal.rotation_hz);
  w.key("rotation_source").string(estimate::to_string(modal.rotation_source));
  w.key("speed_m_per_s").number(modal.speed_m_per_s);
  w.key("t").number(t_s);
  w.key("tension_n").number(cat.tension_n);
  w.key("valid").boolean(modal.valid);
  w.end();
  return w.take();
}

std::string health_json(const ingest::IngestCounters& c, const std::vector<HealthProblemLine>& problems, double t_s,
                        std::uint64_t predictions_applied, std::uint64_t alarm_transitions,
                        const EstimatorRefusals& refusals, const ClientDrops& dropped) {
  // The rejections counted, by name (sorted, as the library writes an object's members).
  std::vector<std::pair<std::string_view, std::uint64_t>> rejected;
  for (size_t r = 0; r < ingest::kRejectionCount; ++r)
    if (c.rejected[r]) rejected.emplace_back(ingest::rejection_name(static_cast<ingest::Rejection>(r)), c.rejected[r]);
  std::sort(rejected.begin(), rejected.end());
  JsonWriter w;
  w.object();
  w.key("accepted_messages").count(c.accepted_messages);
  w.key("accepted_samples").count(c.accepted_samples);
  w.key("alarm_transitions").count(alarm_transitions);
  w.key("dropped").object();
  w.key("inbox_full").count(dropped.inbox_full);
  w.key("oversize").count(dropped.oversize);
  w.end();
  string_or_null(w.key("last_refusal"), refusals.last.empty(), refusals.last);
  w.key("messages").count(c.messages);
  w.key("predictions_applied").count(predictions_applied);
  w.key("problems").array();
  for (const auto& p : problems) {
    w.object();
    w.key("channel").string(p.channel);
    w.key("problem").string(p.problem);
    w.end();
  }
  w.end();
  w.key("refused_samples").count(refusals.samples);
  w.key("rejected").object();
  for (const auto& [name, count] : rejected) w.key(name).count(count);
  w.end();
  w.key("seq_gaps").count(c.seq_gaps);
  w.key("t").number(t_s);
  w.key("time_gaps").count(c.time_gaps);
  w.end();
  return w.take();
}

}  // namespace catenary::wire
