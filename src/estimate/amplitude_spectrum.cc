#include "catenary/estimate/amplitude_spectrum.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <numeric>

namespace catenary::estimate {
namespace {

// The FFTW planner (plan creation and destruction) is not thread-safe; fftw_execute is.
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct SpectrumAnalyzer::Plan {
  std::size_t size = 0;
  double* in = nullptr;
  fftw_complex* out = nullptr;
  fftw_plan plan = nullptr;
  explicit Plan(std::size_t n) : size(n) {
    const std::lock_guard lock(fftw_planner_mutex());
    in = fftw_alloc_real(n);
    out = fftw_alloc_complex(n / 2 + 1);
    plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), in, out, FFTW_ESTIMATE);
  }
  ~Plan() {
    const std::lock_guard lock(fftw_planner_mutex());
    fftw_destroy_plan(plan);
    fftw_free(in);
    fftw_free(out);
  }
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;
};

SpectrumAnalyzer::SpectrumAnalyzer() = default;
SpectrumAnalyzer::~SpectrumAnalyzer() = default;
SpectrumAnalyzer::SpectrumAnalyzer(SpectrumAnalyzer&&) noexcept = default;
SpectrumAnalyzer& SpectrumAnalyzer::operator=(SpectrumAnalyzer&&) noexcept = default;

SpectrumAnalyzer::Plan& SpectrumAnalyzer::plan_for(std::size_t size) {
  auto& slot = plans_[size];
  if (!slot) slot = std::make_unique<Plan>(size);
  return *slot;
}

std::optional<Spectrum> SpectrumAnalyzer::amplitude(std::span<const double> x, double dt,
                                                    std::size_t pad_factor, std::string* error) {
  auto fail = [&](const char* why) -> std::optional<Spectrum> {
    if (error) *error = why;
    return std::nullopt;
  };
  const std::size_t n = x.size();
  if (n < 8) return fail("spectrum: fewer than 8 samples");
  if (!(std::isfinite(dt) && dt > 0)) return fail("spectrum: sample interval must be > 0 s");
  double sum = 0;
  for (double v : x) {
    if (!std::isfinite(v)) return fail("spectrum: a sample is not a finite number");
    sum += v;
  }
  const double mean = sum / double(n);
  std::size_t padded = 1;
  while (padded < std::max<std::size_t>(pad_factor, 1) * n) padded <<= 1;
  Plan& p = plan_for(padded);
  double gain = 0;  // coherent gain sum w
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * double(i) / double(n - 1));
    p.in[i] = (x[i] - mean) * w;
    gain += w;
  }
  std::fill(p.in + n, p.in + padded, 0.0);
  fftw_execute(p.plan);
  Spectrum s;
  s.bin_hz = 1.0 / (double(padded) * dt);
  s.amplitude.resize(padded / 2 + 1);
  for (std::size_t k = 0; k < s.amplitude.size(); ++k)
    s.amplitude[k] = 2.0 * std::hypot(p.out[k][0], p.out[k][1]) / gain;
  return s;
}

namespace {

// Largest amplitude among bins [lo, hi] and its index.
std::size_t argmax_in(const std::vector<double>& a, std::size_t lo, std::size_t hi) {
  hi = std::min(hi, a.size() - 1);
  std::size_t best = lo;
  for (std::size_t k = lo; k <= hi; ++k)
    if (a[k] > a[best]) best = k;
  return best;
}

// Peak position between bins: vertex of the parabola through the log amplitudes.
double refine_peak(const std::vector<double>& a, std::size_t k) {
  if (k == 0 || k + 1 >= a.size()) return double(k);
  const double lm = std::log(a[k - 1] + 1e-300), l0 = std::log(a[k] + 1e-300),
               lp = std::log(a[k + 1] + 1e-300);
  const double denom = lm - 2 * l0 + lp;
  if (!(denom < 0)) return double(k);
  return double(k) + std::clamp(0.5 * (lm - lp) / denom, -0.5, 0.5);
}

}  // namespace

SpectrumRotation rotation_from_spectrum(const Spectrum& s, const SpectrumRotationOptions& o) {
  SpectrumRotation r;
  const std::vector<double>& a = s.amplitude;
  if (a.size() < 8 || !(s.bin_hz > 0)) {
    r.reason = "spectrum too short";
    return r;
  }
  const double nyquist_hz = s.bin_hz * double(a.size() - 1);
  const auto first = static_cast<std::size_t>(std::ceil(o.min_hz / s.bin_hz));
  const auto last = static_cast<std::size_t>(std::floor(std::min(o.max_hz, nyquist_hz) / s.bin_hz));
  if (first < 1 || first >= last) {
    r.reason = "no candidate rotation frequency between min_hz and max_hz at this resolution";
    return r;
  }
  // Noise floor: the median amplitude over the candidate harmonics' band.
  std::vector<double> band(a.begin() + std::ptrdiff_t(first),
                           a.begin() + std::ptrdiff_t(std::min(a.size(), last * std::size_t(o.harmonic_count) + 1)));
  std::nth_element(band.begin(), band.begin() + std::ptrdiff_t(band.size() / 2), band.end());
  const double floor = band[band.size() / 2];
  // Harmonic sum over the candidate grid; harmonic n of a grid point is off by up to n/2 bins.
  // A candidate whose own fundamental is lost in the noise is a sub-harmonic (f/2 collects
  // the peaks of f and 2f as its 2nd and 4th): candidates with a fundamental above the noise
  // come first; only when none has one does the plain harmonic sum decide.
  double best_score = -1;
  std::size_t best = first;
  for (int pass = 0; pass < 2 && best_score < 0; ++pass) {
    for (std::size_t k = first; k <= last; ++k) {
      double score = 0, peak = 0;
      for (int n = 1; n <= o.harmonic_count; ++n) {
        const std::size_t centre = k * std::size_t(n), half = std::size_t(n) / 2;
        if (centre + half >= a.size()) break;
        const double h = a[argmax_in(a, centre - half, centre + half)];
        score += h;
        peak = std::max(peak, h);
      }
      // The fundamental must stand above the noise and be at least a tenth of the strongest
      // harmonic (leakage from a strong peak is far below that).
      if (pass == 0 && !(a[k] > o.min_peak_to_floor * floor && a[k] >= 0.1 * peak)) continue;
      if (score > best_score) best_score = score, best = k;
    }
  }
  double sum_w = 0, sum_wf = 0, strongest = 0;
  for (int n = 1; n <= o.harmonic_count; ++n) {
    const std::size_t centre = best * std::size_t(n), half = std::size_t(n);
    if (centre + half >= a.size()) break;
    const std::size_t k = argmax_in(a, centre - std::min(centre - 1, half), centre + half);
    if (!(a[k] > o.min_peak_to_floor * floor)) continue;
    const double f = refine_peak(a, k) * s.bin_hz / n;
    const double w = (n * a[k]) * (n * a[k]);
    sum_w += w, sum_wf += w * f;
    if (a[k] > strongest) strongest = a[k], r.strongest_harmonic = n;
  }
  if (!(sum_w > 0)) {
    r.reason = "no rotation harmonic stands above the noise";
    return r;
  }
  r.rotation_hz = sum_wf / sum_w;
  r.valid = true;
  return r;
}

}  // namespace catenary::estimate
