// Which imbalance values b a prediction runs for one rope's live band (docs/model.md, "Band
// samples"). Undamped, the response peaks sharply where a natural frequency meets an
// excitation harmonic, so an even grid alone could step over the worst case.
#pragma once

#include <vector>

#include "catenary/model/hoist.h"

namespace catenary::model {

// Natural frequencies f_1..f_kBandSampleModes are matched with the harmonics: the Galerkin
// frequencies equal the exact ones to 1e-4 for these at hoist speeds (model.md check 1),
// and higher modes are not excited by the harmonics a groove has.
inline constexpr int kBandSampleModes = 5;

// even_points values from b_lo to b_hi (the middle when 1), and every b inside the band at
// which the exact f_n at cruise (n = 1..kBandSampleModes) equals m c/(2 pi R) for an order m
// in `orders` (every harmonic present at the sheave or the drum, of any order). The tension
// at cruise, b P_A(l, a = 0), drifts with the hanging length l, so each such b is taken with
// P_A at the cruise's start, middle and end. Ascending, without duplicates.
std::vector<double> band_samples(const HoistParameters& hoist, const TripProfile& trip, double payload_kg,
                                 double b_lo, double b_hi, int even_points, const std::vector<int>& orders);

// The same b values, the likeliest worst first: by the detuning min |f_n - m f_rot| / (m f_rot)
// of the cruise's middle (n = 1..kBandSampleModes, m in `orders`), the smallest first. Only
// an order of evaluation (a band's worst found early lets TripPlan::run skip the segments of
// the others that cannot reach it); the worst over the band does not depend on it.
std::vector<double> worst_first(std::vector<double> samples, const HoistParameters& hoist, const TripProfile& trip,
                                double payload_kg, const std::vector<int>& orders);

}  // namespace catenary::model
