// The history report (catenary-report, docs/history.md "Report"): one self-contained HTML
// file with inline SVG plots a person reads: per rope the b trend with the regulation's band
// and the resonance b, per sheave the 2nd harmonic against the groove limit, the predicted
// and measured amplitudes against the collision limit, the forecast, the comparison with the
// baseline and the alarm statistics. No script, no font or anything else from the network.
// Every figure a test reads has a stable id or data- attribute.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "catenary/history/baseline.h"
#include "catenary/history/forecast_json.h"
#include "catenary/history/store.h"

namespace catenary::history {

struct ReportInput {
  std::string file;                       // the history's name, for the title
  std::vector<TripRecord> trips;          // in the period, ascending
  std::vector<TripRecord> baseline_trips; // the fingerprint's trips (any time)
  std::vector<BaselineMark> baseline;
  std::vector<AlarmEventRecord> alarm_events;  // up to the period's end
  std::optional<HoistFacts> hoist;        // null: no forecast
  std::optional<double> warn_trips;       // the forecast warning's threshold
  ForecastOptions forecast;               // as the history was written with
  std::optional<double> from_t_s, to_t_s; // as asked (null: the history's extent)
};

// Reads the period [from, to] (epoch s; unbounded when null) from a store.
ReportInput load_report(Store& store, std::optional<double> from_t_s, std::optional<double> to_t_s);

std::string render_report_html(const ReportInput& input);

}  // namespace catenary::history
