// The figures of catenary-sim, drawn by gnuplot through gnuplot-iostream. Every figure says
// under its title which excitation (the groove harmonics) and which model settings (damping
// included) it was computed with.
//  - sweep and curve (the paper's Fig. 9/10): (a) maximum amplitude against b with the
//    collision reference at half the clear spacing, (b) f1 (and f2) against b with the
//    excitation harmonics m f_rot;
//  - envelope: (a) each catenary's worst amplitude against the cruise speed, empty and full,
//    with the amplitude warning, (b) each adjacent pair's sum as a share of the clear
//    spacing with the collision warning; the safe speed ranges shaded.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace catenary::sim {

struct SweepPlotData {
  std::string title;
  std::vector<std::string> notes;    // lines under the title: excitation, settings
  std::vector<double> b, max_amp_mm, f1_hz, f2_hz;  // f2 may be empty
  double half_spacing_mm = 0;
  std::vector<double> harmonics_hz;  // m f_rot for m = 1, 2, ...
};

struct EnvelopePlotData {
  std::string title;
  std::vector<std::string> notes;
  std::vector<double> speeds;
  std::vector<int> catenaries;                                  // k of each series
  std::vector<std::vector<double>> empty_mm, full_mm;           // [catenary][speed]
  std::vector<std::vector<double>> pair_empty_pct, pair_full_pct;  // [pair][speed]
  double amplitude_warning_mm = 0, collision_warning_pct = 0;
  std::vector<std::pair<double, double>> safe_speeds;
};

// The gnuplot terminal for a file name: .png -> pngcairo, .svg -> svg. Empty when the
// extension is neither.
std::string plot_terminal(const std::string& file);

// The gnuplot executable found on PATH, or empty.
std::string find_gnuplot();

// Each draws into `file`; an empty string on success, else what went wrong (gnuplot's own
// messages included).
std::string plot_sweep(const std::string& file, const SweepPlotData& data);
std::string plot_envelope(const std::string& file, const EnvelopePlotData& data);

}  // namespace catenary::sim
