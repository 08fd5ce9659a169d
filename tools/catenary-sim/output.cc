#include "output.h"

#include <algorithm>
#include <cstdio>
#include <ostream>

namespace catenary::sim {

void Table::print(std::ostream& out, const std::string& indent) const {
  std::vector<size_t> width(headers_.size(), 0);
  auto widen = [&](const std::vector<std::string>& row) {
    for (size_t i = 0; i < row.size() && i < width.size(); ++i) width[i] = std::max(width[i], row[i].size());
  };
  widen(headers_);
  for (const auto& r : rows_) widen(r);
  auto line = [&](const std::vector<std::string>& row) {
    out << indent;
    for (size_t i = 0; i < width.size(); ++i) {
      const std::string cell = i < row.size() ? row[i] : "";
      if (i) out << "  ";
      const std::string pad(width[i] - cell.size(), ' ');
      if (i == 0 && left_first_) out << cell << pad;
      else out << pad << cell;
    }
    out << '\n';
  };
  line(headers_);
  for (const auto& r : rows_) line(r);
}

std::string percent(double relative) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f", relative * 100);
  return buf;
}

nlohmann::json trip_summary_json(const model::SimulationResult& r) {
  nlohmann::json j;
  j["max_amp_mm"] = r.max_abs_displacement_m * 1e3;
  j["t_max_s"] = r.time_of_max_s;
  j["dominant_hz"] = r.dominant_frequency_hz ? nlohmann::json(*r.dominant_frequency_hz) : nlohmann::json(nullptr);
  j["steady_interval_s"] = r.steady_interval
                               ? nlohmann::json::array({r.steady_interval->start_s, r.steady_interval->end_s})
                               : nlohmann::json(nullptr);
  j["min_tension_n"] = r.min_tension_n;
  j["max_tension_n"] = r.max_tension_n;
  j["solver"] = {{"steps", r.solver.steps},
                 {"sweeps", r.solver.sweeps},
                 {"dense_solves", r.solver.dense_solves},
                 {"factorisations", r.solver.factorisations}};
  return j;
}

}  // namespace catenary::sim
