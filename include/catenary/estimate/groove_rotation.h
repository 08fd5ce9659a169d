// The wheels' rotation frequency from the grooves themselves, for when the winder sends
// neither speed nor position: the spectrum of the groove that deflects most, over its
// harmonic window, read as harmonics of one fundamental (rotation_from_spectrum).
#pragma once

#include <optional>
#include <span>

#include "catenary/estimate/amplitude_spectrum.h"
#include "catenary/estimate/harmonic_estimator.h"

namespace catenary::estimate {

// The rotation frequency in Hz, from the window of the sheave groove with the largest
// deflection amplitude, searched between 0.05 Hz and max_rotation_hz (the hoist's top speed
// / (2 pi R), with a margin). nullopt when no window holds 256 samples or no spectrum shows
// a rotation. The analyser keeps its FFT plans between calls (one per thread).
std::optional<double> rotation_from_grooves(std::span<const HarmonicEstimator> sheaves,
                                            double max_rotation_hz, SpectrumAnalyzer& analyser);

}  // namespace catenary::estimate
