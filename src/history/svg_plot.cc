#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace catenary::history::svg {

namespace {

constexpr double kLeft = 70, kRight = 250, kTop = 30, kBottom = 50;  // margins, px (legend right)

std::string fmt(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// A "nice" tick step for a range: 1, 2 or 5 times a power of ten, about 5 ticks.
double nice_step(double range) {
  if (!(range > 0)) return 1;
  const double raw = range / 5;
  const double p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

std::string tick_text(double v, double step) {
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt(std::abs(v) < step * 1e-9 ? 0.0 : v, std::clamp(decimals, 0, 6));
}

}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string render(const Plot& p) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : p.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      for (const auto* v : {&s.y, &s.lo, &s.hi})
        if (i < v->size() && (*v)[i]) y0 = std::min(y0, *(*v)[i]), y1 = std::max(y1, *(*v)[i]);
    }
  }
  for (const HLine& l : p.lines) y0 = std::min(y0, l.y), y1 = std::max(y1, l.y);
  for (const HBand& b : p.bands) y0 = std::min({y0, b.y0, b.y1}), y1 = std::max({y1, b.y0, b.y1});
  if (p.x_min) x0 = *p.x_min;
  if (p.x_max) x1 = *p.x_max;
  if (p.y_min) y0 = *p.y_min;
  if (p.y_max) y1 = *p.y_max;
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (x1 <= x0) x0 -= 0.5, x1 += 0.5;
  if (y1 <= y0) y0 -= 0.5 * std::max(1e-3, std::abs(y0)), y1 += 0.5 * std::max(1e-3, std::abs(y1));
  const double pad = 0.05 * (y1 - y0);
  if (!p.y_min) y0 -= pad;
  if (!p.y_max) y1 += pad;
  const double W = p.width, H = p.height;
  const double pw = W - kLeft - kRight, ph = H - kTop - kBottom;
  auto X = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return kTop + (y1 - std::clamp(y, y0, y1)) / (y1 - y0) * ph; };

  std::string o;
  o += "<svg id=\"" + escape(p.id) + "\" class=\"plot\" width=\"" + fmt(W, 0) + "\" height=\"" + fmt(H, 0) +
       "\" viewBox=\"0 0 " + fmt(W, 0) + " " + fmt(H, 0) + "\" role=\"img\" aria-label=\"" + escape(p.title) + "\">\n";
  o += "<title>" + escape(p.title) + "</title>\n";
  o += "<text x=\"" + fmt(kLeft) + "\" y=\"18\" class=\"plot-title\">" + escape(p.title) + "</text>\n";
  // Bands and the frame.
  for (const HBand& b : p.bands) {
    const double ya = Y(std::max(b.y0, b.y1)), yb = Y(std::min(b.y0, b.y1));
    o += "<rect x=\"" + fmt(kLeft) + "\" y=\"" + fmt(ya) + "\" width=\"" + fmt(pw) + "\" height=\"" + fmt(yb - ya) +
         "\" fill=\"" + b.color + "\" fill-opacity=\"0.15\"><title>" + escape(b.label) + "</title></rect>\n";
  }
  o += "<rect x=\"" + fmt(kLeft) + "\" y=\"" + fmt(kTop) + "\" width=\"" + fmt(pw) + "\" height=\"" + fmt(ph) +
       "\" fill=\"none\" stroke=\"#444\"/>\n";
  // Ticks.
  const double xs = std::max(1.0, nice_step(x1 - x0)), ys = nice_step(y1 - y0);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) {
    o += "<line x1=\"" + fmt(X(v)) + "\" y1=\"" + fmt(kTop + ph) + "\" x2=\"" + fmt(X(v)) + "\" y2=\"" + fmt(kTop + ph + 4) +
         "\" stroke=\"#444\"/><text x=\"" + fmt(X(v)) + "\" y=\"" + fmt(kTop + ph + 16) + "\" text-anchor=\"middle\" class=\"tick\">" +
         tick_text(v, xs) + "</text>\n";
  }
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9 * std::abs(y1); v += ys) {
    o += "<line x1=\"" + fmt(kLeft - 4) + "\" y1=\"" + fmt(Y(v)) + "\" x2=\"" + fmt(kLeft + pw) + "\" y2=\"" + fmt(Y(v)) +
         "\" stroke=\"#ddd\"/><text x=\"" + fmt(kLeft - 6) + "\" y=\"" + fmt(Y(v) + 4) + "\" text-anchor=\"end\" class=\"tick\">" +
         tick_text(v, ys) + "</text>\n";
  }
  o += "<text x=\"" + fmt(kLeft + pw / 2) + "\" y=\"" + fmt(H - 10) + "\" text-anchor=\"middle\" class=\"axis-label\">" +
       escape(p.x_label) + "</text>\n";
  o += "<text transform=\"translate(16 " + fmt(kTop + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\" class=\"axis-label\">" +
       escape(p.y_label) + "</text>\n";
  // Lines, then series.
  double legend_y = kTop + 10;
  auto legend = [&](const std::string& color, const std::string& label, bool dashed) {
    o += "<line x1=\"" + fmt(kLeft + pw + 10) + "\" y1=\"" + fmt(legend_y) + "\" x2=\"" + fmt(kLeft + pw + 30) + "\" y2=\"" +
         fmt(legend_y) + "\" stroke=\"" + color + "\" stroke-width=\"2\"" + (dashed ? " stroke-dasharray=\"5 3\"" : "") +
         "/><text x=\"" + fmt(kLeft + pw + 34) + "\" y=\"" + fmt(legend_y + 4) + "\" class=\"legend\">" + escape(label) + "</text>\n";
    legend_y += 16;
  };
  for (const HLine& l : p.lines) {
    if (l.y < y0 || l.y > y1) continue;
    o += "<line x1=\"" + fmt(kLeft) + "\" y1=\"" + fmt(Y(l.y)) + "\" x2=\"" + fmt(kLeft + pw) + "\" y2=\"" + fmt(Y(l.y)) +
         "\" stroke=\"" + l.color + "\" stroke-width=\"1.5\"" + (l.dashed ? " stroke-dasharray=\"6 4\"" : "") + "/>\n";
    legend(l.color, l.label, l.dashed);
  }
  for (const HBand& b : p.bands) legend(b.color, b.label, false);
  for (const Series& s : p.series) {
    std::string path;
    bool pen = false;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (i >= s.y.size() || !s.y[i]) {
        pen = false;
        continue;
      }
      path += (pen ? " L" : " M") + fmt(X(s.x[i])) + " " + fmt(Y(*s.y[i]));
      pen = true;
    }
    if (s.line && !path.empty())
      o += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.5\"" +
           (s.dashed ? " stroke-dasharray=\"4 3\"" : "") + "/>\n";
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (i < s.lo.size() && i < s.hi.size() && s.lo[i] && s.hi[i])
        o += "<line x1=\"" + fmt(X(s.x[i])) + "\" y1=\"" + fmt(Y(*s.lo[i])) + "\" x2=\"" + fmt(X(s.x[i])) + "\" y2=\"" +
             fmt(Y(*s.hi[i])) + "\" stroke=\"" + s.color + "\" stroke-opacity=\"0.6\"/>\n";
      if (s.bar_width > 0 && i < s.y.size() && s.y[i]) {
        const double xa = X(s.x[i] - s.bar_width / 2), xb = X(s.x[i] + s.bar_width / 2);
        o += "<rect x=\"" + fmt(xa) + "\" y=\"" + fmt(Y(*s.y[i])) + "\" width=\"" + fmt(xb - xa) + "\" height=\"" +
             fmt(Y(std::max(y0, 0.0)) - Y(*s.y[i])) + "\" fill=\"" + s.color + "\" fill-opacity=\"0.7\"/>\n";
        continue;
      }
      if (s.points && i < s.y.size() && s.y[i])
        o += "<circle cx=\"" + fmt(X(s.x[i])) + "\" cy=\"" + fmt(Y(*s.y[i])) + "\" r=\"3\" fill=\"" + s.color + "\"/>\n";
    }
    legend(s.color, s.label, s.dashed);
  }
  o += "</svg>\n";
  return o;
}

}  // namespace catenary::history::svg
