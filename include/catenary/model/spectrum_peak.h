// The dominant frequency of a uniformly sampled signal.
#pragma once

#include <optional>
#include <vector>

namespace catenary::model {

// Frequency of the largest peak of the Hann-windowed amplitude spectrum above min_hz, Hz,
// refined between bins by a parabola through the log magnitudes (exact for a Gaussian peak,
// within a few thousandths of a bin for Hann). The mean is removed first. nullopt when fewer
// than 8 samples are given or the signal is constant.
std::optional<double> dominant_frequency_hz(const std::vector<double>& samples,
                                            double sample_interval_s, double min_hz = 0.05);

}  // namespace catenary::model
