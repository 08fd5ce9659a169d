// The baseline fingerprint (docs/history.md, "Baseline"): the mean of the baseline trips per
// rope and per groove harmonic, and every trip compared against it. The fingerprint and the
// comparison are pure; the command adapter reads cmd/history/baseline and marks trips in the
// store.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "catenary/history/trip_record.h"

namespace catenary::history {

class Store;

struct RopeFingerprint {
  std::optional<double> b_mean, tension_mean_n, f1_hz, resonance_margin_pct, predicted_max_mm;
};

struct Fingerprint {
  std::vector<std::int64_t> trips;                         // the baseline trips' ids
  std::map<int, RopeFingerprint> ropes;                    // by rope
  std::map<std::pair<std::string, int>, double> harmonics; // (wheel, n) -> mean a_n, mm
  bool empty() const { return trips.empty(); }
};

// Means over the trips of each figure that is present (a figure missing from every trip stays
// nullopt).
Fingerprint fingerprint(const std::vector<TripRecord>& baseline_trips);

// trip - fingerprint, per rope (nullopt where either side lacks the figure).
struct RopeDifference {
  int rope = 0;
  std::optional<double> b, tension_n, tension_pct, f1_hz, resonance_margin_pct, predicted_max_mm;
};
struct HarmonicDifference {
  std::string wheel;
  int order = 0;
  double amplitude_mm = 0;   // trip - baseline
};
struct Comparison {
  std::int64_t trip_id = 0;
  std::vector<RopeDifference> ropes;
  std::vector<HarmonicDifference> harmonics;
};
Comparison compare(const TripRecord& trip, const Fingerprint& baseline);

// cmd/history/baseline: {"from_trip": id, "to_trip": id, "by": "name"} replaces the baseline
// by the stored trips from..to (to_trip defaults to from_trip; "by" defaults to "operator").
// Returns the reply for event/command: {"command": "history/baseline", "t", "ok": true,
// "trips": [ids], "from_trip", "to_trip", "by"} or {"command", "t", "ok": false, "reason"}.
std::string baseline_command(Store& store, std::string_view payload, double now_s);

}  // namespace catenary::history
