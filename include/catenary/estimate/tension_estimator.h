// Rope tensions from the equilibrator's cylinder pressures, and the imbalance coefficients
// b_k = T_k / mean(T) of paper Eq. (2) with the band they sweep over a window.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/estimate/sample_window.h"
#include "catenary/option_problems.h"

namespace catenary::estimate {

// T_k = p_k A_k + offset_k: p in MPa (x 1e6 -> Pa), the effective piston area in m^2, N.
struct CylinderConfig {
  double effective_area_m2 = 0;  // the paper's hoist: 0.0201 m^2 (160 mm bore)
  double offset_n = 0;
  bool operator==(const CylinderConfig&) const = default;  // a reload compares them (service/window_inputs.h)
};

double tension_from_pressure_n(const CylinderConfig& cylinder, double pressure_mpa);

struct TensionOptions {
  std::vector<CylinderConfig> cylinders;  // one per rope, index k-1 for rope k#
  double smoothing_time_constant_s = 2.0; // first-order low-pass of each T_k
  double band_window_s = 60;              // min/max of b_k over this window (about a trip)
  double band_record_interval_s = 0.1;    // b_k enters the band window at most this often
  double max_sample_age_s = 2.0;          // a cylinder older than this (vs the newest) is stale
  RateLimits rate = kPressureRates;       // pressure blocks at a rate outside are refused
  std::size_t max_band_entries = 0;       // bound of the band window in entries; 0: derived,
                                          // band_window_s / max(band_record_interval_s,
                                          // 1 / (n rate.max_hz)) + 1, n the cylinder count
  // Every problem, each naming its field (empty when usable).
  OptionProblems problems() const;
  bool operator==(const TensionOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct TensionEstimate {
  bool valid = false;
  std::string reason;
  double t_s = 0;                         // newest pressure sample
  std::vector<double> tension_n;          // smoothed T_k
  double mean_tension_n = 0;              // mean_k T_k (P_A of Eq. 3 when equalised)
  double total_tension_n = 0;             // sum_k T_k
  std::vector<double> imbalance;          // b_k = T_k / mean T (smoothed), sum b_k / n = 1
  std::vector<double> imbalance_min, imbalance_max;  // over the band window
  double band_covered_s = 0;              // how much of the band window holds values
};

class TensionEstimator {
 public:
  explicit TensionEstimator(TensionOptions options);

  // Pressure samples of cylinder `cylinder` (0-based: rope k# is k-1), MPa. Refused (counted,
  // with the reason): an unknown cylinder, NaN, non-increasing times, rates outside
  // options.rate.
  PushResult push_pressure(std::size_t cylinder, double t0_s, double dt_s,
                           std::span<const double> pressure_mpa);

  TensionEstimate estimate() const;
  // The latest raw (unsmoothed) pressure of each cylinder, MPa, once all have one.
  std::optional<std::vector<double>> latest_pressures_mpa() const;
  // The time of each cylinder's latest pressure, once all have one.
  std::optional<std::vector<double>> latest_times_s() const;
  std::size_t cylinder_count() const { return cylinders_.size(); }

 private:
  struct Cylinder {
    std::optional<double> last_t_s;
    double pressure_mpa = 0;
    double smoothed_tension_n = 0;
  };
  std::optional<std::string> stale_reason(double newest_t_s) const;
  void record_band(double t_s);

  TensionOptions options_;
  std::size_t max_band_entries_;
  std::vector<Cylinder> cylinders_;
  struct BandEntry {
    double t_s;
    std::vector<double> imbalance;
  };
  std::deque<BandEntry> band_;
};

}  // namespace catenary::estimate
