// A tension-equilibrator cylinder that has stopped equalising (piston at an end stop), from
// the pressures alone. An equalising cylinder's pressure follows the common movement of the
// others (acceleration, rope mass through the trip) in proportion: p_k ~ b p_common, i.e. an
// elasticity d ln p_k / d ln p_common of 1 whatever its fixed imbalance b. A piston on its
// stop carries the change mechanically: its pressure stays put or drifts on its own, the
// elasticity falls far from 1 while its share b_k drifts.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "catenary/option_problems.h"

namespace catenary::estimate {

struct EndStopOptions {
  double window_s = 60;                     // regression window, about a trip's ramps
  double min_common_movement = 0.01;        // detrended std / mean of the reference, below:
                                            // "not decidable" (cruise only, rest)
  double max_elasticity_deviation = 0.5;    // elasticity below 1 - this: flagged
  std::size_t min_samples = 50;
  double max_snapshot_hz = 100;             // a snapshot sooner than half of 1 / this after the
                                            // previous is refused
  std::size_t max_snapshots = 0;            // bound of the window; 0: derived,
                                            // floor(window_s * max_snapshot_hz) + 1
  // Every problem, each naming its field (empty when usable).
  OptionProblems problems() const;
};

struct CylinderEqualisation {
  bool decidable = false;
  bool stopped_equalising = false;   // the alarm condition `equalizer/cylinder-<k>`
  double elasticity = 0;             // slope of p_k on the reference, times mean ref / mean p_k
  double correlation = 0;            // of the detrended p_k and reference
  double common_movement = 0;        // detrended std / mean of its reference
  double share_min = 0, share_max = 0;  // b_k = p_k / mean p over the window (equal areas)
};

struct EqualisationEstimate {
  bool valid = false;
  std::string reason;                // why nothing could be decided
  std::vector<CylinderEqualisation> cylinders;
  std::size_t sample_count = 0;
};

// Takes time-aligned pressure snapshots (e.g. TensionEstimator::latest_pressures_mpa() at a
// fixed rate) and regresses each cylinder's pressure on the mean of the others over the
// window, both detrended linearly in time so that a slow drift of the common level does not
// count as following. A flagged cylinder is removed from the others' reference and the rest
// re-evaluated, so one stuck piston does not make its neighbours look wrong.
class EndStopDetector {
 public:
  EndStopDetector(std::size_t cylinder_count, EndStopOptions options = {});

  // One snapshot: pressures of every cylinder at t_s, MPa. Refused (with reason) when the
  // count differs, a value is not finite or > 0, or t_s does not increase or follows the
  // previous snapshot by less than half of 1 / max_snapshot_hz. The window keeps window_s
  // and at most max_snapshots snapshots.
  std::optional<std::string> push(double t_s, std::span<const double> pressure_mpa);

  EqualisationEstimate evaluate() const;

 private:
  struct Snapshot {
    double t_s;
    std::vector<double> p;
  };
  std::size_t count_;
  EndStopOptions options_;
  std::size_t max_snapshots_;
  std::deque<Snapshot> window_;
};

}  // namespace catenary::estimate
