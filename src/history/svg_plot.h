// Plots as inline SVG for the report (internal): points, lines and error bars against a
// numeric x, horizontal lines and bands, axes with ticks and labels that carry their units.
// Text only; no script, no font but the page's.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace catenary::history::svg {

struct Series {
  std::string label;
  std::string color;                       // CSS colour
  std::vector<double> x;
  std::vector<std::optional<double>> y;    // nullopt: a gap
  std::vector<std::optional<double>> lo, hi;  // error bars (empty: none)
  bool line = true;                        // join the points
  bool points = true;
  bool dashed = false;
  double bar_width = 0;                    // > 0: bars from 0 to y, this wide in x units
};

struct HLine {
  double y = 0;
  std::string label;
  std::string color;
  bool dashed = true;
};

struct HBand {
  double y0 = 0, y1 = 0;
  std::string label;
  std::string color;   // fill, drawn translucent
};

struct Plot {
  std::string id;            // the svg element's id
  std::string title;
  std::string x_label;       // with its unit, e.g. "trip (number)"
  std::string y_label;       // e.g. "b = T_k / mean T (-)"
  std::vector<Series> series;
  std::vector<HLine> lines;
  std::vector<HBand> bands;
  std::optional<double> y_min, y_max;  // forced range (else from the data, lines and bands)
  std::optional<double> x_min, x_max;
  int width = 900, height = 320;
};

std::string render(const Plot& plot);

// Text escaped for HTML and SVG.
std::string escape(const std::string& text);

}  // namespace catenary::history::svg
