// Time-aligned pressure snapshots for the EndStopDetector, from the cylinders' own streams.
// The streams arrive in blocks (50 Hz, 0.2 s blocks, each with its own latency): the latest
// value of each cylinder at a given moment can be a block older for one cylinder than for
// another, and across a ramp's edge that lag alone looks like a cylinder not following. Each
// cylinder's samples are averaged into bins of bin_s on a common clock (bin b covers
// [b bin_s, (b + 1) bin_s)); a snapshot is the bin's means once every cylinder has passed it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "catenary/option_problems.h"

namespace catenary::estimate {

struct PressureBinOptions {
  double bin_s = 0.5;             // the snapshots' interval
  std::size_t max_pending = 16;   // bins kept waiting for a late cylinder, oldest dropped
  OptionProblems problems() const;
};

struct PressureSnapshot {
  double t_s = 0;                  // the bin's middle
  std::vector<double> pressure_mpa;  // the bin's mean, per cylinder
};

class PressureBins {
 public:
  PressureBins(std::size_t cylinder_count, PressureBinOptions options = {});

  // Samples t0_s + i dt_s of one cylinder (0-based), MPa. Values not finite or <= 0 and
  // samples not after the cylinder's previous one are left out (the TensionEstimator reports
  // them). Returns the snapshots completed by these samples, oldest first.
  std::vector<PressureSnapshot> push(std::size_t cylinder, double t0_s, double dt_s,
                                     std::span<const double> pressure_mpa);

 private:
  struct Open {
    std::int64_t bin = 0;
    double sum = 0;
    std::size_t count = 0;
  };
  void close(std::size_t cylinder, std::vector<PressureSnapshot>& out);

  std::size_t count_;
  PressureBinOptions options_;
  std::vector<std::optional<Open>> open_;             // per cylinder, the bin being filled
  std::vector<std::optional<double>> last_t_s_;
  std::map<std::int64_t, std::vector<std::optional<double>>> pending_;  // closed bins' means
};

}  // namespace catenary::estimate
