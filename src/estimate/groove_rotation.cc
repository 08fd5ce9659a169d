#include "catenary/estimate/groove_rotation.h"

#include <string>
#include <vector>

namespace catenary::estimate {

namespace {
// Fewer samples give bins too coarse to tell a rotation of a few tenths of a hertz.
constexpr std::size_t kMinSamples = 256;
// Zero padding of the spectrum: finer bins for the peak search.
constexpr std::size_t kPadFactor = 4;
}  // namespace

std::optional<double> rotation_from_grooves(std::span<const HarmonicEstimator> sheaves,
                                            double max_rotation_hz, SpectrumAnalyzer& analyser) {
  const HarmonicEstimator* best = nullptr;
  double best_amp = 0;
  for (const HarmonicEstimator& h : sheaves) {
    const DeflectionAmplitude a = h.deflection_amplitude();
    if (a.valid && a.amplitude_mm > best_amp) best_amp = a.amplitude_mm, best = &h;
  }
  if (!best || best->window().samples().size() < kMinSamples) return std::nullopt;
  const auto& samples = best->window().samples();
  std::vector<double> e;
  e.reserve(samples.size());
  for (const auto& s : samples) e.push_back(s.value);
  const double dt = (samples.back().t_s - samples.front().t_s) / double(samples.size() - 1);
  std::string error;
  const auto spectrum = analyser.amplitude(e, dt, kPadFactor, &error);
  if (!spectrum) return std::nullopt;
  const SpectrumRotation rot = rotation_from_spectrum(*spectrum, {.min_hz = 0.05, .max_hz = max_rotation_hz});
  if (!rot.valid) return std::nullopt;
  return rot.rotation_hz;
}

}  // namespace catenary::estimate
