// The fast trip against the full Newmark trip (simulate_trip, N = 16, dt = 1 ms), the
// reference the prediction used to be: the trip's maximum midspan amplitude within 2 % over
// the imbalance band, on the paper's hoist (standard trip), on an invented second hoist, with
// damping, on a triangular and an ascending trip.
#include "catenary/model/fast_trip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "catenary/model/simulation.h"
#include "paper.h"
#include "second_hoist.h"

namespace catenary::model {
namespace {

// The brief's tolerance. Newmark at 1 ms is itself within ~0.4 % of its converged value at
// these resonances (halving dt moves it by that much), the modal ramps' adiabatic modes
// within ~0.2 %: 2 % leaves room for neither to be the other's reference.
constexpr double kTripTolerance = 0.02;

struct Case {
  HoistParameters hoist;
  TripProfile trip;
  GrooveExcitation drum, sheave;
  double payload_kg = 0;
};

Case paper_case() {
  return {testing::paper_hoist(), testing::paper_trip(), GrooveExcitation({{2, 0.18e-3, 0.0}}),
          GrooveExcitation({{2, 4.53e-3, 0.0}}), 0};
}

Case second_case() {
  return {testing::second_hoist(), testing::second_trip(), testing::second_drum(), testing::second_sheave(), 0};
}

// Runs the band [lo, hi] in steps both ways and returns the worst relative deviation;
// each point must be within tolerance of its own Newmark maximum.
double worst_deviation(const Case& c, double lo, double hi, double step, const FastTripSettings& fs,
                       double tolerance = kTripTolerance) {
  std::string error;
  const auto plan = TripPlan::make(c.hoist, c.trip, c.payload_kg, c.drum, c.sheave, fs, lo, hi, &error);
  EXPECT_TRUE(plan) << error;
  if (!plan) return 1;
  CatenaryCase ref;
  ref.hoist = c.hoist;
  ref.trip = c.trip;
  ref.speed = SpeedProfile::trapezoidal(c.trip);
  ref.payload_kg = c.payload_kg;
  ref.drum = c.drum;
  ref.sheave = c.sheave;
  SimulationSettings st;
  st.record_series = false;
  st.damping_ratio = fs.damping_ratio;
  double worst = 0;
  const int count = int(std::lround((hi - lo) / step));
  for (int i = 0; i <= count; ++i) {
    const double b = lo + (hi - lo) * i / count;
    ref.imbalance = b;
    const SimulationResult r = simulate_trip(ref, st);
    const FastTripResult f = plan->run(b);
    EXPECT_TRUE(r.ok && f.ok) << f.message;
    const double dev = f.max_abs_displacement_m / r.max_abs_displacement_m - 1;
    EXPECT_LT(std::abs(dev), tolerance) << "b = " << b << ": Newmark " << r.max_abs_displacement_m * 1e3
                                        << " mm at " << r.time_of_max_s << " s, fast " << f.max_abs_displacement_m * 1e3
                                        << " mm at " << f.time_of_max_s << " s (" << phase_name(f.phase_of_max) << ")";
    worst = std::max(worst, std::abs(dev));
  }
  return worst;
}

void report(const char* what, double worst) {
  std::cout << "[ deviation ] " << what << ": worst |fast/Newmark - 1| = " << worst * 100 << " %\n";
  ::testing::Test::RecordProperty(what, std::to_string(worst));
}

TEST(FastTrip, PaperHoistMatchesNewmarkAcrossTheBand) {
  report("paper hoist, zeta 0, b 0.80..1.20", worst_deviation(paper_case(), 0.8, 1.2, 0.01, {}));
}

TEST(FastTrip, SecondHoistMatchesNewmarkAcrossTheBand) {
  report("second hoist, zeta 0, b 0.80..1.20", worst_deviation(second_case(), 0.8, 1.2, 0.02, {}));
}

TEST(FastTrip, DampedTripMatchesNewmark) {
  FastTripSettings fs;
  fs.damping_ratio = 0.02;
  report("paper hoist, zeta 0.02", worst_deviation(paper_case(), 0.8, 1.2, 0.02, fs));
  report("second hoist, zeta 0.02", worst_deviation(second_case(), 0.8, 1.2, 0.04, fs));
}

// Full load, ascending: the gyroscopic number eps is negative, the tension higher.
TEST(FastTrip, AscendingLoadedTripMatchesNewmark) {
  Case c = paper_case();
  c.trip.direction = TripDirection::kAscending;
  c.payload_kg = c.hoist.payload_mass_kg;
  report("paper hoist, ascending, full", worst_deviation(c, 0.8, 1.2, 0.05, {}));
}

// At a creep speed the cruise lasts 670 s and y is mostly the grooves' own motion (the modes
// hardly move): the envelope's slowest trips.
TEST(FastTrip, CreepSpeedTripMatchesNewmark) {
  Case c = paper_case();
  c.trip.cruise_speed_m_per_s = 1.0;
  report("paper hoist, 1 m/s", worst_deviation(c, 0.9, 1.1, 0.1, {}));
}

// 40 m at 0.75 m/s^2 never reaches cruise: accelerate, then decelerate at once.
TEST(FastTrip, TriangularTripMatchesNewmark) {
  Case c = second_case();
  c.trip.distance_m = 40;
  report("second hoist, triangular 40 m", worst_deviation(c, 0.8, 1.2, 0.1, {}));
}

// The ramps by Newmark instead (the state at cruise start from Newmark over the
// acceleration): the same answer, within 1 % (what is left is Newmark's own 1 ms error on
// the cruise against the closed form, and the tension held constant per cruise segment).
TEST(FastTrip, NewmarkRampsAgreeWithTheModalRamps) {
  FastTripSettings fs;
  fs.ramps = RampMethod::kNewmark;
  report("paper hoist, Newmark ramps", worst_deviation(paper_case(), 0.8, 1.2, 0.05, fs, 0.01));
}

// The acceleration matters: its end (where c' and with it P jump by ~8 %) leaves a free
// vibration as large as the forced one, so a cruise started at rest or in the steady state
// would be wrong by 25-50 % (docs/model.md). Here: the trip against its cruise alone.
TEST(FastTrip, AccelerationPhaseMatters) {
  const Case c = paper_case();
  std::string error;
  const auto plan = TripPlan::make(c.hoist, c.trip, 0, c.drum, c.sheave, {}, 1.0, 1.0, &error);
  ASSERT_TRUE(plan) << error;
  const FastTripResult trip = plan->run(1.0);
  ASSERT_TRUE(trip.ok);
  // The same cruise from rest.
  const SpeedProfile speed = SpeedProfile::trapezoidal(c.trip);
  const double t1 = speed.knot_times_s()[1], t2 = speed.knot_times_s()[2];
  const double p = 1.0 * plan->cruise_tension_n(1.0);
  const SpanScales s = span_scales(c.hoist.catenary_length_m, c.hoist.main_rope_density_kg_per_m, p, 9.47);
  const auto modes = solve_normalized_modes(16, s.gyroscopic, 0.0, &error);
  ASSERT_TRUE(modes);
  CruiseInput in;
  in.duration_s = t2 - t1;
  in.speed_m_per_s = 9.47;
  in.tension_n = p;
  in.wheel_radius_m = c.hoist.wheel_radius_m;
  in.theta0_rad = speed.at(t1).position_m / c.hoist.wheel_radius_m;
  in.drum = &c.drum;
  in.sheave = &c.sheave;
  const CruiseSolution from_rest(*modes, modal_coefficients(*modes, 0.5), c.hoist.catenary_length_m,
                                 c.hoist.main_rope_density_kg_per_m, in);
  EXPECT_GT(std::abs(from_rest.peak().value_m / trip.max_abs_displacement_m - 1), 0.1);
}

TEST(FastTrip, NoExcitationMeansNoVibrationAndBadInputIsAMessage) {
  Case c = paper_case();
  c.drum = {};
  c.sheave = {};
  std::string error;
  const auto plan = TripPlan::make(c.hoist, c.trip, 0, c.drum, c.sheave, {}, 0.9, 1.1, &error);
  ASSERT_TRUE(plan) << error;
  EXPECT_EQ(plan->run(1.0).max_abs_displacement_m, 0.0);
  EXPECT_FALSE(plan->run(1.3).ok);  // outside the plan's band
  FastTripSettings bad;
  bad.damping_ratio = 1.5;
  EXPECT_FALSE(TripPlan::make(c.hoist, c.trip, 0, c.drum, c.sheave, bad, 0.9, 1.1, &error));
  EXPECT_NE(error.find("damping"), std::string::npos);
  // Far below the critical tension: P/rho < c^2.
  EXPECT_FALSE(TripPlan::make(c.hoist, c.trip, 0, c.drum, c.sheave, {}, 0.001, 0.002, &error));
  EXPECT_NE(error.find("critical speed"), std::string::npos) << error;
}


// A floor only spares work: at or above it the trip's maximum (and where it is) is the exact
// run's, below it the exact maximum is below the floor too. Across the paper's band (and its
// resonance) with floors around each point's own maximum, and on the second hoist.
TEST(FastTrip, FloorKeepsTheMaximumExactAboveIt) {
  for (const Case& c : {paper_case(), second_case()}) {
    std::string error;
    const auto plan = TripPlan::make(c.hoist, c.trip, c.payload_kg, c.drum, c.sheave, {}, 0.7, 1.1, &error);
    ASSERT_TRUE(plan) << error;
    int pruned_below = 0;
    for (int i = 0; i <= 8; ++i) {
      const double b = 0.7 + 0.05 * i;
      const FastTripResult exact = plan->run(b);
      ASSERT_TRUE(exact.ok) << exact.message;
      for (double scale : {0.0, 0.5, 0.999, 1.001, 2.0, 10.0}) {
        const double floor = scale * exact.max_abs_displacement_m;
        const FastTripResult f = plan->run(b, false, floor);
        ASSERT_TRUE(f.ok) << f.message;
        if (f.max_abs_displacement_m >= floor) {
          EXPECT_EQ(f.max_abs_displacement_m, exact.max_abs_displacement_m) << "b " << b << " floor " << floor;
          EXPECT_EQ(f.time_of_max_s, exact.time_of_max_s);
          EXPECT_EQ(f.phase_of_max, exact.phase_of_max);
        } else {
          EXPECT_LT(exact.max_abs_displacement_m, floor) << "b " << b;
          if (f.max_abs_displacement_m < exact.max_abs_displacement_m) ++pruned_below;
        }
      }
    }
    // Far above the trip's maximum the cruise is not searched at all: the floor did spare work.
    EXPECT_GT(pruned_below, 0);
  }
}

// The dominant frequency alone (what a prediction asks of its worst b) is the one the whole
// run gives, to the bit: the same record, the same spectrum; only the maximum's search and
// the deceleration are left out. Across the paper's band (its resonance included), on the
// second hoist, at a creep speed (a cruise of many segments), and on a triangular trip (no
// cruise: none either way).
TEST(FastTrip, DominantFrequencyAloneIsTheWholeRunsOne) {
  Case creep = paper_case();
  creep.trip.cruise_speed_m_per_s = 1.0;
  Case triangular = second_case();
  triangular.trip.distance_m = 40;
  int compared = 0;
  for (const Case& c : {paper_case(), second_case(), creep, triangular}) {
    std::string error;
    const auto plan = TripPlan::make(c.hoist, c.trip, c.payload_kg, c.drum, c.sheave, {}, 0.8, 1.2, &error);
    ASSERT_TRUE(plan) << error;
    for (int i = 0; i <= 8; ++i) {
      const double b = 0.8 + 0.05 * i;
      const FastTripResult whole = plan->run(b, true);
      ASSERT_TRUE(whole.ok) << whole.message;
      const std::optional<double> alone = plan->dominant_frequency_hz(b);
      ASSERT_EQ(alone.has_value(), whole.dominant_frequency_hz.has_value()) << "b " << b;
      if (!alone) continue;
      EXPECT_EQ(*alone, *whole.dominant_frequency_hz) << "b " << b;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 27);  // three trips with a cruise, nine b each
}

TEST(FastTrip, SharedModeTablesDependOnTheRequestAlone) {
  const FastTripSettings st;
  std::string error;
  // Nearby ranges share the table of their snapped range, which covers both.
  const auto a = shared_mode_table(st, 0.0, 0.100, &error);
  ASSERT_TRUE(a) << error;
  const auto b = shared_mode_table(st, 0.0, 0.101, &error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(a.get(), b.get());
  EXPECT_LE(a->eps_lo(), 0.0);
  EXPECT_GE(a->eps_hi(), 0.101);
  EXPECT_LE(a->eps_hi(), 0.101 * std::exp2(0.125));  // snapped by at most 1/8 octave
  // Other ranges and settings evict it; asked for again, it is rebuilt to the same numbers,
  // so what was asked in between changes no result.
  for (double hi : {0.12, 0.14, 0.16, 0.18}) ASSERT_TRUE(shared_mode_table(st, 0.0, hi, &error)) << hi << ": " << error;
  FastTripSettings damped = st;
  damped.damping_ratio = 0.01;
  ASSERT_TRUE(shared_mode_table(damped, 0.0, 0.101, &error)) << error;
  const auto again = shared_mode_table(st, 0.0, 0.101, &error);
  ASSERT_TRUE(again) << error;
  EXPECT_NE(again.get(), a.get());
  ASSERT_EQ(again->node_count(), a->node_count());
  for (double eps : {0.0, 0.037, 0.101}) {
    const NormalizedModes x = a->modes(eps), y = again->modes(eps);
    EXPECT_EQ(x.mu, y.mu) << eps;
    EXPECT_EQ(x.right, y.right) << eps;
  }
  // A negative range snaps away from 0 as well.
  const auto down = shared_mode_table(st, -0.101, 0.0, &error);
  ASSERT_TRUE(down) << error;
  EXPECT_LE(down->eps_lo(), -0.101);
  EXPECT_GE(down->eps_hi(), 0.0);
}

}  // namespace
}  // namespace catenary::model
