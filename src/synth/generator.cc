#include "catenary/synth/generator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <fmt/format.h>

#include "catenary/model/simulation.h"
#include "catenary/model/tension.h"
#include "catenary/wire/payload_encoder.h"
#include "catenary/wire/topics.h"

namespace catenary::synth {

namespace {

using ingest::ChannelId;
using ingest::ChannelKind;
constexpr double kPi = std::numbers::pi;

// A small, portable PRNG (splitmix64) so that the log is byte-identical on every platform:
// the standard distributions are implementation-defined, these are not.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by Box-Muller (both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2 * kPi * u2);
  }

 private:
  std::uint64_t state_;
  // The second value of the last pair (a flag and a value, not std::optional: GCC 12 warns
  // falsely that an optional's value may be used uninitialized once this is inlined).
  bool has_spare_ = false;
  double spare_ = 0;
};

// One independent stream per (seed, channel, purpose): adding a channel or a fault does not
// change the numbers of the others.
std::uint64_t stream_seed(std::uint64_t seed, const std::string& name, const char* purpose) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (char c : name + "/" + purpose) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  Rng mix(seed ^ h);
  return mix.next();
}

double deflection_mm(const std::vector<HarmonicSpec>& harmonics, double theta_rad) {
  double e = 0;
  for (const HarmonicSpec& h : harmonics)
    e += h.amplitude_mm * std::sin(h.order * theta_rad + h.phase_deg * kPi / 180);
  return e;
}

model::GrooveExcitation excitation(const std::vector<HarmonicSpec>& harmonics, double theta0_rad) {
  std::vector<model::Harmonic> out;
  for (const HarmonicSpec& h : harmonics)
    out.push_back({h.order, h.amplitude_mm * 1e-3, h.phase_deg * kPi / 180 + h.order * theta0_rad});
  return model::GrooveExcitation(out);
}

// The imbalance factors: b_k(t) = b_k0 + i d_k + sum_j A sin(2 pi t / P_j + phi_j), i the trip
// under way (during a rest the next one), A = fluctuation / components, then scaled so that
// sum_k b_k / n = 1.
class Imbalance {
 public:
  Imbalance(const Scenario& s) : base_(s.equalizer.imbalance), drift_(s.equalizer.drift_per_trip) {
    drift_.resize(base_.size(), 0.0);
    Rng rng(stream_seed(s.seed, "equalizer", "fluctuation"));
    const EqualizerSpec& e = s.equalizer;
    const int m = e.fluctuation_components;
    for (size_t k = 0; k < base_.size(); ++k) {
      std::vector<Component> list;
      for (int j = 0; j < m; ++j) {
        const double period = rng.uniform(e.fluctuation_min_period_s, e.fluctuation_max_period_s);
        list.push_back({e.fluctuation / m, 2 * kPi / period, rng.uniform(0, 2 * kPi)});
      }
      components_.push_back(list);
    }
  }
  // The drifted shares of trip i as given, b_k0 + i d_k, without the fluctuation (the
  // transverse simulation runs on them, as it ran on b_k0 before drifts existed).
  std::vector<double> base(int trip) const {
    std::vector<double> b(base_);
    for (size_t k = 0; k < b.size(); ++k) b[k] += trip * drift_[k];
    return b;
  }
  std::vector<double> at(double t_s, int trip) const {
    std::vector<double> b(base_);
    for (size_t k = 0; k < b.size(); ++k) {
      b[k] += trip * drift_[k];
      for (const Component& c : components_[k]) b[k] += c.amplitude * std::sin(c.omega * t_s + c.phase);
    }
    normalise(b);
    return b;
  }

 private:
  static void normalise(std::vector<double>& b) {
    double sum = 0;
    for (double v : b) sum += v;
    for (double& v : b) v *= static_cast<double>(b.size()) / sum;
  }
  struct Component {
    double amplitude, omega, phase;
  };
  std::vector<double> base_;
  std::vector<double> drift_;
  std::vector<std::vector<Component>> components_;
};

// The trip whose shares hold at scenario time t: the one under way, during a rest the next
// one, after the last the last.
int share_trip(const Plan& plan, double t_s) {
  for (size_t i = 0; i < plan.trips.size(); ++i)
    if (t_s < plan.trips[i].end_s) return static_cast<int>(i);
  return static_cast<int>(plan.trips.size()) - 1;
}

std::string fmt6(double v) { return fmt::format("{:.6f}", v); }

// A bad payload in place of `block` (fault `malformed`), chosen by `rng`: broken JSON, NaN as
// text, NaN bare, a time as a string, samples as a string. Each one decode_payload refuses.
std::string malformed_payload(const ingest::SampleBlock& block, const std::string& good, Rng& rng) {
  const std::string t0 = fmt6(block.t0_s);
  const std::string seq = block.seq ? ", \"seq\": " + std::to_string(*block.seq) : "";
  const std::string dt = fmt::format("{:.9g}", block.dt_s);
  switch (rng.next() % 5) {
    case 0: return good.substr(0, good.size() / 2);  // torn JSON
    case 1: return "{\"t0\": " + t0 + ", \"dt\": " + dt + ", \"v\": [\"NaN\"]" + seq + "}";
    case 2: return "{\"t0\": " + t0 + ", \"dt\": " + dt + ", \"v\": [NaN, NaN]" + seq + "}";
    case 3: return "{\"t0\": \"" + t0 + "\", \"dt\": " + dt + ", \"v\": [0.0]" + seq + "}";
    default: return "{\"t0\": " + t0 + ", \"dt\": " + dt + ", \"v\": \"0.0\"" + seq + "}";
  }
}

bool in_window(const FaultSpec& f, double t_rel) { return t_rel >= f.start_s && t_rel < f.end_s; }

// Emits the blocks of one channel, applying its faults. `value(t_rel)` gives the clean
// value of a sample at scenario time t_rel (called once per sample, in time order).
template <typename ValueFn>
void emit_stream(const Scenario& s, double duration_s, const ChannelId& id, const StreamSpec& stream,
                 ValueFn&& value, std::vector<SynthRecord>& out) {
  const std::string name = ingest::channel_name(id);
  std::vector<const FaultSpec*> faults;
  for (const FaultSpec& f : s.faults)
    if (f.channel == id) faults.push_back(&f);
  Rng latency(stream_seed(s.seed, name, "latency"));
  Rng fault_rng(stream_seed(s.seed, name, "faults"));
  const std::string topic = s.topic_prefix + "/" + wire::input_path(id);
  const long per_block = std::lround(stream.rate_hz * stream.block_s);
  const double dt = 1.0 / stream.rate_hz;
  const long blocks = static_cast<long>(std::floor(duration_s / stream.block_s + 1e-9));
  std::optional<double> last_value;        // the last value sent (for `stuck`)
  std::vector<std::optional<double>> end_stop_hold(faults.size());
  for (long b = 0; b < blocks; ++b) {
    const long first = b * per_block;
    const double t0_rel = static_cast<double>(first) * dt;
    ingest::SampleBlock block;
    block.t0_s = s.start_epoch_s + t0_rel;
    block.dt_s = dt;
    block.seq = static_cast<std::uint64_t>(b);
    block.values.reserve(static_cast<size_t>(per_block));
    for (long i = 0; i < per_block; ++i) {
      const double t = static_cast<double>(first + i) * dt;
      double v = value(t);
      for (size_t j = 0; j < faults.size(); ++j) {
        const FaultSpec& f = *faults[j];
        if (f.kind == FaultKind::kEndStop) {
          if (in_window(f, t)) {
            if (!end_stop_hold[j]) end_stop_hold[j] = v;
            v = *end_stop_hold[j] + f.drift_per_s * (t - f.start_s) +
                s.equalizer.noise_mpa * fault_rng.normal();
          }
        }
      }
      block.values.push_back(v);
    }
    bool drop = false, malformed = false, duplicate = false;
    for (const FaultSpec* f : faults) {
      if (!in_window(*f, t0_rel)) continue;
      switch (f->kind) {
        case FaultKind::kStop:
        case FaultKind::kGap: drop = true; break;
        case FaultKind::kStuck:
          if (!last_value) last_value = block.values.front();
          for (auto& v : block.values) v = last_value;
          break;
        case FaultKind::kOutOfRange:
          for (auto& v : block.values) v = f->value;
          break;
        case FaultKind::kMalformed: malformed = fault_rng.uniform() < f->fraction; break;
        case FaultKind::kDuplicate: duplicate = fault_rng.uniform() < f->fraction; break;
        case FaultKind::kEndStop: break;
      }
    }
    const double lat = latency.uniform(s.latency_min_ms, s.latency_max_ms) * 1e-3;
    if (drop) continue;
    last_value = block.values.back();
    SynthRecord r;
    r.receive_time_s = block.t0_s + static_cast<double>(per_block) * dt + lat;
    r.topic = topic;
    r.channel = id;
    r.payload = wire::encode_payload(block).value_or("");
    if (malformed) {
      r.payload = malformed_payload(block, r.payload, fault_rng);
      r.malformed = true;
    }
    out.push_back(r);
    if (duplicate) {
      r.receive_time_s += 1e-3;
      r.duplicate = true;
      out.push_back(r);
    }
  }
}

}  // namespace

Plan plan_trips(const Scenario& s, std::string* error) {
  Plan plan;
  const model::HoistParameters& h = s.hoist.parameters;
  double t = s.rest_before_first_s, depth = 0, travel = 0;
  for (size_t i = 0; i < s.trips.size(); ++i) {
    const TripSpec& spec = s.trips[i];
    PlannedTrip p;
    p.profile = s.hoist.standard_trip;
    if (spec.cruise_speed_m_per_s) p.profile.cruise_speed_m_per_s = *spec.cruise_speed_m_per_s;
    if (spec.distance_m) p.profile.distance_m = *spec.distance_m;
    p.profile.direction = spec.direction.value_or(depth < 0.5 * h.hoisting_height_m
                                                      ? model::TripDirection::kDescending
                                                      : model::TripDirection::kAscending);
    const double sign = p.profile.direction == model::TripDirection::kDescending ? 1 : -1;
    const double end_depth = depth + sign * p.profile.distance_m;
    if (end_depth < -1e-6 || end_depth > h.hoisting_height_m + 1e-6) {
      if (error) {
        *error = fmt::format(
            "/trips/{}: the conveyance is {:.1f} m below its top stop; a {} trip of {:.1f} m would end at "
            "{:.1f} m, outside the shaft [0, {:.1f}] m",
            i, depth, sign > 0 ? "descending" : "ascending", p.profile.distance_m, end_depth, h.hoisting_height_m);
      }
      return {};
    }
    p.load = spec.load.value_or(s.hoist.standard_load);
    p.payload_kg = model::payload_kg(h, p.load);
    p.speed = model::SpeedProfile::trapezoidal(p.profile);
    p.start_s = t;
    p.end_s = t + p.speed.duration_s();
    p.start_depth_m = depth;
    p.start_travel_m = travel;
    travel += sign * p.profile.distance_m;
    depth = end_depth;
    t = p.end_s + (i + 1 < s.trips.size() ? s.rest_between_s : s.rest_after_last_s);
    plan.trips.push_back(p);
  }
  plan.duration_s = t;
  return plan;
}

Kinematics kinematics_at(const Scenario&, const Plan& plan, double t) {
  Kinematics k;
  if (plan.trips.empty()) return k;
  const PlannedTrip* last = nullptr;
  for (const PlannedTrip& p : plan.trips) {
    if (p.start_s <= t) last = &p;
  }
  // Payload: that of the trip under way, or of the next one during a rest.
  k.payload_kg = plan.trips.back().payload_kg;
  for (const PlannedTrip& p : plan.trips) {
    if (t < p.end_s) {
      k.payload_kg = p.payload_kg;
      break;
    }
  }
  if (!last) return k;
  if (t < last->end_s) {
    const model::KinematicState st = last->speed.at(t - last->start_s);
    k.speed_m_per_s = st.speed_m_per_s;
    k.accel_m_per_s2 = st.accel_m_per_s2;
    k.travel_m = last->start_travel_m + st.position_m;
    k.depth_m = last->start_depth_m + st.position_m;
    k.trip = static_cast<int>(last - plan.trips.data());
  } else {
    const double pos = last->speed.at(last->speed.end_s()).position_m;
    k.travel_m = last->start_travel_m + pos;
    k.depth_m = last->start_depth_m + pos;
  }
  return k;
}

GenerateResult generate(const Scenario& s) {
  GenerateResult result;
  std::string error;
  result.plan = plan_trips(s, &error);
  if (result.plan.trips.empty()) {
    result.message = error.empty() ? "no trips" : error;
    return result;
  }
  const Plan& plan = result.plan;
  const model::HoistParameters& h = s.hoist.parameters;
  const int n = s.hoist.rope_count();
  const double R = h.wheel_radius_m;
  std::vector<SynthRecord>& out = result.records;
  auto kin = [&](double t) { return kinematics_at(s, plan, t); };

  // Winder speed and position.
  if (s.speed.enabled)
    emit_stream(s, plan.duration_s, {ChannelKind::kWinderSpeed, 0}, s.speed,
                [&](double t) { return kin(t).speed_m_per_s; }, out);
  if (s.position.enabled)
    emit_stream(s, plan.duration_s, {ChannelKind::kWinderPosition, 0}, s.position,
                [&](double t) { return kin(t).depth_m; }, out);

  // Groove deflections: e(theta) + white noise + the odd spike, theta = s / R.
  auto deflection_stream = [&](ChannelId id, const std::vector<HarmonicSpec>& harmonics) {
    Rng noise(stream_seed(s.seed, ingest::channel_name(id), "noise"));
    const DeflectionSpec& d = s.deflection;
    const double spike_p = d.spike_rate_per_min / 60.0 / d.stream.rate_hz;
    emit_stream(s, plan.duration_s, id, d.stream, [&](double t) {
      double e = deflection_mm(harmonics, kin(t).travel_m / R) + d.noise_mm * noise.normal();
      if (spike_p > 0 && noise.uniform() < spike_p) e += (noise.uniform() < 0.5 ? -1 : 1) * d.spike_mm;
      return e;
    }, out);
  };
  for (int k = 1; k <= n; ++k)
    deflection_stream({ChannelKind::kSheaveDeflection, k}, s.sheaves[static_cast<size_t>(k - 1)]);
  deflection_stream({ChannelKind::kDrumDeflection, 0}, s.drum);

  // Equalizer pressures: p_k = (b_k(t) P_A(t) - offset) / area / 1e6 + noise.
  if (s.equalizer.stream.enabled) {
    const Imbalance imbalance(s);
    for (int k = 1; k <= n; ++k) {
      const ChannelId id{ChannelKind::kEqualizerPressure, k};
      Rng noise(stream_seed(s.seed, ingest::channel_name(id), "noise"));
      emit_stream(s, plan.duration_s, id, s.equalizer.stream, [&](double t) {
        const Kinematics km = kin(t);
        const double pa = model::mean_rope_tension_n(h, km.payload_kg, h.hanging_length_at_top_m + km.depth_m,
                                                     -km.accel_m_per_s2);
        const double tension = imbalance.at(t, share_trip(plan, t))[static_cast<size_t>(k - 1)] * pa;
        return (tension - s.equalizer.offset_n) / s.equalizer.area_m2 / 1e6 +
               s.equalizer.noise_mpa * noise.normal();
      }, out);
    }
  }

  // Payload: one single-sample message a second before each trip starts.
  if (s.payload) {
    const ChannelId id{ChannelKind::kWinderPayload, 0};
    Rng latency(stream_seed(s.seed, ingest::channel_name(id), "latency"));
    for (size_t i = 0; i < plan.trips.size(); ++i) {
      const PlannedTrip& p = plan.trips[i];
      const double t_rel = std::max(0.0, p.start_s - 1.0);
      bool drop = false;
      for (const FaultSpec& f : s.faults)
        if (f.channel == id && (f.kind == FaultKind::kStop || f.kind == FaultKind::kGap) && in_window(f, t_rel)) drop = true;
      const double lat = latency.uniform(s.latency_min_ms, s.latency_max_ms) * 1e-3;
      if (drop) continue;
      ingest::SampleBlock block{s.start_epoch_s + t_rel, 0, {p.payload_kg}, static_cast<std::uint64_t>(i)};
      SynthRecord r;
      r.receive_time_s = block.t0_s + lat;
      r.topic = s.topic_prefix + "/" + wire::input_path(id);
      r.payload = wire::encode_payload(block).value_or("");
      r.channel = id;
      out.push_back(r);
    }
  }

  // Transverse midspan displacement y(L/2, t) of each catenary from the model, 0 at rest.
  if (s.transverse.stream.enabled) {
    model::SimulationSettings settings;
    settings.mode_count = s.transverse.mode_count;
    settings.time_step_s = s.transverse.time_step_s;
    settings.damping_ratio = s.transverse.damping_ratio;
    const Imbalance imbalance(s);
    for (int k = 1; k <= n; ++k) {
      std::vector<model::SimulationSeries> series;
      for (const PlannedTrip& p : plan.trips) {
        const int trip = static_cast<int>(&p - plan.trips.data());
        model::CatenaryCase c;
        c.hoist = h;
        c.trip = p.profile;
        c.speed = p.speed;
        c.imbalance = imbalance.base(trip)[static_cast<size_t>(k - 1)];
        c.payload_kg = p.payload_kg;
        c.drum = excitation(s.drum, p.start_travel_m / R);
        c.sheave = excitation(s.sheaves[static_cast<size_t>(k - 1)], p.start_travel_m / R);
        model::SimulationResult r = model::simulate_trip(c, settings);
        if (!r.ok) {
          result.message = "catenary " + std::to_string(k) + ": " + r.message;
          result.records.clear();
          return result;
        }
        series.push_back(std::move(r.series));
      }
      const ChannelId id{ChannelKind::kCatenaryTransverse, k};
      Rng noise(stream_seed(s.seed, ingest::channel_name(id), "noise"));
      emit_stream(s, plan.duration_s, id, s.transverse.stream, [&](double t) {
        const int trip = kin(t).trip;
        double y = 0;
        if (trip >= 0) {
          const auto& ys = series[static_cast<size_t>(trip)].y_m;
          const double rel = t - plan.trips[static_cast<size_t>(trip)].start_s;
          const auto i = static_cast<size_t>(std::clamp<long>(std::lround(rel / settings.time_step_s), 0,
                                                               static_cast<long>(ys.size()) - 1));
          if (!ys.empty()) y = ys[i] * 1e3;
        }
        return y + s.transverse.noise_mm * noise.normal();
      }, out);
    }
  }

  std::stable_sort(out.begin(), out.end(), [](const SynthRecord& a, const SynthRecord& b) {
    return a.receive_time_s < b.receive_time_s;
  });
  result.ok = true;
  return result;
}

}  // namespace catenary::synth
