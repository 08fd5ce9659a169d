#include "schema.h"

namespace catenary::history::schema {

const std::vector<std::string>& migrations() {
  static const std::vector<std::string> steps = {
      // 0 -> 1: trips, ropes, groove harmonics, alarm transitions, baseline, settings.
      R"sql(
CREATE TABLE trips (
  id INTEGER PRIMARY KEY,
  start_t REAL NOT NULL,
  end_t REAL NOT NULL,
  cruise_start_t REAL,
  cruise_end_t REAL,
  direction TEXT,
  load TEXT,
  cruise_speed_m_per_s REAL,
  accel_m_per_s2 REAL,
  decel_m_per_s2 REAL,
  distance_m REAL,
  mean_tension_n REAL
);
CREATE INDEX trips_end_t ON trips(end_t);
CREATE TABLE trip_ropes (
  trip_id INTEGER NOT NULL REFERENCES trips(id) ON DELETE CASCADE,
  rope INTEGER NOT NULL,
  b_mean REAL,
  b_min REAL,
  b_max REAL,
  tension_mean_n REAL,
  f1_hz REAL,
  f2_hz REAL,
  resonance_margin_pct REAL,
  predicted_max_mm REAL,
  PRIMARY KEY (trip_id, rope)
);
CREATE TABLE trip_harmonics (
  trip_id INTEGER NOT NULL REFERENCES trips(id) ON DELETE CASCADE,
  wheel TEXT NOT NULL,
  harmonic INTEGER NOT NULL,
  amplitude_mm REAL NOT NULL,
  phase_deg REAL,
  PRIMARY KEY (trip_id, wheel, harmonic)
);
CREATE TABLE alarm_events (
  event_id INTEGER PRIMARY KEY,
  trip_id INTEGER REFERENCES trips(id) ON DELETE SET NULL,
  t REAL NOT NULL,
  type TEXT NOT NULL,
  subject TEXT NOT NULL,
  from_state TEXT,
  to_state TEXT,
  cause TEXT,
  severity TEXT,
  value REAL,
  limit_value REAL,
  unit TEXT,
  message TEXT
);
CREATE INDEX alarm_events_t ON alarm_events(t);
CREATE TABLE baseline (
  trip_id INTEGER PRIMARY KEY REFERENCES trips(id) ON DELETE CASCADE,
  marked_t REAL NOT NULL,
  marked_by TEXT
);
CREATE TABLE settings (
  key TEXT PRIMARY KEY,
  value
);
)sql",
      // 1 -> 2: the trip's source and degradation, the collision limit, the measured
      // transverse amplitude, the grooves' deflection, where a baseline mark came from.
      R"sql(
ALTER TABLE trips ADD COLUMN source TEXT;
ALTER TABLE trips ADD COLUMN degraded TEXT;
ALTER TABLE trips ADD COLUMN clear_spacing_mm REAL;
ALTER TABLE trip_ropes ADD COLUMN measured_max_mm REAL;
CREATE TABLE trip_wheels (
  trip_id INTEGER NOT NULL REFERENCES trips(id) ON DELETE CASCADE,
  wheel TEXT NOT NULL,
  deflection_mm REAL,
  limit_mm REAL,
  PRIMARY KEY (trip_id, wheel)
);
ALTER TABLE baseline ADD COLUMN source TEXT NOT NULL DEFAULT 'command';
)sql",
      // 2 -> 3: an alarm transition is keyed by its event identity, (installation_id, run,
      // event_id), not by the id alone: a new state directory counts from 1 again, and its
      // events were dropped as duplicates of the old one's. SQLite cannot change a primary
      // key in place: the table is rebuilt, the old rows keyed ('', 0, event_id).
      R"sql(
CREATE TABLE alarm_events_v3 (
  installation_id TEXT NOT NULL DEFAULT '',
  run INTEGER NOT NULL DEFAULT 0,
  event_id INTEGER NOT NULL,
  trip_id INTEGER REFERENCES trips(id) ON DELETE SET NULL,
  t REAL NOT NULL,
  type TEXT NOT NULL,
  subject TEXT NOT NULL,
  from_state TEXT,
  to_state TEXT,
  cause TEXT,
  severity TEXT,
  value REAL,
  limit_value REAL,
  unit TEXT,
  message TEXT,
  PRIMARY KEY (installation_id, run, event_id)
);
INSERT INTO alarm_events_v3 (installation_id, run, event_id, trip_id, t, type, subject, from_state, to_state, cause,
                             severity, value, limit_value, unit, message)
  SELECT '', 0, event_id, trip_id, t, type, subject, from_state, to_state, cause, severity, value, limit_value, unit,
         message FROM alarm_events;
DROP TABLE alarm_events;
ALTER TABLE alarm_events_v3 RENAME TO alarm_events;
CREATE INDEX alarm_events_t ON alarm_events(t);
)sql",
  };
  return steps;
}

}  // namespace catenary::history::schema
