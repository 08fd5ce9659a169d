// The synthesis core: a scenario in, the messages a site gateway would send out, in time
// order. Pure: no files, no clock; the same scenario (and seed) gives the same bytes.
#pragma once

#include <string>
#include <vector>

#include "catenary/ingest/channel.h"
#include "catenary/model/speed_profile.h"
#include "catenary/synth/scenario.h"

namespace catenary::synth {

// One message of the log, with what the generator did to it (for tests; not written).
struct SynthRecord {
  double receive_time_s = 0;  // the log's t: t0 + block duration + gateway latency
  std::string topic;          // full topic
  std::string payload;
  ingest::ChannelId channel;
  bool malformed = false;     // replaced by a bad payload (fault `malformed`)
  bool duplicate = false;     // the second copy of a message (fault `duplicate`)
};

// One trip placed on the scenario's time line (seconds from the scenario start).
struct PlannedTrip {
  double start_s = 0, end_s = 0;
  model::TripProfile profile;
  model::Load load = model::Load::kEmpty;
  double payload_kg = 0;
  double start_depth_m = 0;    // conveyance depth below the top stop when it starts
  double start_travel_m = 0;   // integrated rope travel s at its start
  model::SpeedProfile speed = model::SpeedProfile::constant(0.0, 1.0);  // from its start
};

struct Plan {
  std::vector<PlannedTrip> trips;
  double duration_s = 0;
};

// The time line of the scenario's trips: rest, trip, rest, trip, ..., rest. Empty trips and
// a message when a trip would leave the shaft (depth outside [0, hoisting height]).
Plan plan_trips(const Scenario& scenario, std::string* error);

// The kinematics at scenario time t: rope speed (m/s, + descending), dc/dt, integrated
// rope travel s (m) and depth (m below the top stop), and the trip in progress or last begun.
struct Kinematics {
  double speed_m_per_s = 0, accel_m_per_s2 = 0, travel_m = 0, depth_m = 0;
  double payload_kg = 0;
  int trip = -1;  // index of the trip under way, -1 at rest
};
Kinematics kinematics_at(const Scenario& scenario, const Plan& plan, double t_s);

struct GenerateResult {
  bool ok = false;
  std::string message;              // why not ok
  std::vector<SynthRecord> records; // sorted by receive_time_s (stable)
  Plan plan;
};

// Generates the whole log of the scenario. Fails (a result, not an exception) when the
// trips do not fit the shaft or the transverse simulation fails.
GenerateResult generate(const Scenario& scenario);

}  // namespace catenary::synth
