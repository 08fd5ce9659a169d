// Natural frequencies of a catenary as a travelling string at constant c and P.
#pragma once

#include <vector>

namespace catenary::model {

// f_n = n (P/rho - c^2) / (2 L sqrt(P/rho)), Hz: exact for the travelling string with fixed
// ends (docs/model.md). 0 at or beyond the critical speed c^2 = P/rho.
double exact_natural_frequency_hz(int mode, double tension_n, double speed_m_per_s,
                                  double density_kg_per_m, double length_m);

// The tension P at which the exact f_n equals f_hz at speed c: with u = sqrt(P/rho),
//   f = n (u^2 - c^2) / (2 L u)  =>  u = L f / n + sqrt((L f / n)^2 + c^2),  P = rho u^2.
double tension_for_frequency_n(int mode, double frequency_hz, double speed_m_per_s,
                               double density_kg_per_m, double length_m);

// The first `count` exact frequencies f_1..f_count.
std::vector<double> exact_natural_frequencies_hz(int count, double tension_n,
                                                 double speed_m_per_s, double density_kg_per_m,
                                                 double length_m);

// The lowest `count` natural frequencies of the N-mode Galerkin system at constant c, P
// (c' = 0): the positive imaginary parts of the eigenvalues of the gyroscopic state-space
// matrix [[0, I], [-M^-1 K, -M^-1 C]], ascending, in Hz. Zero frequencies (critical speed)
// are reported as 0.
std::vector<double> galerkin_natural_frequencies_hz(int mode_count, int count,
                                                    double tension_n, double speed_m_per_s,
                                                    double density_kg_per_m, double length_m);

}  // namespace catenary::model
