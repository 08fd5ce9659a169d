// The response of one catenary over a ramp of the trip (constant c' != 0: accelerating or
// decelerating) in the instantaneous modes of the gyroscopic system (docs/model.md,
// "Acceleration and deceleration"). Along a ramp c, P and so eps and omega0 change slowly
// (by a few per cent over seconds against periods of a fraction of a second), so the modal
// amplitudes follow
//   alpha_k' = lambda_k(t) alpha_k + l_k(t) (0, F(t)/sqrt(m))
//   lambda_k = omega0 mu_k(eps) + (p'/2p) a_share_k - (rho c'/(m omega0)) accel_k,  p = P - rho c^2
// (the adiabatic approximation: the coupling of modes through the change of the modes
// themselves, of the order eps'/omega0 ~ 1e-3, is left out; the second term keeps the
// action of each mode as P - rho c^2 changes, the third is the rho c' G stiffness seen by the
// mode). Each mode is integrated exactly for a forcing linear between nodes (first-order
// hold: alpha+ = e^{lambda h} alpha + h[(phi1 - phi2) g + phi2 g+]), with the forcing's
// harmonic n scaled by 1/sinc^2(n theta' h/2) so that its fundamental, which the linear
// interpolant damps by sinc^2, is exact. lambda_k is frozen over sub-intervals of
// kSubIntervalS (trapezoidal average) and the projections interpolated linearly in between
// (over 2 s, eps moves by ~0.015 at the paper's hoist; against Newmark over the ramps the
// trip's maximum moves by 0.1-0.2 %, by 0.05 % at 0.5 s).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "catenary/model/cruise_response.h"
#include "catenary/model/excitation.h"
#include "catenary/model/gyroscopic_modes.h"
#include "catenary/model/hoist.h"
#include "catenary/model/speed_profile.h"

namespace catenary::model {

// The b-independent part of a ramp: the kinematics, the mean tension P_A (paper Eq. 3, so
// that P = b P_A) and the groove forcing at each node. Built once per trip and excitation
// and shared by every b.
struct RampForcing {
  double start_s = 0, step_s = 0;
  int steps = 0;                       // nodes 0..steps
  double accel_m_per_s2 = 0;           // c'
  std::vector<double> speed_m_per_s;   // c at each node
  std::vector<double> mean_tension_n;  // P_A
  // The forcing F = rho L (u_A X_A + u_B X_B) + rho u_C X_C (galerkin.h), harmonics scaled
  // for the first-order hold: X_A = e1'', X_B = e2'', X_C = 2c(e2' - e1') + c'(e2 - e1).
  std::vector<double> drum_accel, sheave_accel, moving;
  std::vector<double> boundary_m;      // e1 (1 - x/L) + e2 x/L, unscaled
};

// Nodes of the ramp [t0, t1] of `speed` (one segment of constant c'), no farther apart than
// max_step_s. The hoist, trip, payload and grooves as for a trip (simulation.h).
RampForcing ramp_forcing(const HoistParameters& hoist, const TripProfile& trip, const SpeedProfile& speed,
                         double payload_kg, const GrooveExcitation& drum, const GrooveExcitation& sheave,
                         double output_position, double t0_s, double t1_s, double max_step_s);

// The step a ramp needs: the forcing's highest harmonic moves by at most 0.5 rad per step
// (its fundamental is then exact, the linear interpolant's aliases at 2 pi/h +- Omega, above
// 11 Omega, carry below 0.8 % of it), y is sampled at least 12 times per period of f1 (the
// peak then by a parabola), and at most kMaxRampStepS. The modes' own oscillation is exact at
// any step.
inline constexpr double kMaxRampStepS = 0.05;
double ramp_step_s(double max_forcing_rad_per_s, double f1_hz);

struct RampResult {
  Peak peak;                           // of |y| over the ramp's nodes (time on the trip's clock)
  Eigen::VectorXd q, v;                // state at the ramp's end
};

// Integrates the ramp for imbalance b from the state (q0, v0) (empty: rest); the state at its
// end only when want_state. The table must cover eps along the ramp. Fails (nullopt) when
// P <= rho c^2 somewhere (critical speed) or eps leaves the table.
std::optional<RampResult> integrate_ramp(const RampForcing& ramp, double imbalance, const ModeTable& table,
                                         double length_m, double density_kg_per_m, const Eigen::VectorXd& q0,
                                         const Eigen::VectorXd& v0, bool want_state = true);

inline constexpr double kSubIntervalS = 2.0;

}  // namespace catenary::model
