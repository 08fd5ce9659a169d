// A tension-equilibrator cylinder that has stopped equalising (piston at an end stop), from
// the pressures alone. An equalising cylinder's pressure follows the common movement of the
// others (acceleration, rope mass through the trip) in proportion: p_k ~ b p_common, i.e. an
// elasticity d ln p_k / d ln p_common of 1 whatever its fixed imbalance b. A piston on its
// stop carries the change mechanically: its pressure stays put or drifts on its own, the
// elasticity falls far from 1 while its share b_k drifts.
// The regression is on changes over change_lag_s (0.5 s), not on levels: the common movement
// is fast (a ramp's start or end steps P_A by m a, +-7.6 % on the paper's hoist, at once),
// while an equalising share wanders slowly (b_k fluctuates by several per cent over 20-120 s).
// On levels, over a window with few ramp edges (a slow trip's long cruise), that wander weighs
// as much as the ramps and throws the elasticity of a healthy cylinder anywhere between -1
// and 10; over 0.5 s it moves a share by at most 1.1 %, and the ramp edges dominate the sums.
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
  double change_lag_s = 0.5;                // the changes regressed: p(t) - p(t - lag), the
                                            // earlier snapshot at most 3 lag before
  double min_common_movement = 0.004;       // rms of the reference's centred changes / its
                                            // mean, below: "not decidable" (cruise, rest); one
                                            // ramp edge in 60 s at 2 Hz gives about 0.006
  double max_elasticity_deviation = 0.5;    // elasticity below 1 - this: flagged
  std::size_t min_samples = 50;
  double max_snapshot_hz = 100;             // a snapshot sooner than half of 1 / this after the
                                            // previous is refused
  std::size_t max_snapshots = 0;            // bound of the window; 0: derived,
                                            // floor(window_s * max_snapshot_hz) + 1
  // Every problem, each naming its field (empty when usable).
  OptionProblems problems() const;
  bool operator==(const EndStopOptions&) const = default;  // a reload compares them (service/window_inputs.h)
};

struct CylinderEqualisation {
  bool decidable = false;
  bool stopped_equalising = false;   // the alarm condition `equalizer/cylinder-<k>`
  double elasticity = 0;             // slope of p_k's changes on the reference's, times
                                     // mean ref / mean p_k
  double correlation = 0;            // of the centred changes of p_k and the reference
  double common_movement = 0;        // rms of the reference's centred changes / its mean
  double share_min = 0, share_max = 0;  // b_k = p_k / mean p over the window (equal areas)
};

struct EqualisationEstimate {
  bool valid = false;
  std::string reason;                // why nothing could be decided
  std::vector<CylinderEqualisation> cylinders;
  std::size_t sample_count = 0;
};

// Takes time-aligned pressure snapshots (PressureBins': each cylinder's mean over the same
// 0.5 s) and regresses each cylinder's pressure changes over change_lag_s on those of
// the mean of the others over the window, both centred so that a steady drift of a level does
// not count as following. A flagged cylinder is removed from the others' reference and the rest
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
