#include "catenary/estimate/end_stop_detector.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "catenary/estimate/pressure_bins.h"
#include "trip_pressures.h"

namespace catenary::estimate {
namespace {

// The paper's imbalance (section 4.1): a large but fixed imbalance is not an end stop.
const std::vector<double> kImbalance{1.31, 0.89, 0.91, 0.89};
constexpr double kNoiseMpa = 0.01;  // 0.15 % of 6.4 MPa
constexpr double kTripEndS = 83;    // the paper's trip lasts 83.4 s

EqualisationEstimate run(const testing::PressureSeries& s, EndStopOptions o = {.window_s = 90}) {
  EndStopDetector d(4, o);
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const auto bad = d.push(s.t_s[i], s.p_mpa[i]);
    EXPECT_FALSE(bad) << *bad;
  }
  return d.evaluate();
}

// All equalising: the common movement over the trip is the +-7.6 % of the ramps (a/g). The
// elasticities are 1 up to the noise (0.01 MPa against a detrended movement of ~0.2 MPa:
// a few %); the 0.5 threshold is far from both 1 and the stuck case's 0.
TEST(EndStopDetector, EqualisingCylindersWithAFixedImbalanceAreNotFlagged) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    for (const auto& b : {std::vector<double>{1, 1, 1, 1}, kImbalance}) {
      const auto r = run(testing::trip_pressures(b, kTripEndS, 10, kNoiseMpa, seed));
      ASSERT_TRUE(r.valid) << r.reason;
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_TRUE(r.cylinders[k].decidable);
        EXPECT_FALSE(r.cylinders[k].stopped_equalising) << "cylinder " << k + 1;
        EXPECT_NEAR(r.cylinders[k].elasticity, 1.0, 0.1) << "cylinder " << k + 1;
        EXPECT_GT(r.cylinders[k].correlation, 0.9);
      }
    }
  }
}

// Piston 4 on its stop, its pressure held at 5.8 MPa: it alone is flagged, although its
// neighbours' references (the mean of the others) include it until it is excluded.
TEST(EndStopDetector, APistonHeldAtItsStopIsFlaggedAndTheOthersAreNot) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto r = run(testing::trip_pressures(
        kImbalance, kTripEndS, 10, kNoiseMpa, seed,
        0, [](std::size_t k, double) { return k == 3 ? std::optional(5.8) : std::nullopt; }));
    ASSERT_TRUE(r.valid) << r.reason;
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_EQ(r.cylinders[k].stopped_equalising, k == 3) << "cylinder " << k + 1 << " seed " << seed;
    EXPECT_LT(std::abs(r.cylinders[3].elasticity), 0.2);
    // Its share drifts with the others' common movement: about the ramps' 15 %.
    EXPECT_GT(r.cylinders[3].share_max - r.cylinders[3].share_min, 0.1);
  }
}

// Piston 2 on its stop with a pressure drifting on its own (5.5 -> 6.2 MPa over the trip,
// a slow leak or warming): the linear detrending keeps the drift from looking like following.
TEST(EndStopDetector, ADriftingStuckPistonIsFlagged) {
  const auto r = run(testing::trip_pressures(
      kImbalance, kTripEndS, 10, kNoiseMpa, 4, 0,
      [](std::size_t k, double t) { return k == 1 ? std::optional(5.5 + 0.7 * t / kTripEndS) : std::nullopt; }));
  ASSERT_TRUE(r.valid) << r.reason;
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(r.cylinders[k].stopped_equalising, k == 1) << k + 1;
}

// At cruise the tension hardly moves (tail ropes balance the main ropes): nothing to tell
// an equalising cylinder from a stuck one, so nothing is decided and nothing flagged.
TEST(EndStopDetector, CruiseAloneIsNotDecidable) {
  auto s = testing::trip_pressures(kImbalance, 65, 10, kNoiseMpa, 2, 0,
                                   [](std::size_t k, double) { return k == 3 ? std::optional(5.8) : std::nullopt; });
  EndStopDetector d(4, {.window_s = 40});
  for (std::size_t i = 0; i < s.t_s.size(); ++i) d.push(s.t_s[i], s.p_mpa[i]);
  const auto r = d.evaluate();
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.reason.find("not decidable"), std::string::npos);
  for (const auto& c : r.cylinders) EXPECT_FALSE(c.stopped_equalising);
}

// What a run of wandering shares decided: windows decided, the largest |1 - elasticity| of a
// decided healthy cylinder, the largest |elasticity| of the stuck one, and healthy ones
// flagged.
struct WanderRun {
  int decided = 0;
  double worst_healthy_deviation = 0;
  double worst_stuck_elasticity = 0;
  int healthy_flagged = 0;
};

// The paper's masses and imbalance on a trip of cruise_m_per_s with ramps of a_m_per_s2, every
// share wandering as in the paper's fault case (b_k + three sinusoids of 0.07 / 3 each, periods
// 20-120 s), cylinder 1 held at 8.3 MPa; snapshots at 2 Hz, as PressureBins gives.
WanderRun run_with_wander(double cruise_m_per_s, double a_m_per_s2, unsigned seed, const EndStopOptions& o) {
  model::TripProfile trip = testing::paper_trip_profile();
  trip.cruise_speed_m_per_s = cruise_m_per_s;
  trip.acceleration_m_per_s2 = trip.deceleration_m_per_s2 = a_m_per_s2;
  const auto profile = model::SpeedProfile::trapezoidal(trip);
  const double trip_s = trip.distance_m / cruise_m_per_s + cruise_m_per_s / a_m_per_s2;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> period(20, 120), phase(0, 2 * 3.14159265358979);
  std::normal_distribution<double> noise(0.0, kNoiseMpa / 5);  // a 0.5 s mean of 25 samples
  std::vector<std::vector<std::array<double, 3>>> wander(4);   // amplitude, omega, phase
  for (auto& w : wander)
    for (int j = 0; j < 3; ++j) w.push_back({0.07 / 3, 2 * 3.14159265358979 / period(rng), phase(rng)});
  EndStopDetector d(4, o);
  WanderRun out;
  for (double t = 0; t < trip_s + 25; t += 0.5) {
    const double pa = testing::paper_mean_tension_n(profile, t, 0) / testing::kPaperAreaM2 / 1e6;
    std::vector<double> b(kImbalance), p(4);
    double sum = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      for (const auto& [amp, w, ph] : wander[k]) b[k] += amp * std::sin(w * t + ph);
      sum += b[k];
    }
    for (std::size_t k = 0; k < 4; ++k) p[k] = (k == 0 ? 8.3 : b[k] * 4 / sum * pa) + noise(rng);
    EXPECT_FALSE(d.push(t, p));
    const auto r = d.evaluate();
    if (!r.valid) continue;
    ++out.decided;
    for (std::size_t k = 1; k < 4; ++k) {
      if (!r.cylinders[k].decidable) continue;
      out.healthy_flagged += r.cylinders[k].stopped_equalising;
      out.worst_healthy_deviation = std::max(out.worst_healthy_deviation, std::abs(r.cylinders[k].elasticity - 1));
    }
    if (r.cylinders[0].decidable)
      out.worst_stuck_elasticity = std::max(out.worst_stuck_elasticity, std::abs(r.cylinders[0].elasticity));
  }
  return out;
}

// The driver at reduced speed (6 m/s instead of 9.47: a cruise of 100 s, so a 60 s window
// holds one ramp edge or two) while every share wanders. On levels the wander weighs as much
// as the edges and healthy elasticities ran from -1 to 10; on 0.5 s changes a wander moves a
// share by at most 3 x 0.023 x 2 pi / 20 s x 0.5 s = 0.011 against the edge's a/g = 0.076: on
// a window with a single edge the slope is off by at most 0.011 / 0.076 = 0.14, so a healthy
// elasticity stays within 1 +- 0.25 (with the noise, and changes up to 1.5 s apart where a bin
// is missing), never under the 0.5 that flags, while the stuck one stays under 0.2.
TEST(EndStopDetector, AtReducedSpeedAWanderingShareIsNotAnEndStop) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const WanderRun r = run_with_wander(6.0, 0.75, seed, {});
    EXPECT_EQ(r.healthy_flagged, 0) << "seed " << seed;
    EXPECT_LT(r.worst_healthy_deviation, 0.25) << "seed " << seed;
    EXPECT_LT(r.worst_stuck_elasticity, 0.2) << "seed " << seed;
    EXPECT_GT(r.decided, 40) << "seed " << seed;  // every window with a ramp edge
  }
}

// A hoist with gentle ramps, 0.3 m/s^2 (steps of about 3.5 % of the tension, against the
// paper's 7.6 %), at 4 m/s: a ramp lasts 13 s, so a 60 s window holds both its edges, whose
// common movement (about 0.007) passes min_common_movement (0.004) as one edge of the paper's
// hoist does; a window with one gentle edge (about 0.003) is not decided. There the wander
// weighs 2.2 times as much against an edge as on the paper's hoist (0.011 / 0.035 = 0.31 at
// most): a healthy elasticity stays within 1 +- 0.45 with the noise, above the 0.5 that
// flags, and the stuck one under 0.2. A one-edge window would not do: with the threshold
// lowered to 0.0016 to let it decide, seed 4 flags a healthy cylinder in 27 windows.
TEST(EndStopDetector, AHoistWithGentleRampsDecidesOnTheWindowsThatHoldARamp) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const WanderRun r = run_with_wander(4.0, 0.3, seed, {});
    EXPECT_EQ(r.healthy_flagged, 0) << "seed " << seed;
    EXPECT_LT(r.worst_healthy_deviation, 0.45) << "seed " << seed;
    EXPECT_LT(r.worst_stuck_elasticity, 0.2) << "seed " << seed;
    EXPECT_GT(r.decided, 40) << "seed " << seed;  // the windows holding the first ramp
  }
}

// Two cylinders read the same pressure, a step at 10.3 s, sampled at 50 Hz on the same
// instants (odd hundredths: none on a bin boundary or the step) but in 0.2 s blocks whose
// phases differ by 0.1 s and delivered in a different order: the latest values differ by a
// block across the step, the binned snapshots do not.
TEST(PressureBins, CylindersDeliveredOutOfStepGiveTheSameSnapshots) {
  PressureBins bins(2);
  auto block = [](double t0) {
    std::vector<double> v;
    for (int i = 0; i < 10; ++i) v.push_back(t0 + 0.02 * i < 10.3 ? 6.0 : 6.5);
    return v;
  };
  std::vector<PressureSnapshot> out;
  for (int j = 0; j < 100; ++j) {
    const double t_a = 0.2 * j + 0.01, t_b = 0.2 * j + 0.11;
    for (auto& s : bins.push(1, t_b, 0.02, block(t_b))) out.push_back(s);
    for (auto& s : bins.push(0, t_a, 0.02, block(t_a))) out.push_back(s);
  }
  ASSERT_GT(out.size(), 35u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_NEAR(out[i].t_s, 0.25 + 0.5 * double(i), 1e-9);
    // The means of the same samples (summed in blocks split differently): to rounding.
    EXPECT_NEAR(out[i].pressure_mpa[0], out[i].pressure_mpa[1], 1e-12) << "bin at " << out[i].t_s;
  }
  // The bin [10, 10.5) holds 10.01 ... 10.29 at 6.0 and 10.31 ... 10.49 at 6.5.
  for (const auto& s : out)
    if (std::abs(s.t_s - 10.25) < 1e-9) {
      EXPECT_NEAR(s.pressure_mpa[0], (15 * 6.0 + 10 * 6.5) / 25, 1e-12);
    }
}

// A gap in one cylinder drops the bins it missed, nothing else; bad values are left out.
TEST(PressureBins, AGapDropsOnlyTheBinsItMissed) {
  PressureBins bins(2);
  std::vector<PressureSnapshot> out;
  for (int j = 0; j < 20; ++j) {
    const double t = 0.5 * j;
    std::vector<double> v(25, 6.0);
    if (j == 3) v[4] = std::nan("");
    for (auto& s : bins.push(0, t, 0.02, v)) out.push_back(s);
    if (j < 5 || j > 8)
      for (auto& s : bins.push(1, t, 0.02, std::vector<double>(25, 5.0))) out.push_back(s);
  }
  std::vector<double> times;
  for (const auto& s : out) {
    times.push_back(s.t_s);
    EXPECT_EQ(s.pressure_mpa[0], 6.0);
    EXPECT_EQ(s.pressure_mpa[1], 5.0);
  }
  // Bins 0-4 and 9-18 (bin 19 is still open): 5 + 10 snapshots, none of 5-8.
  EXPECT_EQ(times.size(), 15u);
  for (double t : times) EXPECT_FALSE(t > 2.5 && t < 4.5) << t;
  EXPECT_TRUE(PressureBinOptions{}.problems().empty());
  EXPECT_FALSE(PressureBinOptions{.bin_s = 0}.problems().empty());
}

TEST(EndStopDetector, BadSnapshotsAreRefusedWithAReason) {
  EndStopDetector d(4);
  const std::vector<double> ok{6.4, 6.4, 6.4, 6.4}, nan{6.4, NAN, 6.4, 6.4}, three{6.4, 6.4, 6.4};
  EXPECT_FALSE(d.push(0, ok));
  EXPECT_TRUE(d.push(0, ok));  // time does not increase
  EXPECT_TRUE(d.push(1, nan));
  EXPECT_TRUE(d.push(2, three));
  EXPECT_FALSE(d.evaluate().valid);
  EXPECT_TRUE(EndStopOptions{}.problems().empty());
  EXPECT_FALSE(EndStopOptions{.window_s = -1}.problems().empty());
  EXPECT_FALSE(EndStopOptions{.change_lag_s = 30}.problems().empty());  // > window_s / 4
}

}  // namespace
}  // namespace catenary::estimate
