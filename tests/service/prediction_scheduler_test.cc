#include "catenary/service/prediction_scheduler.h"

#include <gtest/gtest.h>

#include "hoist_configs.h"

namespace catenary::service {
namespace {

constexpr double kT0 = 1765650000.0;

// Records what is submitted; finishes a run only when told.
class RecordingPredictor final : public Predictor {
 public:
  void submit(PredictionRequest r) override {
    submitted.push_back(r);
    running = true;
  }
  std::optional<PredictionResult> take() override {
    if (!finished) return std::nullopt;
    auto r = std::move(finished);
    finished.reset();
    return r;
  }
  bool busy() const override { return running; }
  void finish() {
    running = false;
    PredictionResult r;
    r.sequence = submitted.back().sequence;
    r.t_s = submitted.back().t_s;
    r.ok = true;
    finished = r;
  }
  std::vector<PredictionRequest> submitted;
  std::optional<PredictionResult> finished;
  bool running = false;
};

Estimates valid_estimates(const config::MonitorConfig& c, double b_min, double b_max) {
  Estimates e;
  e.state_source = StateSource::kSpeed;  // the winder's speed stream is current
  const size_t n = size_t(c.hoist.rope_count());
  e.tension.valid = true;
  e.tension.imbalance_min.assign(n, b_min);
  e.tension.imbalance_max.assign(n, b_max);
  e.sheaves.resize(n);
  for (auto& s : e.sheaves) {
    s.valid = true;
    s.harmonics = {{1, 0.5, 0.0}, {2, 4.53, 1.0}, {3, 0.01, 0.0}};
  }
  return e;
}

TEST(PredictionScheduler, RequestCarriesEveryRopesBandAndThePresentHarmonics) {
  const config::MonitorConfig c = testing::second_hoist_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  ASSERT_TRUE(s.schedule(valid_estimates(c, 0.93, 1.04), kT0));
  ASSERT_EQ(predictor.submitted.size(), 1u);
  const PredictionRequest& r = predictor.submitted[0];
  EXPECT_EQ(r.sequence, 1u);
  ASSERT_EQ(r.catenaries.size(), 6u);
  for (int k = 1; k <= 6; ++k) {
    const auto& cat = r.catenaries[size_t(k - 1)];
    EXPECT_EQ(cat.catenary, k);
    EXPECT_EQ(cat.imbalance_min, 0.93);
    EXPECT_EQ(cat.imbalance_max, 1.04);
    // 0.01 mm is below min_harmonic_mm (0.05): left out; the others in metres.
    ASSERT_EQ(cat.sheave.size(), 2u);
    EXPECT_DOUBLE_EQ(cat.sheave[1].amplitude_m, 4.53e-3);
  }
  EXPECT_EQ(r.hoist.main_rope_count, 6);
  EXPECT_EQ(r.settings.mode_count, c.prediction.mode_count);
}

TEST(PredictionScheduler, RunsAfterTheIntervalOrEarlierWhenTheBandMoved) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  const auto& p = c.prediction;
  ASSERT_TRUE(s.schedule(valid_estimates(c, 0.95, 1.02), kT0));
  EXPECT_FALSE(s.schedule(valid_estimates(c, 0.80, 1.02), kT0 + 1));  // busy
  predictor.finish();
  const auto taken = s.take(kT0);
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->sequence, 1u);
  const PredictionResult* latest = s.latest();
  EXPECT_EQ(latest ? latest->sequence : 0u, 1u);
  // The same state: not before the interval.
  EXPECT_FALSE(s.schedule(valid_estimates(c, 0.95, 1.02), kT0 + p.interval_s - 1));
  // A band edge moved by more than imbalance_change, but before min_interval_s: not yet.
  const double moved = 0.95 - 2 * p.imbalance_change;
  EXPECT_FALSE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s / 2));
  // ... after it: at once.
  ASSERT_TRUE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s + 1));
  ASSERT_EQ(predictor.submitted.size(), 2u);
  EXPECT_EQ(predictor.submitted[1].sequence, 2u);
  predictor.finish();
  s.take(kT0);
  // An unchanged state runs again after the interval.
  EXPECT_TRUE(s.schedule(valid_estimates(c, moved, 1.02), kT0 + p.min_interval_s + 1 + p.interval_s));
}

TEST(PredictionScheduler, NothingRunsWithoutAValidTensionOrGrooves) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  Estimates e = valid_estimates(c, 0.95, 1.02);
  e.tension.valid = false;
  EXPECT_FALSE(s.schedule(e, kT0));
  e = valid_estimates(c, 0.95, 1.02);
  e.sheaves[2].valid = false;
  EXPECT_FALSE(s.schedule(e, kT0));
  EXPECT_TRUE(predictor.submitted.empty());
  EXPECT_FALSE(s.last_submit_s());
}

// A completed trip as the trip detector reports it: ramps of accel m/s^2, cruise at c.
estimate::Trip seen_trip(double t_end_s, double c_m_per_s, double accel, double distance_m, model::TripDirection d) {
  estimate::Trip t;
  t.end_t_s = t_end_s;
  t.start_t_s = t_end_s - distance_m / c_m_per_s - c_m_per_s / accel;
  t.cruise_start_t_s = t.start_t_s + c_m_per_s / accel;
  t.cruise_end_t_s = t_end_s - c_m_per_s / accel;
  t.direction = d;
  t.cruise_speed_m_per_s = t.peak_speed_m_per_s = c_m_per_s;
  t.accel_m_per_s2 = t.decel_m_per_s2 = accel;
  t.distance_m = distance_m;
  return t;
}

TEST(PredictionScheduler, PredictsTheStandardTripUntilATripIsSeen) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  ASSERT_TRUE(s.schedule(valid_estimates(c, 0.95, 1.02), kT0));
  const PredictionRequest& r = predictor.submitted.at(0);
  ASSERT_EQ(r.trips.size(), 1u);
  EXPECT_EQ(r.trips[0].source, TripProfileSource::kStandard);
  EXPECT_EQ(r.trips[0].trip.cruise_speed_m_per_s, c.hoist.standard_trip.cruise_speed_m_per_s);
  EXPECT_EQ(r.trips[0].name, "standard");
}

// The trips run replace the standard one: distinct profiles only, newest first, at most
// trip_profiles trips back, each with the load state at its end; and a new set of trips
// makes the model rerun at once (after min_interval_s), so that slowing down is seen.
void check_follows_the_trips_run(const config::MonitorConfig& c) {
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  const double full = c.hoist.standard_trip.cruise_speed_m_per_s, slow = 0.6 * full;
  const double d = c.hoist.standard_trip.distance_m;
  Estimates e = valid_estimates(c, 0.95, 1.02);
  e.load.valid = true;
  e.load.load = model::Load::kFull;
  e.completed_trips = {seen_trip(kT0 - 100, full, 0.7, d, model::TripDirection::kDescending)};
  ASSERT_TRUE(s.schedule(e, kT0));
  {
    const PredictionRequest& r = predictor.submitted.back();
    ASSERT_EQ(r.trips.size(), 1u);
    EXPECT_EQ(r.trips[0].source, TripProfileSource::kObserved);
    EXPECT_DOUBLE_EQ(r.trips[0].trip.cruise_speed_m_per_s, full);
    EXPECT_DOUBLE_EQ(r.trips[0].trip.acceleration_m_per_s2, 0.7);
    EXPECT_EQ(r.trips[0].load, model::Load::kFull);
    EXPECT_DOUBLE_EQ(r.trips[0].payload_kg, c.hoist.parameters.payload_mass_kg);
  }
  predictor.finish();
  s.take(kT0);
  // The driver slows down: one trip at 60 % and one that the sensors cannot tell from it.
  e.completed_trips = {seen_trip(kT0 + 50, slow, 0.7, d, model::TripDirection::kAscending),
                       seen_trip(kT0 + 100, slow + 0.02, 0.7, d, model::TripDirection::kAscending)};
  ASSERT_TRUE(s.schedule(e, kT0 + c.prediction.min_interval_s + 1));
  {
    const PredictionRequest& r = predictor.submitted.back();
    ASSERT_EQ(r.trips.size(), 2u);  // the two slow ones are one profile
    EXPECT_NEAR(r.trips[0].trip.cruise_speed_m_per_s, slow + 0.02, 1e-12);  // newest first
    EXPECT_EQ(r.trips[0].trip.direction, model::TripDirection::kAscending);
    EXPECT_DOUBLE_EQ(r.trips[1].trip.cruise_speed_m_per_s, full);
  }
  predictor.finish();
  s.take(kT0);
  // After trip_profiles slow trips the full-speed one is no longer predicted.
  e.completed_trips.clear();
  for (int i = 0; i < c.prediction.trip_profiles; ++i)
    e.completed_trips.push_back(seen_trip(kT0 + 200 + i, slow, 0.7, d, model::TripDirection::kAscending));
  ASSERT_TRUE(s.schedule(e, kT0 + 2 * c.prediction.min_interval_s + 2));
  const PredictionRequest& r = predictor.submitted.back();
  ASSERT_EQ(r.trips.size(), 1u);
  EXPECT_DOUBLE_EQ(r.trips[0].trip.cruise_speed_m_per_s, slow);
}

TEST(PredictionScheduler, FollowsTheTripsActuallyRun) { check_follows_the_trips_run(testing::paper_monitor_config()); }
TEST(PredictionScheduler, FollowsTheTripsActuallyRunOnASecondHoist) {
  check_follows_the_trips_run(testing::second_hoist_monitor_config());
}

TEST(PredictionScheduler, AsksForTheAdvisoryAtItsIntervalWithTheAlarmsWarnings) {
  const config::MonitorConfig c = testing::second_hoist_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  Estimates e = valid_estimates(c, 0.95, 1.02);
  e.completed_trips = {seen_trip(kT0 - 100, 7.0, 0.6, 800, model::TripDirection::kDescending)};
  ASSERT_TRUE(s.schedule(e, kT0));
  const PredictionRequest& r = predictor.submitted.back();
  ASSERT_TRUE(r.advisory);
  EXPECT_DOUBLE_EQ(r.advisory->present_speed_m_per_s, 7.0);
  EXPECT_DOUBLE_EQ(r.advisory->shape.distance_m, 800);
  EXPECT_DOUBLE_EQ(r.advisory->max_speed_m_per_s, c.hoist.standard_trip.cruise_speed_m_per_s);  // 12 > 7
  EXPECT_DOUBLE_EQ(r.advisory->creep_speed_m_per_s, c.prediction.advisory_creep_speed_m_per_s);
  EXPECT_DOUBLE_EQ(r.advisory->clear_spacing_m, c.hoist.clear_spacing_m);
  for (const auto& rule : c.rules) {
    if (rule.id.type == alarm::AlarmType::kCollision) {
      EXPECT_DOUBLE_EQ(r.advisory->collision_warning_fraction * 100, *rule.warning);
    }
    if (rule.id.type == alarm::AlarmType::kAmplitude) {
      EXPECT_DOUBLE_EQ(r.advisory->amplitude_warning_m * 1e3, *rule.warning);
    }
  }
  predictor.finish();
  s.take(kT0);
  // The next prediction (after its interval) comes without one until advisory_interval_s.
  e.completed_trips.clear();
  ASSERT_TRUE(s.schedule(e, kT0 + c.prediction.interval_s));
  EXPECT_FALSE(predictor.submitted.back().advisory);
  predictor.finish();
  s.take(kT0);
  ASSERT_TRUE(s.schedule(e, kT0 + std::max(c.prediction.advisory_interval_s, 2 * c.prediction.interval_s)));
  EXPECT_TRUE(predictor.submitted.back().advisory);
}

// The first trip, in progress at 60 % of the standard trip's speed since kT0 - 100 s, in
// `phase`: estimates with it, and a scheduler that has already predicted it (at kT0, its run
// finished) when that phase is at its top speed.
struct SlowFirstTrip {
  explicit SlowFirstTrip(const config::MonitorConfig& c, estimate::TripPhase phase)
      : slow(0.6 * c.hoist.standard_trip.cruise_speed_m_per_s), s(c, predictor), e(valid_estimates(c, 0.95, 1.02)) {
    estimate::TripInProgress trip;
    trip.start_t_s = kT0 - 100;
    trip.direction = model::TripDirection::kDescending;
    trip.peak_speed_m_per_s = slow;
    trip.distance_m = 0.9 * c.hoist.standard_trip.distance_m;
    e.trip_in_progress = trip;
    e.trip_phase = phase;
    e.t_s = kT0;
    submitted_first = s.schedule(e, e.t_s);
    if (submitted_first) {
      predictor.finish();
      s.take(e.t_s);
    }
  }
  double slow;
  RecordingPredictor predictor;
  PredictionScheduler s;
  Estimates e;
  bool submitted_first = false;
};

// The last request predicted the slow trip in progress, and nothing else.
void expect_only_the_trip_in_progress(const SlowFirstTrip& f) {
  const PredictionRequest& r = f.predictor.submitted.back();
  ASSERT_EQ(r.trips.size(), 1u);
  EXPECT_EQ(r.trips[0].source, TripProfileSource::kCurrent) << r.trips[0].name;
  EXPECT_DOUBLE_EQ(r.trips[0].trip.cruise_speed_m_per_s, f.slow);
}

// The first trip stops: the trip detector reports the phase "stopped" at the first sample at
// rest, but the trip ends (completed) only after stop_hold_s at rest. Between the two the trip
// in progress is still the one predicted, not the standard trip: at 60 % of the standard
// speed that would be a trip nobody ran, whose resonance raises amplitude alarms for a moment.
void check_a_stopping_first_trip_is_still_the_current_one(const config::MonitorConfig& c) {
  SlowFirstTrip f(c, estimate::TripPhase::kDecelerating);
  ASSERT_TRUE(f.submitted_first);
  f.e.trip_phase = estimate::TripPhase::kStopped;  // at rest, the trip still open
  f.e.t_s = kT0 + c.prediction.interval_s;
  ASSERT_TRUE(f.s.schedule(f.e, f.e.t_s));
  expect_only_the_trip_in_progress(f);
}

TEST(PredictionScheduler, AStoppingFirstTripIsStillTheCurrentOne) {
  check_a_stopping_first_trip_is_still_the_current_one(testing::paper_monitor_config());
}
TEST(PredictionScheduler, AStoppingFirstTripIsStillTheCurrentOneOnASecondHoist) {
  check_a_stopping_first_trip_is_still_the_current_one(testing::second_hoist_monitor_config());
}

// A dropout of the speed stream in the first trip: the trip detector's phase turns unknown
// (stale_after_s) while it keeps the trip open. The trip's profile stands, alone until the
// stream has been missing for kSpeedMissingHoldS, then beside the standard trip; a dropout
// while it accelerates keeps the wait for its top speed, until that hold.
void check_a_dropout_keeps_the_trip_in_progress(const config::MonitorConfig& c) {
  {
    SlowFirstTrip f(c, estimate::TripPhase::kCruising);
    ASSERT_TRUE(f.submitted_first);
    // The stream stops: unknown phase, the state from the fallback, for less than the hold.
    f.e.trip_phase = estimate::TripPhase::kUnknown;
    f.e.state_source = StateSource::kFallback;
    f.e.t_s = kT0 + c.prediction.interval_s;
    ASSERT_TRUE(f.s.schedule(f.e, f.e.t_s));
    expect_only_the_trip_in_progress(f);
    f.predictor.finish();
    f.s.take(f.e.t_s);
    // Missing for longer than the hold: the standard trip beside it.
    f.e.t_s += std::max(kSpeedMissingHoldS, c.prediction.interval_s);
    ASSERT_TRUE(f.s.schedule(f.e, f.e.t_s));
    const PredictionRequest& r = f.predictor.submitted.back();
    ASSERT_EQ(r.trips.size(), 2u);
    EXPECT_EQ(r.trips[0].source, TripProfileSource::kCurrent);
    EXPECT_EQ(r.trips[1].source, TripProfileSource::kStandard);
  }
  {
    SlowFirstTrip f(c, estimate::TripPhase::kAccelerating);
    EXPECT_FALSE(f.submitted_first);  // waiting for its top speed
    f.e.trip_phase = estimate::TripPhase::kUnknown;
    f.e.state_source = StateSource::kFallback;
    f.e.t_s = kT0 + 1;
    EXPECT_FALSE(f.s.schedule(f.e, f.e.t_s));  // a dropout: still waiting
    f.e.t_s = kT0 + 1 + kSpeedMissingHoldS;
    ASSERT_TRUE(f.s.schedule(f.e, f.e.t_s));  // past the hold: the standard trip
    const PredictionRequest& r = f.predictor.submitted.back();
    ASSERT_EQ(r.trips.size(), 1u);
    EXPECT_EQ(r.trips[0].source, TripProfileSource::kStandard);
  }
}

TEST(PredictionScheduler, ADropoutKeepsTheTripInProgress) {
  check_a_dropout_keeps_the_trip_in_progress(testing::paper_monitor_config());
}
TEST(PredictionScheduler, ADropoutKeepsTheTripInProgressOnASecondHoist) {
  check_a_dropout_keeps_the_trip_in_progress(testing::second_hoist_monitor_config());
}

// Without a current speed stream the trips seen carry the groove spectrum's speed, a few per
// cent uncertain: the standard trip is predicted beside them, so the worse of the two decides.
TEST(PredictionScheduler, WithoutTheSpeedStreamTheStandardTripIsPredictedToo) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler s(c, predictor);
  const double slow = 0.6 * c.hoist.standard_trip.cruise_speed_m_per_s;
  Estimates e = valid_estimates(c, 0.95, 1.02);
  e.state_source = StateSource::kFallback;
  e.completed_trips = {seen_trip(kT0 - 100, slow, 0.7, c.hoist.standard_trip.distance_m,
                                 model::TripDirection::kDescending)};
  // Missing for less than kSpeedMissingHoldS: a dropout, the trips seen alone.
  e.t_s = kT0 - kSpeedMissingHoldS + 1;
  ASSERT_TRUE(s.schedule(e, e.t_s));
  ASSERT_EQ(predictor.submitted.back().trips.size(), 1u);
  EXPECT_EQ(predictor.submitted.back().trips[0].source, TripProfileSource::kObserved);
  predictor.finish();
  s.take(kT0);
  e.completed_trips.clear();
  // Missing since kT0 - hold + 1 and still at kT0 + 1: the standard trip too.
  e.t_s = kT0 + 1;
  ASSERT_TRUE(s.schedule(e, e.t_s + c.prediction.interval_s));
  const PredictionRequest& r = predictor.submitted.back();
  ASSERT_EQ(r.trips.size(), 2u);
  EXPECT_EQ(r.trips[0].source, TripProfileSource::kObserved);
  EXPECT_EQ(r.trips[1].source, TripProfileSource::kStandard);
  EXPECT_DOUBLE_EQ(r.trips[1].trip.cruise_speed_m_per_s, c.hoist.standard_trip.cruise_speed_m_per_s);
}

// A reload that changed the hoist gets a fresh scheduler while the old one's run is under way
// on the same predictor: its result answers for the configuration replaced and is dropped;
// the run is watched from when it was seen (daemon/predictor).
TEST(PredictionScheduler, AFreshSchedulerDropsTheResultOfARunItDidNotAskFor) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  RecordingPredictor predictor;
  PredictionScheduler old(c, predictor);
  ASSERT_TRUE(old.schedule(valid_estimates(c, 0.95, 1.02), kT0));
  PredictionScheduler fresh(c, predictor);
  EXPECT_FALSE(fresh.schedule(valid_estimates(c, 0.95, 1.02), kT0 + 1));  // busy
  EXPECT_DOUBLE_EQ(fresh.predictor_verdict(kT0 + 11).running_s.value_or(0), 10);
  predictor.finish();
  EXPECT_FALSE(fresh.take(kT0 + 12));
  EXPECT_EQ(fresh.latest(), nullptr);
  EXPECT_FALSE(fresh.predictor_verdict(kT0 + 12).running_s);
  // Its own next request is taken as usual.
  ASSERT_TRUE(fresh.schedule(valid_estimates(c, 0.95, 1.02), kT0 + 13));
  predictor.finish();
  EXPECT_TRUE(fresh.take(kT0 + 14));
}

// The hand-over of a reload that kept the hoist: the trips seen, the latest result and the
// submission times go on, so the next request is due at the old schedule, not at once.
TEST(PredictionScheduler, TakeStateCarriesTheTripsTheLatestResultAndTheSchedule) {
  const config::MonitorConfig c = testing::paper_monitor_config();
  config::MonitorConfig reloaded = c;
  reloaded.prediction.interval_s = 2 * c.prediction.interval_s;
  RecordingPredictor predictor;
  PredictionScheduler old(c, predictor);
  Estimates e = valid_estimates(c, 0.95, 1.02);
  const double slow = 0.6 * c.hoist.standard_trip.cruise_speed_m_per_s;
  e.completed_trips = {seen_trip(kT0 - 100, slow, 0.7, c.hoist.standard_trip.distance_m,
                                 model::TripDirection::kDescending)};
  ASSERT_TRUE(old.schedule(e, kT0));
  predictor.finish();
  ASSERT_TRUE(old.take(kT0 + 1));
  PredictionScheduler next(reloaded, predictor);
  next.take_state(std::move(old));
  const PredictionResult* latest = next.latest();
  EXPECT_EQ(latest ? latest->sequence : 0u, 1u);
  ASSERT_EQ(next.trips().size(), 1u);
  EXPECT_EQ(next.trips()[0].source, TripProfileSource::kObserved);
  e.completed_trips.clear();
  // The new interval (twice the old) counts from the old submission.
  EXPECT_FALSE(next.schedule(e, kT0 + c.prediction.interval_s + 1));
  ASSERT_TRUE(next.schedule(e, kT0 + reloaded.prediction.interval_s + 1));
  EXPECT_EQ(predictor.submitted.back().sequence, 2u);
}

}  // namespace
}  // namespace catenary::service
