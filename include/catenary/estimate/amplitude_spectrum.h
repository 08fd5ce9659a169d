// Amplitude spectrum of a uniformly sampled channel (FFTW), and the rotation frequency read
// off it when the winder sends neither speed nor position.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace catenary::estimate {

struct Spectrum {
  double bin_hz = 0;                 // frequency of bin k is k * bin_hz
  std::vector<double> amplitude;     // in the samples' unit (mm for deflection), bins 0..n/2
};

// Hann-windowed, mean-removed amplitude spectrum, amplitude-corrected by the window's
// coherent gain (sum w / 2), so that a sine of amplitude A centred on a bin reads A (between
// bins down to 0.85 A, the Hann scalloping loss). Zero-padded to the next power of two at
// least pad_factor times the record (finer bins for peak picking; display uses 1).
// FFTW plans are made once per padded size and kept; planning is serialised by a global
// mutex (the FFTW planner is not thread-safe). One analyser per thread.
class SpectrumAnalyzer {
 public:
  SpectrumAnalyzer();
  ~SpectrumAnalyzer();
  SpectrumAnalyzer(const SpectrumAnalyzer&) = delete;
  SpectrumAnalyzer& operator=(const SpectrumAnalyzer&) = delete;
  // Movable: the plans go with it (an estimator set carried over a reload).
  SpectrumAnalyzer(SpectrumAnalyzer&&) noexcept;
  SpectrumAnalyzer& operator=(SpectrumAnalyzer&&) noexcept;

  // nullopt (with *error) when fewer than 8 samples, a non-finite sample, or dt_s <= 0.
  std::optional<Spectrum> amplitude(std::span<const double> samples, double sample_interval_s,
                                    std::size_t pad_factor, std::string* error);

 private:
  struct Plan;
  Plan& plan_for(std::size_t size);
  std::map<std::size_t, std::unique_ptr<Plan>> plans_;
};

struct SpectrumRotationOptions {
  double min_hz = 0.05;       // lowest rotation frequency considered
  double max_hz = 2.0;        // highest (the hoist's top speed / (2 pi R), with margin)
  int harmonic_count = 5;     // harmonics summed per candidate
  double min_peak_to_floor = 8;  // strongest harmonic over the median spectrum level
};

struct SpectrumRotation {
  bool valid = false;
  std::string reason;
  double rotation_hz = 0;
  int strongest_harmonic = 0;     // which harmonic carried most of the estimate
};

// The fundamental f_rot of a signal made of harmonics of the rotation: the candidate f in
// [min_hz, max_hz] maximising the harmonic sum S(f) = sum_n |X(n f)|, refined by a
// log-parabola through each harmonic's peak (f_n / n, weighted by (n |X_n|)^2, the inverse
// variance of f_n / n). Constant speed over the record is assumed. When only one harmonic
// is present, f, f/2 and 2f cannot be told apart: the 1st harmonic (run-out) decides.
SpectrumRotation rotation_from_spectrum(const Spectrum& spectrum,
                                        const SpectrumRotationOptions& options = {});

}  // namespace catenary::estimate
