// The operating state without the speed stream, on synthetic data built from the model:
// the mean tension of paper Eq. (3) along real trips (its acceleration and hanging length),
// the groove deflection at the true rotation angle through the real spectrum chain, for the
// paper's hoist and a second one, at full and reduced speeds. The reference is the state
// the speed stream gives (RotationTracker on the true speed).
#include "catenary/estimate/fallback_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <vector>

#include "../model/paper.h"
#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"
#include "synthetic.h"

namespace catenary::estimate {
namespace {

using model::TripDirection;
using model::TripProfile;

// A second hoist: six ropes, smaller wheels, deep and fast, tail ropes that do not balance
// the main ropes (kappa = 6 x 5.2 - 2 x 12.1 = 7 kg/m: the level drifts along the shaft).
model::HoistParameters second_hoist() {
  model::HoistParameters h;
  h.hoisting_height_m = 1100;
  h.wheel_radius_m = 1.6;
  h.catenary_length_m = 38;
  h.sheave_equivalent_mass_kg = 11000;
  h.payload_mass_kg = 15000;
  h.container_mass_kg = 21000;
  h.attached_mass_kg = 5200;
  h.main_rope_count = 6;
  h.tail_rope_count = 2;
  h.main_rope_density_kg_per_m = 5.2;
  h.tail_rope_density_kg_per_m = 12.1;
  h.hanging_length_at_top_m = 30;
  return h;
}

// Trips after rests, as in the trip detector's tests; depth = the signed travel (+ down).
struct Journey {
  std::vector<double> start_s;
  std::vector<model::SpeedProfile> legs;
  double end_s = 0;
  model::KinematicState at(double t) const {
    model::KinematicState k;
    for (std::size_t i = 0; i < legs.size(); ++i) {
      const auto x = legs[i].at(std::max(0.0, t - start_s[i]));
      k.position_m += x.position_m;
      if (t >= start_s[i]) k.speed_m_per_s += x.speed_m_per_s, k.accel_m_per_s2 += x.accel_m_per_s2;
    }
    return k;
  }
};

Journey journey(const std::vector<TripProfile>& trips, double rest_s, double first_rest_s) {
  Journey j;
  double t = first_rest_s;
  for (const auto& trip : trips) {
    j.start_s.push_back(t);
    j.legs.push_back(model::SpeedProfile::trapezoidal(trip));
    t += j.legs.back().duration_s() + rest_s;
  }
  j.end_s = t;
  return j;
}

struct Scenario {
  model::HoistParameters hoist;
  Journey journey;
  double payload_kg = 0;
  double depth0_m = 0;              // depth at t = 0
  double tension_noise_n = 100;     // of the mean of the cylinders (0.01 MPa x 0.0201 m^2 / 2)
  std::vector<estimate::Harmonic> groove{{1, 0.8, 0.4}, {2, 2.5, -1.0}, {3, 0.4, 2.1}};
  double groove_noise_mm = 0.3;
  double load_change_at_s = -1;     // a payload change at rest over 5 s starting here
  double load_change_kg = 0;
};

struct Agreement {
  int compared = 0, agreed = 0, excluded = 0;
  int wrong = 0, unknown = 0;       // of the disagreements: another state, or none
  double max_speed_error = 0;       // m/s, steady and outside transitions
  double max_speed_error_share = 0; // of the trip's cruise
  std::vector<Trip> trips;
  std::vector<std::string> disagreements;
};

constexpr double kTensionHz = 50, kDeflectionHz = 200, kSpectrumWindowS = 20;
// The transition time: the fallback's own lag (hold_s + smoothing_s / 2 = 0.55 s), the
// reference's (its 1 s slope window: up to 1 s either side of a corner), and a margin: the
// 2 s either side of each change of the reference state, and the start-up (one spectrum
// window), are not compared.
constexpr double kTransitionS = 2.0;

Agreement run(const Scenario& sc, unsigned seed, double t_from = 0) {
  const auto& h = sc.hoist;
  FallbackOptions o;
  o.hoist = h;
  FallbackStateEstimator fallback(o);
  RotationTrackerOptions ro;
  ro.wheel_radius_m = h.wheel_radius_m;
  RotationTracker reference(ro);
  SampleWindow groove(kSpectrumWindowS, kDeflectionRates);
  SpectrumAnalyzer analyzer;
  std::mt19937 rng(seed);
  std::normal_distribution<double> tension_noise(0.0, sc.tension_noise_n), groove_noise(0.0, sc.groove_noise_mm);
  double max_speed = 0;
  for (const auto& leg : sc.journey.legs) max_speed = std::max(max_speed, leg.max_abs_speed_m_per_s());
  const double max_hz = 1.5 * max_speed / (2 * std::numbers::pi * h.wheel_radius_m);
  Agreement a;
  std::optional<OperatingState> last_ref;
  std::vector<double> changes;  // times the reference state changed
  struct Sample {
    double t_s;
    RotationState ref;
    FallbackEstimate fb;
  };
  std::vector<Sample> samples;
  const double start_s = t_from;
  for (int b = int(std::lround(t_from / 0.1)); b * 0.1 < sc.journey.end_s; ++b) {
    const double t0 = b * 0.1;
    // Speed at 50 Hz for the reference only.
    std::vector<double> c(5), p(5), e(20);
    for (int i = 0; i < 5; ++i) c[std::size_t(i)] = sc.journey.at(t0 + i * 0.02).speed_m_per_s;
    reference.push_speed(t0, 0.02, c);
    for (int i = 0; i < 5; ++i) {
      const double t = t0 + i / kTensionHz;
      const auto k = sc.journey.at(t);
      double payload = sc.payload_kg;
      if (sc.load_change_at_s >= 0 && t > sc.load_change_at_s)
        payload += sc.load_change_kg * std::min(1.0, (t - sc.load_change_at_s) / 5.0);
      const double l = h.hanging_length_at_top_m + sc.depth0_m + k.position_m;
      p[std::size_t(i)] = model::mean_rope_tension_n(h, payload, l, -k.accel_m_per_s2) + tension_noise(rng);
    }
    EXPECT_TRUE(fallback.push_mean_tension(t0, 1 / kTensionHz, p).ok());
    for (int i = 0; i < 20; ++i) {
      const double t = t0 + i / kDeflectionHz;
      e[std::size_t(i)] = testing::groove_mm(sc.groove, (sc.depth0_m + sc.journey.at(t).position_m) / h.wheel_radius_m) +
                          groove_noise(rng);
    }
    groove.push(t0, 1 / kDeflectionHz, e);
    const double now = t0 + 0.1;
    if (b % 10 == 9 && !groove.samples().empty() &&
        groove.samples().back().t_s - groove.samples().front().t_s > 0.95 * kSpectrumWindowS) {
      std::vector<double> x;
      for (const auto& s : groove.samples()) x.push_back(s.value);
      const auto spectrum = analyzer.amplitude(x, 1 / kDeflectionHz, 4, nullptr);
      std::optional<double> f;
      if (spectrum) {
        const auto rot = rotation_from_spectrum(*spectrum, {.min_hz = 0.05, .max_hz = max_hz});
        if (rot.valid) f = rot.rotation_hz;
      }
      fallback.push_spectrum_rotation(groove.samples().back().t_s,
                                      groove.samples().back().t_s - groove.samples().front().t_s, f);
    }
    // Compared at 10 Hz once the run is over, so that the exclusion is symmetric.
    const RotationState ref = reference.state();
    if (!last_ref || ref.state != *last_ref) last_ref = ref.state, changes.push_back(now);
    const FallbackEstimate fb = fallback.estimate(now);
    // FALLBACK_TRACE=1 prints the run at 2 Hz, to see where a disagreement comes from.
    if (std::getenv("FALLBACK_TRACE") && b % 5 == 0)
      std::printf("TRACE %.1f ref %s %.3f fb %s %.3f a %.4f spec %d %s\n", now, to_string(ref.state), ref.speed_m_per_s,
                  fb.valid ? to_string(fb.state) : "unknown", fb.speed_m_per_s, fb.conveyance_up_accel_m_per_s2,
                  fb.speed_from_spectrum, fb.reason.c_str());
    samples.push_back({now, ref, fb});
  }
  std::size_t next_change = 0;
  for (const auto& [now, ref, fb] : samples) {
    while (next_change + 1 < changes.size() && changes[next_change + 1] <= now) ++next_change;
    const bool near_change = std::abs(now - changes[next_change]) < kTransitionS ||
                             (next_change + 1 < changes.size() && changes[next_change + 1] - now < kTransitionS);
    if (near_change || now - start_s < kSpectrumWindowS + 1.5) {
      ++a.excluded;
      continue;
    }
    ++a.compared;
    const bool same = fb.valid && fb.state == ref.state;
    a.agreed += same;
    a.wrong += fb.valid && !same;
    a.unknown += !fb.valid;
    if (!same && a.disagreements.size() < 5) {
      char text[200];
      std::snprintf(text, sizeof text, "t %.1f: reference %s, fallback %s (%s)", now, to_string(ref.state),
                    fb.valid ? to_string(fb.state) : "unknown", fb.reason.c_str());
      a.disagreements.push_back(text);
    }
    if (same && ref.state == OperatingState::kSteady && fb.speed_known) {
      const double err = std::abs(fb.speed_m_per_s - std::abs(ref.speed_m_per_s));
      a.max_speed_error = std::max(a.max_speed_error, err);
      a.max_speed_error_share = std::max(a.max_speed_error_share, err / std::abs(ref.speed_m_per_s));
    }
  }
  a.trips = fallback.take_completed_trips();
  return a;
}

void report(const char* name, const Agreement& a) {
  std::printf("%-34s compared %5d (excluded %4d) agreed %6.2f %% (other state %d, unknown %d)  "
              "max |c| error at steady speed %.3f m/s (%.2f %%)  trips %zu\n",
              name, a.compared, a.excluded, 100.0 * a.agreed / std::max(1, a.compared), a.wrong, a.unknown,
              a.max_speed_error, 100 * a.max_speed_error_share, a.trips.size());
  for (const auto& d : a.disagreements) std::printf("    %s\n", d.c_str());
}

// The trips the fallback gives: as many as were run, direction from the departure's step,
// distance within 2 % (the integrated speed before the spectrum calibrates it lags the
// true one by the smoothing, a few tenths of a second of each ramp), cruise speed within
// 1 % (the spectrum's 0.2 % once it has a whole window of cruise).
void expect_trips(const Agreement& a, const std::vector<TripProfile>& run_trips) {
  ASSERT_EQ(a.trips.size(), run_trips.size());
  for (std::size_t i = 0; i < run_trips.size(); ++i) {
    SCOPED_TRACE(i);
    const Trip& t = a.trips[i];
    EXPECT_EQ(t.source, TripSource::kSpectrum);
    ASSERT_TRUE(t.degraded);
    ASSERT_TRUE(t.direction);
    EXPECT_EQ(*t.direction, run_trips[i].direction);
    EXPECT_NEAR(t.distance_m / run_trips[i].distance_m, 1.0, 0.02);
    EXPECT_NEAR(t.cruise_speed_m_per_s / run_trips[i].cruise_speed_m_per_s, 1.0, 0.01);
    ASSERT_TRUE(t.accel_m_per_s2 && t.decel_m_per_s2);
    EXPECT_NEAR(*t.accel_m_per_s2 / run_trips[i].acceleration_m_per_s2, 1.0, 0.03);
    EXPECT_NEAR(*t.decel_m_per_s2 / run_trips[i].deceleration_m_per_s2, 1.0, 0.03);
  }
}

// Full agreement outside the transition time, and |c| at steady speed within 1 % of the
// cruise (the spectrum's 0.2 % once calibrated; before, the integral of the tensions'
// acceleration over the ramp, whose error is the smoothing's rounding of the corners).
void expect_agreement(const Agreement& a) {
  EXPECT_GT(a.compared, 1000);
  EXPECT_EQ(a.agreed, a.compared);
  EXPECT_LT(a.max_speed_error_share, 0.01);
}

TEST(FallbackState, ThePapersHoistAtFullSpeedAgreesWithTheSpeedStream) {
  TripProfile down = testing::paper_trip_profile(), up = down;
  up.direction = TripDirection::kAscending;
  const std::vector<TripProfile> trips{down, up, down};
  Scenario sc{testing::paper_hoist(), journey(trips, 25, 30)};
  const Agreement a = run(sc, 1);
  report("paper hoist, 9.47 m/s", a);
  expect_agreement(a);
  expect_trips(a, trips);
}

// Men-riding at 6.5 m/s (0.5 m/s^2) and inspection at 1.5 m/s (0.3 m/s^2, 0.1 Hz: two turns
// in the spectrum's window), loaded.
TEST(FallbackState, ThePapersHoistAtReducedSpeedsAgreesWithTheSpeedStream) {
  const std::vector<TripProfile> trips{{670, 6.5, 0.5, 0.5, TripDirection::kDescending},
                                       {120, 1.5, 0.3, 0.3, TripDirection::kAscending}};
  Scenario sc{testing::paper_hoist(), journey(trips, 25, 30), 19200};
  const Agreement a = run(sc, 2);
  report("paper hoist, 6.5 and 1.5 m/s", a);
  expect_agreement(a);
  expect_trips(a, trips);
}

TEST(FallbackState, ASecondHoistAtFullAndReducedSpeedAgreesWithTheSpeedStream) {
  const std::vector<TripProfile> trips{{1100, 14.0, 1.0, 0.9, TripDirection::kDescending},
                                       {1100, 5.0, 0.6, 0.6, TripDirection::kAscending}};
  Scenario sc{second_hoist(), journey(trips, 25, 30), 15000};
  const Agreement a = run(sc, 3);
  report("second hoist, 14 and 5 m/s", a);
  expect_agreement(a);
  expect_trips(a, trips);
}

// Started in the middle of a cruise (no departure seen): unknown until the spectrum has a
// window, then steady at its speed with the direction unknown. The deceleration that
// follows cannot be told from an acceleration while it lasts (unknown, never a wrong
// state); at its end it is recognised as one (it took away the speed the spectrum showed),
// and the next trip from rest has its direction again.
TEST(FallbackState, StartedMidCruiseItFindsTheSpeedAndTheStop) {
  TripProfile down = testing::paper_trip_profile(), up = down;
  up.direction = TripDirection::kAscending;
  Scenario sc{testing::paper_hoist(), journey({down, up}, 25, 0)};
  const Agreement a = run(sc, 4, 14.0);  // the first trip cruises from 12.6 to 70.7 s
  report("paper hoist, started mid-cruise", a);
  EXPECT_GT(a.compared, 1000);
  EXPECT_EQ(a.wrong, 0);
  // The 12.6 s deceleration at 10 Hz, less the 2 s either side of its corners.
  EXPECT_LE(a.unknown, 126 - 2 * 20 + 1);
  EXPECT_GT(a.unknown, 0);
  EXPECT_LT(a.max_speed_error_share, 0.01);
  ASSERT_EQ(a.trips.size(), 2u);
  EXPECT_FALSE(a.trips[0].direction);  // it began before the fallback knew its sense
  ASSERT_TRUE(a.trips[1].direction);
  EXPECT_EQ(*a.trips[1].direction, TripDirection::kAscending);
  EXPECT_NEAR(a.trips[1].cruise_speed_m_per_s / 9.47, 1.0, 0.01);
}

// 15 t loaded at rest over 5 s: a step of the tensions beyond any ramp (g 15 t / m_t ~ 2.6
// m/s^2 equivalent) that never comes back. Not a trip; stopped again once it is recognised.
TEST(FallbackState, ALoadChangeAtRestIsNoTrip) {
  const std::vector<TripProfile> trips{testing::paper_trip_profile()};
  Scenario sc{testing::paper_hoist(), journey(trips, 40, 30)};
  sc.load_change_at_s = sc.journey.end_s - 25;  // during the final rest
  sc.load_change_kg = 15000;
  const Agreement a = run(sc, 5);
  report("paper hoist, a load change at rest", a);
  ASSERT_EQ(a.trips.size(), 1u);
  // The disagreements are the loading's first seconds (a departure until the step exceeds
  // max_accel_m_per_s2): at most 5 s at 10 Hz.
  EXPECT_GE(a.agreed, a.compared - 50);
}

TEST(FallbackState, StaleTensionsOrBadInputGiveUnknownWithAReason) {
  FallbackOptions o;
  o.hoist = testing::paper_hoist();
  ASSERT_FALSE(o.problem());
  FallbackStateEstimator f(o);
  EXPECT_FALSE(f.estimate(0).valid);
  const std::vector<double> p(50, 129.5e3);
  ASSERT_TRUE(f.push_mean_tension(0, 0.02, p).ok());
  EXPECT_FALSE(f.estimate(1).valid);  // nothing decided yet: no spectrum window
  f.push_spectrum_rotation(0.98, 0.9, std::nullopt);
  const FallbackEstimate e = f.estimate(1);
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_EQ(e.state, OperatingState::kStopped);
  EXPECT_EQ(e.confidence, Confidence::kLow);
  const FallbackEstimate stale = f.estimate(10);
  EXPECT_FALSE(stale.valid);
  EXPECT_NE(stale.reason.find("no mean tension for"), std::string::npos);
  const std::vector<double> bad{129.5e3, NAN, -1.0};
  const PushResult r = f.push_mean_tension(2, 0.02, bad);
  EXPECT_EQ(r.refused, 2u);
  EXPECT_EQ(f.push_mean_tension(3, 1e-5, p).refused, 50u);
  FallbackOptions none;
  EXPECT_TRUE(none.problem());  // no hoist
}

}  // namespace
}  // namespace catenary::estimate
