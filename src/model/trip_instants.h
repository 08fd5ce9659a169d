// The span at one instant of a trip (private to the model library): kinematics, then the
// tension (paper Eqs. 2-4) and the groove motions (Eq. 6). Shared by the Newmark trip and
// the Newmark phases of the fast trip, so that both see the same instants.
#pragma once

#include <algorithm>
#include <cmath>

#include "catenary/model/excitation.h"
#include "catenary/model/galerkin.h"
#include "catenary/model/hoist.h"
#include "catenary/model/speed_profile.h"
#include "catenary/model/tension.h"

namespace catenary::model {

struct Instant {
  SpanState span;
  GrooveMotion e1, e2;
  double position_m = 0;
};

// Instants visited in increasing time order.
class TripInstants {
 public:
  TripInstants(const HoistParameters& hoist, const TripProfile& trip, const SpeedProfile& speed,
               double imbalance, double payload_kg, const GrooveExcitation& drum,
               const GrooveExcitation& sheave)
      : h_(hoist), trip_(trip), speed_(speed), b_(imbalance), payload_(payload_kg), drum_(drum),
        sheave_(sheave), per_radius_(1.0 / hoist.wheel_radius_m),
        max_order_(std::max(drum.max_order(), sheave.max_order())) {}

  Instant at(double t) {
    const KinematicState k = speed_.at(t, &segment_);
    const double up_accel = -k.accel_m_per_s2;  // c > 0: descending, so a_up = -dc/dt
    const double tension =
        b_ * mean_rope_tension_n(h_, payload_, hanging_length_m(h_, trip_, k.position_m), up_accel);
    // Drum and sheaves share the radius R, so one angle serves both grooves.
    trig_.advance(k.position_m * per_radius_);
    angle_.set(trig_.theta, k.speed_m_per_s * per_radius_, k.accel_m_per_s2 * per_radius_, trig_.sin_t,
               trig_.cos_t, max_order_);
    return Instant{{k.speed_m_per_s, k.accel_m_per_s2, tension}, drum_.at(angle_), sheave_.at(angle_),
                   k.position_m};
  }

 private:
  // sin and cos of the rotation angle, advanced by the small step in angle (a rotation by
  // dtheta, Taylor series to ~1e-20 for |dtheta| <= 0.05) rather than by a sincos call each
  // step; recomputed exactly every 1024 steps so rounding cannot accumulate.
  struct AngleTrig {
    double theta = 0, sin_t = 0, cos_t = 1;
    int since_exact = 1 << 30;
    void advance(double to) {
      const double d = to - theta;
      if (++since_exact >= 1024 || std::abs(d) > 0.05) {
        sin_t = std::sin(to);
        cos_t = std::cos(to);
        since_exact = 0;
      } else {
        // Constant reciprocals, not divisions: the compiler may not turn x / 6 into a product.
        constexpr double k1_6 = 1.0 / 6, k1_20 = 1.0 / 20, k1_12 = 1.0 / 12, k1_30 = 1.0 / 30;
        const double d2 = d * d;
        const double sin_d = d * (1 - d2 * k1_6 * (1 - d2 * k1_20));
        const double cos_d = 1 - 0.5 * d2 * (1 - d2 * k1_12 * (1 - d2 * k1_30));
        const double sn = sin_t * cos_d + cos_t * sin_d;
        cos_t = cos_t * cos_d - sin_t * sin_d;
        sin_t = sn;
      }
      theta = to;
    }
  };

  const HoistParameters& h_;
  const TripProfile& trip_;
  const SpeedProfile& speed_;
  double b_, payload_;
  const GrooveExcitation& drum_;
  const GrooveExcitation& sheave_;
  double per_radius_;
  int max_order_;
  size_t segment_ = 0;
  AngleTrig trig_;
  WheelAngle angle_;
};

}  // namespace catenary::model
