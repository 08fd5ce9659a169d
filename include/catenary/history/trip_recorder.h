// The trip recorder: consumes what the pipeline publishes (wire::OutMessage, chosen by kind)
// and, when an event/trip message ends a trip, returns the trip's record: one row per rope
// from the estimates and predictions whose t lies in the trip (the cruise figures from those
// in its cruise), the grooves' harmonics at cruise, and the alarm transitions. No I/O, no
// clock: the messages' own times decide. Any rope count; a stream that is missing gives
// nullopt for what it carries, never 0.
//
// Topics read (paths below the prefix, payloads as docs/history.md "Inputs"):
//   kEstimate   estimate/tension, estimate/modal/catenary-<k>, estimate/groove/sheave-<k>,
//               estimate/groove/drum, estimate/transverse/catenary-<k>
//   kPrediction prediction/catenary-<k>, prediction/collision/catenary-<k>-<k+1>
//   kAlarmEvent event/alarm
//   kTrip       event/trip
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "catenary/history/trip_record.h"
#include "catenary/wire/message.h"

namespace catenary::history {

struct RecorderOptions {
  // A harmonic counts as present for the resonance margin above this amplitude (the daemon's
  // estimation.resonance_min_excitation_mm).
  double min_excitation_mm = 0.1;
  // Messages older than this before the newest one are forgotten (a trip longer than this is
  // recorded from its last max_buffer_s only).
  double max_buffer_s = 4 * 3600.0;
  std::string check() const;
};

struct RecorderCounters {
  std::uint64_t messages = 0;   // messages of a kind the recorder reads
  std::uint64_t ignored = 0;    // of other kinds or paths
  std::uint64_t bad = 0;        // payloads it could not read (last_problem() says why)
  std::uint64_t trips = 0;      // trips recorded
};

// Reads an event/trip payload; nullopt and `error` when a required field is missing or wrong.
std::optional<TripEvent> parse_trip_event(const std::string& payload, std::string* error);
// Reads an event/alarm payload.
std::optional<AlarmEventRecord> parse_alarm_event(const std::string& payload, std::string* error);

class TripRecorder {
 public:
  explicit TripRecorder(RecorderOptions options = {});

  // Takes one published message; returns the finished trip when it was the trip's event.
  std::optional<TripRecord> on_message(const wire::OutMessage& message);

  const RecorderCounters& counters() const { return counters_; }
  const std::string& last_problem() const { return last_problem_; }

 private:
  struct RopeSample {
    double t_s;
    int rope;
    std::optional<double> a, b, c, d;  // meaning by stream (see trip_recorder.cc)
  };
  struct GrooveSample {
    double t_s;
    std::string wheel;
    std::optional<double> deflection_mm, limit_mm;
    std::vector<HarmonicRecord> harmonics;
  };
  struct ScalarSample {
    double t_s;
    double value;
  };

  void read_estimate(const wire::OutMessage& m);
  void read_prediction(const wire::OutMessage& m);
  TripRecord finish(const TripEvent& trip);
  void forget_before(double t_s);
  void bad(const std::string& path, const std::string& why);

  RecorderOptions options_;
  RecorderCounters counters_;
  std::string last_problem_;
  double newest_t_s_ = 0;
  std::deque<RopeSample> tension_;      // a = b, b = b_min, c = b_max, d = tension_n
  std::deque<ScalarSample> mean_tension_;
  std::deque<RopeSample> modal_;        // a = f1, b = f2, c = smallest margin (present harmonics)
  std::deque<GrooveSample> grooves_;
  std::deque<RopeSample> predicted_;    // a = max_amplitude_mm
  std::deque<RopeSample> measured_;     // a = amplitude_mm
  std::deque<ScalarSample> clear_spacing_;
  std::deque<AlarmEventRecord> alarms_;
};

}  // namespace catenary::history
