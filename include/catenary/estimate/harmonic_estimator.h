// Excitation harmonics of one groove channel (a head sheave or the drum): paper Eq. (6),
//   e(theta) = e0 + sum_{n=1..H} a_n sin(n theta + phi_n),   theta = s / R,
// fitted by linear least squares against the measured rotation angle, so the estimate
// holds while the speed changes.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/estimate/rotation_tracker.h"
#include "catenary/estimate/sample_window.h"
#include "catenary/option_problems.h"

namespace catenary::estimate {

struct HarmonicOptions {
  double window_s = 20;           // sliding window of the fit
  int harmonic_count = 5;         // H
  double min_turns = 2;           // the window must cover this many revolutions
  std::size_t min_samples = 64;
  double robust_quantile = 0.005; // amplitude = (Q(1 - q) - Q(q)) / 2 of the window
  double chunk_s = 1.0;           // the sums are kept per chunk of this length; the fit
                                  // window is the chunks that start within window_s
  RateLimits rate = kDeflectionRates;  // blocks at a rate outside these are refused
  std::size_t max_samples = 0;    // the sample window's bound; 0: derived, the most samples
                                  // window_s + chunk_s holds at rate.max_hz
  // Every problem, each naming its field (empty when usable).
  OptionProblems problems() const;
  bool operator==(const HarmonicOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct Harmonic {
  int order = 0;              // n
  double amplitude_mm = 0;    // a_n >= 0
  double phase_rad = 0;       // phi_n in (-pi, pi], model.md convention a sin(n theta + phi)
};

// Half the robust peak-to-peak of the window: how the paper states a groove's deflection
// (Table 2). The quantiles ignore up to q of the samples at either end, so a spike does not
// move it.
struct DeflectionAmplitude {
  bool valid = false;
  std::string reason;
  double amplitude_mm = 0;
  std::size_t sample_count = 0;
};

struct HarmonicEstimate {
  bool valid = false;
  std::string reason;                   // why not valid
  RotationSource angle_source = RotationSource::kNone;
  double t_start_s = 0, t_end_s = 0;    // first and last sample used
  std::size_t sample_count = 0;
  double turns = 0;                     // |theta_end - theta_start| / (2 pi)
  double rotation_hz = 0;               // mean over the window: turns / duration
  double offset_mm = 0;                 // e0
  std::vector<Harmonic> harmonics;      // n = 1..H
  double residual_rms_mm = 0;           // of the fit: the noise plus what is not harmonic
  DeflectionAmplitude deflection;       // half the robust peak-to-peak, same window
  // Harmonic n (1-based), or nullptr when not estimated.
  const Harmonic* harmonic(int n) const;
};

class HarmonicEstimator {
 public:
  explicit HarmonicEstimator(HarmonicOptions options = {});
  ~HarmonicEstimator();  // out of line: Chunk is complete only in the .cc
  HarmonicEstimator(const HarmonicEstimator&);
  HarmonicEstimator(HarmonicEstimator&&) noexcept;
  HarmonicEstimator& operator=(const HarmonicEstimator&);
  HarmonicEstimator& operator=(HarmonicEstimator&&) noexcept;

  // Deflection samples in mm (interface: in/sheave/<k>/deflection, in/drum/deflection).
  // Refused (counted in the result, with the reason): NaN, non-increasing times, and blocks
  // whose rate 1/dt is outside options.rate.
  PushResult push(double t0_s, double dt_s, std::span<const double> deflection_mm);
  PushResult push(double t_s, double deflection_mm) { return push(t_s, 0.0, {&deflection_mm, 1}); }

  // The fit over the window against the tracker's angle. Samples newer than the tracker's
  // newest angle, or older than its last gap, are left out (the window then ends earlier).
  // Each sample enters its chunk's sums once, when its angle becomes known: the power sums
  // sum_i e^{i k theta_i} (k = 1..2H), which give every Gram term of the normal equations
  // (sin a sin b = [cos(a - b) - cos(a + b)] / 2, ...), and sum_i y_i e^{i n theta_i}
  // (n = 1..H). Expiring samples drop out with their chunk: nothing is subtracted, so no
  // rounding drifts and no re-summation is needed. A publish costs a sum of chunks, one
  // (2H+1)^2 LDLT solve and the quantiles from per-chunk extreme lists (exact).
  // The tracker must stay the same between calls (a new stretch of angle restarts the sums).
  HarmonicEstimate estimate(const RotationTracker& rotation);

  // The fit at a constant rotation frequency, theta = 2 pi f (t - t_end): for a channel
  // without speed or position, with f from rotation_from_spectrum (source kSpectrum).
  HarmonicEstimate estimate_at_rotation_hz(double rotation_hz) const;

  // Half the robust peak-to-peak of every sample in the window (not only the fitted ones).
  DeflectionAmplitude deflection_amplitude() const;
  // The window's samples, e.g. for the spectrum: the last window_s + chunk_s of them (so
  // that the oldest chunk of the fit is whole), at most max_samples (docs/estimators.md).
  const SampleWindow& window() const { return window_; }
  const HarmonicOptions& options() const { return options_; }

 private:
  struct Chunk;
  struct Sums;
  using ChunkList = std::vector<Chunk>;
  void accumulate(std::span<const double> t_s, std::span<const double> e_mm,
                  std::span<const double> theta_rad, double chunk_s, ChunkList& into,
                  double e_ref_mm) const;
  HarmonicEstimate solve(const ChunkList& chunks, double e_ref_mm, RotationSource source) const;
  DeflectionAmplitude chunk_deflection();
  HarmonicOptions options_;
  SampleWindow window_;
  ChunkList chunks_;                       // ascending in time, of the present angle stretch
  std::optional<double> stretch_start_s_;  // tracker's continuous_since_s for chunks_
  std::optional<double> accumulated_to_s_; // last sample already in chunks_
  double e_ref_mm_ = 0;                    // subtracted from e: keeps sum y^2 small
  std::vector<double> scratch_t_, scratch_e_, scratch_theta_;  // reused: no allocation per publish
  std::vector<double> scratch_values_, scratch_heads_;         // chunk_deflection's, likewise
  std::vector<std::size_t> scratch_next_;
  std::vector<const Chunk*> scratch_lists_;
};

// Half the robust peak-to-peak of the values, (Q(1 - q) - Q(q)) / 2.
DeflectionAmplitude robust_half_peak_to_peak(std::span<const double> values_mm, double quantile);
// The same, reordering `values_mm` in place (no copy).
DeflectionAmplitude robust_half_peak_to_peak_in_place(std::span<double> values_mm, double quantile);

}  // namespace catenary::estimate
