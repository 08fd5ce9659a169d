// A synthesis scenario: one hoist, its trips, its sensors as a gateway sends them, and the
// faults to inject. Plain data, read from JSON by scenario_reader.h (docs/scenarios.md).
// Units are in the names; deflections in mm and pressures in MPa as on the wire.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "catenary/config/hoist_file.h"
#include "catenary/ingest/channel.h"
#include "catenary/model/hoist.h"

namespace catenary::synth {

struct HarmonicSpec {
  int order = 1;
  double amplitude_mm = 0;
  double phase_deg = 0;
};

// One trip; unset fields take the hoist's standard trip (direction: the one the conveyance
// can take from where it is, descending from the top stop, ascending from the bottom).
struct TripSpec {
  std::optional<model::Load> load;
  std::optional<model::TripDirection> direction;
  std::optional<double> cruise_speed_m_per_s;
  std::optional<double> distance_m;
};

// A stream sent in blocks of block_s at rate_hz (samples per block = round(rate * block)).
struct StreamSpec {
  bool enabled = true;
  double rate_hz = 0;
  double block_s = 0;
};

struct DeflectionSpec {
  StreamSpec stream{true, 500, 0.1};
  double noise_mm = 0.05;             // white noise sigma
  double spike_rate_per_min = 1;      // Poisson rate of single-sample spikes, per channel
  double spike_mm = 20;               // spike amplitude (sign seeded)
};

struct EqualizerSpec {
  StreamSpec stream{true, 50, 0.2};
  double area_m2 = 0.0201;            // effective piston area per cylinder
  double offset_n = 0;                // p = (T - offset) / area
  double noise_mpa = 0.02;            // hydraulic noise sigma
  std::vector<double> imbalance;      // b_k0, one per rope; empty: all 1
  // A slow drift of the shares across trips: trip i (0-based) runs on b_k0 + i * d_k before
  // the normalisation to mean 1 (a rest takes the next trip's). Empty: no drift.
  std::vector<double> drift_per_trip;
  double fluctuation = 0.015;         // amplitude of the slow fluctuation of each b_k
  int fluctuation_components = 3;     // seeded sinusoids per rope
  double fluctuation_min_period_s = 20;
  double fluctuation_max_period_s = 120;
};

struct TransverseSpec {
  StreamSpec stream{false, 25, 0.2};
  int mode_count = 16;
  double time_step_s = 1e-3;
  double damping_ratio = 0;
  double noise_mm = 0.5;  // a video gauge's resolution; never exactly still
};

enum class FaultKind { kStop, kStuck, kEndStop, kMalformed, kDuplicate, kGap, kOutOfRange };
const char* fault_name(FaultKind kind);  // "stop", "stuck", "end_stop", ...

struct FaultSpec {
  FaultKind kind = FaultKind::kStop;
  ingest::ChannelId channel;
  double start_s = 0;   // event time relative to the scenario start; a block is affected
  double end_s = 0;     // when its first sample's time lies in [start_s, end_s)
  double fraction = 0.2;         // malformed, duplicate: share of the window's messages
  double value = 1e6;            // out_of_range: the absurd value
  double drift_per_s = 0.002;    // end_stop: drift of the held pressure, MPa/s
};

struct Scenario {
  std::string name;
  std::string statement;
  std::string expect_json;            // the `expect` object as compact JSON ("" when absent)
  config::HoistDescription hoist;
  std::string topic_prefix;           // e.g. "catenary/yaoqiao/main"
  double start_epoch_s = 1765650000.0;
  std::uint64_t seed = 1;

  double rest_before_first_s = 10;
  double rest_between_s = 20;
  double rest_after_last_s = 10;
  std::vector<TripSpec> trips;        // at least one

  std::vector<std::vector<HarmonicSpec>> sheaves;  // one per rope (k = index + 1)
  std::vector<HarmonicSpec> drum;
  DeflectionSpec deflection;
  EqualizerSpec equalizer;
  StreamSpec speed{true, 20, 0.1};
  StreamSpec position{true, 20, 0.1};
  bool payload = true;                // in/winder/payload once per trip
  TransverseSpec transverse;

  double latency_min_ms = 5;          // gateway latency: log t = t0 + block + latency
  double latency_max_ms = 30;

  std::vector<FaultSpec> faults;
};

}  // namespace catenary::synth
