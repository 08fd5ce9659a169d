// The sweep's figure, drawn by gnuplot through gnuplot-iostream (the paper's Fig. 9/10):
// (a) maximum amplitude against b with the collision reference at half the clear spacing,
// (b) f1 and f2 against b with the excitation harmonics m f_rot.
#pragma once

#include <string>
#include <vector>

namespace catenary::sim {

struct SweepPlotData {
  std::string title;
  std::vector<double> b, max_amp_mm, f1_hz, f2_hz;
  double half_spacing_mm = 0;
  std::vector<double> harmonics_hz;  // m f_rot for m = 1, 2, ...
};

// The gnuplot terminal for a file name: .png -> pngcairo, .svg -> svg. Empty when the
// extension is neither.
std::string plot_terminal(const std::string& file);

// The gnuplot executable found on PATH, or empty.
std::string find_gnuplot();

// Draws the figure into `file`. Returns an empty string on success, else what went wrong
// (gnuplot's own messages included).
std::string plot_sweep(const std::string& file, const SweepPlotData& data);

}  // namespace catenary::sim
