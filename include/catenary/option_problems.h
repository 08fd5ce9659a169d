// What an options struct says is wrong with it. Every options struct of the project checks
// itself in one place (`problems()`, the Ceres Options::IsValid shape) and returns each
// problem with the field it is about; a configuration reader adds the key path the field was
// read from ("/estimation/harmonic_window_s: expected a number in [2, 600], found 1").
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace catenary {

struct OptionProblem {
  std::string field;  // the struct's field, e.g. "window_s"
  std::string what;   // e.g. "expected a number in [2, 600], found 1"
};
using OptionProblems = std::vector<OptionProblem>;

namespace detail {
inline std::string option_number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace detail

// Appends a problem unless min <= v <= max (and v is finite). An exclusive bound is written
// as "> min" or "< max".
inline void check_range(OptionProblems& out, const char* field, double v, double min, double max,
                        bool min_exclusive = false) {
  const bool ok = std::isfinite(v) && (min_exclusive ? v > min : v >= min) && v <= max;
  if (ok) return;
  const std::string found = ", found " + detail::option_number_text(v);
  if (max >= 1e308)
    out.push_back({field, std::string("expected a number ") + (min_exclusive ? "> " : ">= ") +
                              detail::option_number_text(min) + found});
  else if (min_exclusive)
    out.push_back({field, "expected a number > " + detail::option_number_text(min) + " and <= " +
                              detail::option_number_text(max) + found});
  else
    out.push_back({field, "expected a number in [" + detail::option_number_text(min) + ", " +
                              detail::option_number_text(max) + "]" + found});
}

// Appends a problem unless v is finite.
inline void check_finite(OptionProblems& out, const char* field, double v) {
  if (!std::isfinite(v)) out.push_back({field, "expected a finite number, found " + detail::option_number_text(v)});
}

}  // namespace catenary
