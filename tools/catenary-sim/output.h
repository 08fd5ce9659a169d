// Human-readable output: right-aligned tables with units in the headers.
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "catenary/model/simulation.h"

namespace catenary::sim {

class Table {
 public:
  explicit Table(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  // The first column (labels) left-aligned instead.
  void left_align_first() { left_first_ = true; }
  // Columns right-aligned to their widest cell, two spaces apart, after `indent`.
  void print(std::ostream& out, const std::string& indent = "  ") const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
  bool left_first_ = false;
};

// "+0.89" for a relative margin of 0.0089, in per cent with two decimals.
std::string percent(double relative);

// The outcome of one trip as JSON: max_amp_mm, t_max_s, dominant_hz (null when none),
// steady_interval_s, min_tension_n, max_tension_n and the solver's statistics.
nlohmann::json trip_summary_json(const model::SimulationResult& r);

}  // namespace catenary::sim
