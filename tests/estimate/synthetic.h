// Synthetic hoist signals with known truth and seeded noise, for the estimator tests.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "catenary/estimate/harmonic_estimator.h"
#include "catenary/estimate/rotation_tracker.h"
#include "catenary/model/speed_profile.h"

namespace catenary::testing {

inline constexpr double kPaperRadiusM = 2.25;       // R, Table 3
inline constexpr double kPaperCruiseMPerS = 9.47;   // c at cruise
inline constexpr double kDeflectionRateHz = 500;    // laser sensors
inline constexpr double kSpeedRateHz = 50;          // winder speed stream

// e(theta) = sum a_n sin(n theta + phi_n), model.md Eq. (6), mm.
inline double groove_mm(const std::vector<estimate::Harmonic>& h, double theta) {
  double e = 0;
  for (const auto& x : h) e += x.amplitude_mm * std::sin(x.order * theta + x.phase_rad);
  return e;
}

// Feeds [0, t_end_s) of a speed profile to the tracker (50 Hz) and the groove deflection
// e(s(t)/R) + N(0, sigma) to the estimator (500 Hz), in interleaved 0.1 s blocks as a
// gateway would send them. A block of speed covers its deflection block before it is sent.
inline void feed(estimate::RotationTracker* rotation, estimate::HarmonicEstimator& groove,
                 const model::SpeedProfile& profile, const std::vector<estimate::Harmonic>& h,
                 double t_end_s, double sigma_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mm);
  constexpr double kBlockS = 0.1;
  const int speed_per_block = int(std::lround(kBlockS * kSpeedRateHz));
  const int defl_per_block = int(std::lround(kBlockS * kDeflectionRateHz));
  for (int b = 0; b * kBlockS < t_end_s - 1e-9; ++b) {
    const double t0 = b * kBlockS;
    if (rotation) {
      std::vector<double> c(std::size_t(speed_per_block + 1));
      // The speed block reaches one sample past the deflection block (its end point).
      for (int i = 0; i <= speed_per_block; ++i)
        c[std::size_t(i)] = profile.at(t0 + i / kSpeedRateHz).speed_m_per_s;
      std::span<const double> fresh(c);
      if (b > 0) fresh = fresh.subspan(1);  // the first sample was sent with the last block
      rotation->push_speed(b > 0 ? t0 + 1 / kSpeedRateHz : t0, 1 / kSpeedRateHz, fresh);
    }
    std::vector<double> e(static_cast<std::size_t>(defl_per_block));
    for (int i = 0; i < defl_per_block; ++i) {
      const double t = t0 + i / kDeflectionRateHz;
      e[std::size_t(i)] = groove_mm(h, profile.at(t).position_m / kPaperRadiusM) + noise(rng);
    }
    groove.push(t0, 1 / kDeflectionRateHz, e);
  }
}

inline estimate::RotationTracker paper_tracker() {
  estimate::RotationTrackerOptions o;
  o.wheel_radius_m = kPaperRadiusM;
  return estimate::RotationTracker(o);
}

// Phase difference wrapped to (-pi, pi].
inline double phase_error_rad(double a, double b) {
  return std::remainder(a - b, 2 * 3.14159265358979323846);
}

}  // namespace catenary::testing

namespace catenary::testing {

// The paper's trip (670 m at 9.47 m/s, 0.75 m/s^2 both ways), descending.
inline model::TripProfile paper_trip_profile() {
  return {670, kPaperCruiseMPerS, 0.75, 0.75, model::TripDirection::kDescending};
}

}  // namespace catenary::testing
