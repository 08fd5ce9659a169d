#include "catenary/estimate/pressure_bins.h"

#include <cmath>

namespace catenary::estimate {

OptionProblems PressureBinOptions::problems() const {
  OptionProblems out;
  check_range(out, "bin_s", bin_s, 0.001, 60);
  if (max_pending < 1) out.push_back({"max_pending", "expected an integer >= 1"});
  return out;
}

PressureBins::PressureBins(std::size_t count, PressureBinOptions options)
    : count_(count), options_(options), open_(count), last_t_s_(count) {}

std::vector<PressureSnapshot> PressureBins::push(std::size_t k, double t0_s, double dt_s,
                                                 std::span<const double> p) {
  std::vector<PressureSnapshot> out;
  if (k >= count_ || !std::isfinite(t0_s) || !std::isfinite(dt_s)) return out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double t = t0_s + dt_s * double(i);
    if (!std::isfinite(p[i]) || !(p[i] > 0) || (last_t_s_[k] && !(t > *last_t_s_[k]))) continue;
    last_t_s_[k] = t;
    const auto bin = static_cast<std::int64_t>(std::floor(t / options_.bin_s));
    if (open_[k] && open_[k]->bin != bin) close(k, out);
    if (!open_[k]) open_[k] = Open{bin, 0, 0};
    open_[k]->sum += p[i];
    ++open_[k]->count;
  }
  return out;
}

// Moves cylinder k's open bin to the pending ones; emits every pending bin that all cylinders
// have closed (a bin some cylinder skipped, in a gap, is dropped once a later one completes).
void PressureBins::close(std::size_t k, std::vector<PressureSnapshot>& out) {
  const Open o = *open_[k];
  open_[k].reset();
  auto [it, added] = pending_.try_emplace(o.bin, std::vector<std::optional<double>>(count_));
  it->second[k] = o.sum / double(o.count);
  while (pending_.size() > options_.max_pending) pending_.erase(pending_.begin());
  for (auto p = pending_.begin(); p != pending_.end();) {
    bool complete = true;
    for (const auto& v : p->second) complete = complete && v.has_value();
    if (!complete) {
      ++p;
      continue;
    }
    PressureSnapshot s{(double(p->first) + 0.5) * options_.bin_s, {}};
    for (const auto& v : p->second) s.pressure_mpa.push_back(*v);
    out.push_back(std::move(s));
    p = pending_.erase(pending_.begin(), std::next(p));
  }
}

}  // namespace catenary::estimate
