// The page's derived views, built from what catenaryd published (LiveStore) and the hoist:
// per catenary the resonance map (resonance_view) and the predicted amplitude against b
// (amplitude_curve, through the CurveWorker), with the limits to draw. JSON shapes:
// docs/web.md, "API".
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "catenary/config/daemon_config.h"
#include "catenary/web/amplitude_curve.h"
#include "catenary/web/curve_worker.h"
#include "catenary/web/live_store.h"
#include "catenary/web/resonance_view.h"
#include "catenary/web/web_config.h"

namespace catenary::web {

// What the page needs to know of the hoist and the alarm limits (static): rope count,
// geometry, clear spacing, deflection limit, thresholds by alarm type.
nlohmann::json hoist_summary(const config::DaemonConfig& daemon);

// The inputs of catenary k's resonance map from the published estimates; nullopt with
// `why` when they are not there (yet) or not valid. `t_s` gets the modal estimate's time.
std::optional<ResonanceInput> resonance_input(const LiveStore& store, const config::DaemonConfig& daemon, int k,
                                              double* t_s, std::string* why);

// The inputs of catenary k's amplitude curve (standard trip, live load, live harmonics, the
// b range around the live band) and its cache key; nullopt with `why`.
std::optional<AmplitudeCurveInput> amplitude_input(const LiveStore& store, const config::DaemonConfig& daemon,
                                                   const WebOptions& web, int k, std::string* key, std::string* why);

nlohmann::json resonance_json(const ResonanceView& v);

class PageViews {
 public:
  PageViews(const config::DaemonConfig& daemon, const WebOptions& web, const LiveStore& store, CurveWorker& curves);
  // {"resonance": [per catenary], "amplitude": [per catenary]}; rebuilt when the store or a
  // curve changed, at most every 0.25 s, and shared by every reader.
  nlohmann::json views(double now_s);

 private:
  nlohmann::json build(double now_s);

  const config::DaemonConfig& daemon_;
  const WebOptions& web_;
  const LiveStore& store_;
  CurveWorker& curves_;
  std::mutex mu_;
  std::uint64_t built_seq_ = 0;
  double built_s_ = -1e300;
  nlohmann::json cached_;
};

}  // namespace catenary::web
