// One trip of the winder as the history keeps it (docs/history.md, "Schema"): the trip as the
// pipeline reported it, one row per rope, the grooves' harmonics at cruise and the alarm
// transitions. Plain data; units in the names; nullopt where a stream was missing (never 0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace catenary::history {

// The payload of event/trip (the pipeline's trip finder), epoch seconds.
struct TripEvent {
  double start_t_s = 0;
  double end_t_s = 0;
  std::optional<double> cruise_start_t_s, cruise_end_t_s;
  std::optional<std::string> direction;  // "up" | "down"
  std::optional<std::string> load;       // "empty" | "full"
  std::optional<double> cruise_speed_m_per_s, accel_m_per_s2, decel_m_per_s2, distance_m;
  std::string source;                    // "speed" | "position" | "spectrum"
  std::optional<std::string> degraded;   // why the trip's figures are less certain
};

struct RopeRecord {
  int rope = 0;                                   // k, 1-based
  std::optional<double> b_mean;                   // mean imbalance factor b_k over the trip
  std::optional<double> b_min, b_max;             // extremes of the estimator's band over the trip
  std::optional<double> tension_mean_n;           // mean T_k at cruise
  std::optional<double> f1_hz, f2_hz;             // mean natural frequencies at cruise
  std::optional<double> resonance_margin_pct;     // smallest |f_n - m f_rot|/(m f_rot) at cruise, present harmonics
  std::optional<double> predicted_max_mm;         // largest predicted midspan amplitude during the trip
  std::optional<double> measured_max_mm;          // largest measured |y(L/2)| (null without a transverse stream)
};

// A head sheave ("sheave-<k>") or the drum ("drum"), at cruise.
struct WheelRecord {
  std::string wheel;
  std::optional<double> deflection_mm;  // half the robust peak-to-peak, mean at cruise
  std::optional<double> limit_mm;       // the groove deflection limit published with it
};

struct HarmonicRecord {
  std::string wheel;                 // as WheelRecord::wheel
  int order = 0;                     // n of a_n sin(n theta + phi_n)
  double amplitude_mm = 0;           // mean a_n at cruise
  std::optional<double> phase_deg;   // circular mean of phi_n at cruise
};

// One alarm transition (event/alarm).
struct AlarmEventRecord {
  // The event's identity, its deduplication key (docs/interface.md, "Event identity"):
  // (installation_id, run, event_id). A replay's events have no origin: "" and 0.
  std::string installation_id;
  std::int64_t run = 0;
  std::uint64_t event_id = 0;
  double t_s = 0;
  std::string type, subject;         // the alarm: "<type>/<subject>"
  std::string from, to;              // ISA states
  std::string cause;                 // condition, ack, shelve, ...
  std::string severity;
  std::optional<double> value, limit;
  std::string unit, message;
  bool raised() const { return to == "unack_active" && cause == "condition" && from != "unack_active"; }
};

struct TripRecord {
  std::int64_t id = 0;                      // assigned by the store (increasing)
  TripEvent trip;
  std::optional<double> mean_tension_n;     // P_A at cruise: mean tension per rope
  std::optional<double> clear_spacing_mm;   // from prediction/collision, for the collision limit
  std::vector<RopeRecord> ropes;            // ascending rope
  std::vector<WheelRecord> wheels;          // sheaves ascending, then the drum
  std::vector<HarmonicRecord> harmonics;
  std::vector<AlarmEventRecord> alarms;          // transitions with t in [start, end]
  std::vector<AlarmEventRecord> alarms_before;   // transitions since the previous trip's end
};

}  // namespace catenary::history
