// Test support for the history: trips made by hand with known figures.
#pragma once

#include <string>

#include "catenary/history/trip_record.h"

namespace catenary::history::testing {

// Trip number i of a hoist with `ropes` ropes: 100 s apart, rope k's b = 1 + slope_k * i
// where slope_k = (k == drifting ? -0.01 : 0.01 / (ropes - 1)), tension 130 kN * b, f1 1.4 Hz,
// harmonics n = 1, 2 on every sheave and the drum, one alarm transition during the trip.
// "<prefix><k>" (appending: GCC 12 warns falsely about `"literal" + std::string&&`, -Wrestrict).
inline std::string numbered(const char* prefix, int k) { return std::string(prefix).append(std::to_string(k)); }

inline TripRecord make_trip(int i, int ropes = 4, int drifting = 3) {
  TripRecord r;
  r.trip.start_t_s = 1765650000.0 + 100.0 * i;
  r.trip.end_t_s = r.trip.start_t_s + 80;
  r.trip.cruise_start_t_s = r.trip.start_t_s + 12;
  r.trip.cruise_end_t_s = r.trip.end_t_s - 12;
  r.trip.direction = i % 2 ? "up" : "down";
  r.trip.load = "empty";
  r.trip.cruise_speed_m_per_s = 9.47;
  r.trip.accel_m_per_s2 = 0.75;
  r.trip.decel_m_per_s2 = 0.75;
  r.trip.distance_m = 670;
  r.trip.source = "speed";
  r.mean_tension_n = 129500;
  r.clear_spacing_mm = 350;
  for (int k = 1; k <= ropes; ++k) {
    const double slope = k == drifting ? -0.01 : 0.01 / (ropes - 1);
    RopeRecord p;
    p.rope = k;
    p.b_mean = 1 + slope * i;
    p.b_min = *p.b_mean - 0.02;
    p.b_max = *p.b_mean + 0.02;
    p.tension_mean_n = 129500 * *p.b_mean;
    p.f1_hz = 1.4;
    p.f2_hz = 2.8;
    p.resonance_margin_pct = 5;
    p.predicted_max_mm = 20.0 + i;
    r.ropes.push_back(p);
    r.wheels.push_back({numbered("sheave-", k), 1.5, 2.0});
    r.harmonics.push_back({numbered("sheave-", k), 1, 0.5, 0.0});
    r.harmonics.push_back({numbered("sheave-", k), 2, 1.0 + 0.01 * i, 30.0});
  }
  r.wheels.push_back({"drum", 0.5, 2.0});
  r.harmonics.push_back({"drum", 1, 0.4, 0.0});
  AlarmEventRecord a;
  a.event_id = static_cast<std::uint64_t>(1000 + i);
  a.t_s = r.trip.start_t_s + 40;
  a.type = "imbalance";
  a.subject = numbered("rope-", drifting);
  a.from = "normal";
  a.to = "unack_active";
  a.cause = "condition";
  a.severity = "warning";
  a.value = 8;
  a.limit = 7.5;
  a.unit = std::string("%");  // not = "%": GCC 12's false -Wrestrict again, as numbered()'s
  a.message = "test";
  r.alarms.push_back(a);
  return r;
}

}  // namespace catenary::history::testing
