#include "catenary/alarm/time_shift.h"

#include <initializer_list>
#include <optional>

namespace catenary::alarm {

namespace {

void shift(std::optional<double>& t_s, double offset_s) {
  if (t_s) *t_s += offset_s;
}

}  // namespace

AlarmState shifted(AlarmState s, double offset_s) {
  shift(s.since_s, offset_s);
  shift(s.shelved_until_s, offset_s);
  shift(s.updated_s, offset_s);
  shift(s.last_change_s, offset_s);
  return s;
}

AlarmTransition shifted(AlarmTransition t, double offset_s) {
  t.t_s += offset_s;
  shift(t.decided_t_s, offset_s);
  return t;
}

AlarmMarks shifted(AlarmMarks m, double offset_s) {
  shift(m.held_since_s, offset_s);
  return m;
}

EngineSnapshot shifted(EngineSnapshot snapshot, double offset_s) {
  for (AlarmRecord& r : snapshot.alarms) {
    r.state = shifted(std::move(r.state), offset_s);
    ConditionTracker& c = r.tracker;
    shift(c.pending_since_s, offset_s);
    shift(c.active_since_s, offset_s);
    shift(c.last_t_s, offset_s);
    shift(c.level_since_s, offset_s);
  }
  return snapshot;
}

std::optional<double> latest_time_s(const EngineSnapshot& snapshot) {
  std::optional<double> latest;
  for (const AlarmRecord& r : snapshot.alarms)
    for (const std::optional<double>& t : {r.tracker.last_t_s, r.state.updated_s, r.state.last_change_s})
      if (t && (!latest || *t > *latest)) latest = t;
  return latest;
}

}  // namespace catenary::alarm
