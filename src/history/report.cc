#include "catenary/history/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <numbers>
#include <set>

#include "catenary/history/alarm_statistics.h"
#include "catenary/history/history.h"
#include "svg_plot.h"

namespace catenary::history {

using svg::escape;

namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

std::string color(int k) { return kColors[static_cast<size_t>(k - 1) % 8]; }

// v with `decimals` decimals (and its sign when `sign`); a dash when there is none.
std::string fmt(std::optional<double> v, int decimals = 3, bool sign = false) {
  if (!v || !std::isfinite(*v)) return "&ndash;";
  char buf[64];
  if (sign) std::snprintf(buf, sizeof buf, "%+.*f", decimals, *v);
  else std::snprintf(buf, sizeof buf, "%.*f", decimals, *v);
  return buf;
}

std::string utc(double t_s) {
  const std::time_t t = static_cast<std::time_t>(std::floor(t_s));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string duration(double s) {
  char buf[48];
  if (s >= 86400) std::snprintf(buf, sizeof buf, "%.1f d", s / 86400);
  else if (s >= 3600) std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.0f s", s);
  return buf;
}

// A table cell a test can find: <td data-field="name">text</td>.
std::string cell(const std::string& field, const std::string& text) {
  return "<td data-field=\"" + field + "\">" + text + "</td>";
}

std::set<int> rope_numbers(const std::vector<TripRecord>& trips) {
  std::set<int> out;
  for (const auto& t : trips)
    for (const auto& r : t.ropes) out.insert(r.rope);
  return out;
}

const RopeRecord* rope_of(const TripRecord& t, int k) {
  for (const auto& r : t.ropes)
    if (r.rope == k) return &r;
  return nullptr;
}

std::optional<double> harmonic_of(const TripRecord& t, const std::string& wheel, int n) {
  for (const auto& h : t.harmonics)
    if (h.wheel == wheel && h.order == n) return h.amplitude_mm;
  return std::nullopt;
}

const WheelRecord* wheel_of(const TripRecord& t, const std::string& wheel) {
  for (const auto& w : t.wheels)
    if (w.wheel == wheel) return &w;
  return nullptr;
}

constexpr const char* kStyle = R"css(
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1100px; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f3f3; } td.name, th.name { text-align: left; }
.plot { display: block; margin: 0.5em 0 1.5em; font-size: 11px; }
.plot-title { font-weight: bold; font-size: 12px; } .tick { font-size: 10px; } .legend { font-size: 10px; }
.note { color: #555; font-size: 0.9em; } .warn { color: #b00; font-weight: bold; }
dl.summary dt { float: left; clear: left; width: 14em; color: #555; } dl.summary dd { margin-left: 15em; }
)css";

}  // namespace

ReportInput load_report(Store& store, std::optional<double> from_t_s, std::optional<double> to_t_s) {
  ReportInput in;
  in.file = store.file();
  in.from_t_s = from_t_s;
  in.to_t_s = to_t_s;
  in.trips = store.trips(from_t_s, to_t_s);
  in.baseline = store.baseline();
  for (const BaselineMark& m : in.baseline)
    if (auto t = store.trip(m.trip_id)) in.baseline_trips.push_back(std::move(*t));
  in.alarm_events = store.alarm_events(std::nullopt, to_t_s);
  in.hoist = stored_hoist_facts(store);
  in.warn_trips = store.setting_number(setting::kWarnTrips);
  in.forecast = stored_forecast_options(store);
  return in;
}

std::string render_report_html(const ReportInput& in) {
  const auto& trips = in.trips;
  const std::set<int> ropes = rope_numbers(trips);
  const double from = in.from_t_s.value_or(trips.empty() ? 0 : trips.front().trip.start_t_s);
  const double to = in.to_t_s.value_or(trips.empty() ? from : trips.back().trip.end_t_s);
  std::vector<double> xs;
  for (const auto& t : trips) xs.push_back(static_cast<double>(t.id));

  // The forecast after the period's newest trip.
  std::optional<Forecast> forecast;
  std::optional<ForecastInputs> inputs;
  if (in.hoist && !trips.empty()) {
    const ForecastOptions& options = in.forecast;
    const size_t n = std::min(trips.size(), options.window_trips);
    const std::vector<TripRecord> recent(trips.end() - static_cast<std::ptrdiff_t>(n), trips.end());
    inputs = forecast_inputs(recent, *in.hoist);
    if (inputs->model.check().empty()) forecast = history::forecast(inputs->ropes, inputs->model, options);
  }
  auto rope_forecast = [&](int k) -> const RopeForecast* {
    if (!forecast) return nullptr;
    for (const auto& r : forecast->ropes)
      if (r.rope == k) return &r;
    return nullptr;
  };

  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Trip history: " + escape(in.file) +
       "</title>\n<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n";
  h += "<h1>Catenary trip history</h1>\n<dl class=\"summary\" id=\"summary\">\n";
  h += "<dt>history</dt><dd id=\"history-file\">" + escape(in.file) + "</dd>\n";
  h += "<dt>period</dt><dd><span id=\"period-from\" data-t=\"" + fmt(from, 3) + "\">" + utc(from) +
       "</span> to <span id=\"period-to\" data-t=\"" + fmt(to, 3) + "\">" + utc(to) + "</span> (" + duration(to - from) +
       ")</dd>\n";
  h += "<dt>trips</dt><dd id=\"trip-count\">" + std::to_string(trips.size()) + "</dd>\n";
  if (!trips.empty())
    h += "<dt>trip numbers</dt><dd><span id=\"first-trip\">" + std::to_string(trips.front().id) + "</span> to <span id=\"last-trip\">" +
         std::to_string(trips.back().id) + "</span></dd>\n";
  h += "<dt>ropes</dt><dd id=\"rope-count\">" + std::to_string(ropes.size()) + "</dd>\n";
  h += "<dt>baseline trips</dt><dd id=\"baseline-trips\">";
  for (size_t i = 0; i < in.baseline.size(); ++i) h += (i ? ", " : "") + std::to_string(in.baseline[i].trip_id);
  if (in.baseline.empty()) h += "none marked";
  h += "</dd>\n</dl>\n";
  if (trips.empty()) h += "<p class=\"note\">No trip in this period.</p>\n";

  // ---- Forecast ----
  h += "<h2 id=\"forecast\">Forecast</h2>\n";
  if (!forecast) {
    h += "<p class=\"note\" id=\"forecast-missing\">No forecast: " +
         std::string(in.hoist ? "no trip in the period" : "the history holds no hoist facts (rope density, span, wheel radius)") +
         ".</p>\n";
  } else {
    h += "<p class=\"note\">A straight line through each rope's b over its last " +
         std::to_string(in.forecast.window_trips) +
         " trips, extrapolated to the b at which f<sub>1</sub> or f<sub>2</sub> meets a harmonic present at its sheave or the drum "
         "(the exact string frequency at the cruise speed and the measured P<sub>A</sub>) and to the regulation's " +
         fmt(in.hoist->imbalance_limit_pct, 0) + " % limit; &plusmn; one standard deviation.</p>\n";
    h += "<table id=\"forecast-table\">\n<tr><th class=\"name\">rope</th><th>b (&ndash;)</th><th>b per trip (&ndash;)</th>"
         "<th>resonance b (&ndash;)</th><th class=\"name\">resonance</th><th>trips to resonance</th><th>hours to resonance (h)</th>"
         "<th>limit b (&ndash;)</th><th>trips to limit</th><th class=\"name\">note</th></tr>\n";
    for (const RopeForecast& r : forecast->ropes) {
      const bool warn = r.resonance && in.warn_trips && r.resonance->trips <= *in.warn_trips;
      h += "<tr data-rope=\"" + std::to_string(r.rope) + "\"" + (warn ? " class=\"warn\"" : "") + "><td class=\"name\">" +
           std::to_string(r.rope) + "</td>";
      h += cell("b", fmt(r.b_now, 4));
      h += cell("b_per_trip", r.b_per_trip ? fmt(r.b_per_trip, 5, true) + " &plusmn; " + fmt(r.b_per_trip_sigma, 5) : "&ndash;");
      h += cell("resonance_b", r.resonance ? fmt(r.resonance->b, 4) : "&ndash;");
      h += "<td class=\"name\">" + (r.resonance ? escape(r.resonance->label) : std::string("&ndash;")) + "</td>";
      h += cell("trips_to_resonance",
                r.resonance ? fmt(r.resonance->trips, 1) + " &plusmn; " + fmt(r.resonance->trips_sigma, 1) : "&ndash;");
      h += cell("hours_to_resonance", r.resonance && r.resonance->hours
                                          ? fmt(r.resonance->hours, 2) + " &plusmn; " + fmt(r.resonance->hours_sigma, 2)
                                          : "&ndash;");
      h += cell("limit_b", r.limit ? fmt(r.limit->b, 3) : "&ndash;");
      h += cell("trips_to_limit", r.limit ? fmt(r.limit->trips, 1) : "&ndash;");
      h += "<td class=\"name\">" + escape(r.reason) + (warn ? " forecast warning" : "") + "</td></tr>\n";
    }
    h += "</table>\n";
  }

  // ---- Ropes: b trend ----
  h += "<h2 id=\"ropes\">Tension share per rope</h2>\n";
  const double limit_pct = in.hoist ? in.hoist->imbalance_limit_pct : 10;
  for (int k : ropes) {
    svg::Plot p;
    p.id = "plot-b-rope-" + std::to_string(k);
    p.title = "Rope " + std::to_string(k) + ": imbalance factor b per trip";
    p.x_label = "trip (number)";
    p.y_label = "b = T_k / mean T (-)";
    svg::Series s{"b mean, band min..max", color(k), xs, {}, {}, {}, true, true, false};
    for (const auto& t : trips) {
      const RopeRecord* r = rope_of(t, k);
      s.y.push_back(r ? r->b_mean : std::nullopt);
      s.lo.push_back(r ? r->b_min : std::nullopt);
      s.hi.push_back(r ? r->b_max : std::nullopt);
    }
    p.series.push_back(s);
    p.bands.push_back({1 - limit_pct / 100, 1 + limit_pct / 100, "+-" + fmt(limit_pct, 0) + " % band", "#999999"});
    // Every resonance b of the rope near its share: f1 or f2 on a harmonic present at its
    // sheave or the drum, at each operating point.
    if (inputs) {
      for (const RopeInput& ri : inputs->ropes) {
        if (ri.rope != k) continue;
        for (const OperatingPoint& op : inputs->model.points) {
          const double f_rot = op.speed_m_per_s / (2 * std::numbers::pi * inputs->model.wheel_radius_m);
          for (int n = 1; n <= inputs->model.modes; ++n) {
            for (int m : ri.present_harmonics) {
              const double b = resonance_imbalance(n, m * f_rot, op.mean_tension_n, op.speed_m_per_s,
                                                   inputs->model.density_kg_per_m, inputs->model.length_m);
              if (b < 0.6 || b > 1.4) continue;
              p.lines.push_back({b, "resonance b " + fmt(b, 3) + ": f" + std::to_string(n) + " = " + std::to_string(m) +
                                        " f_rot (" + op.label + ")", "#d62728", true});
            }
          }
        }
      }
    }
    if (const RopeForecast* rf = rope_forecast(k)) {
      if (rf->b_now && rf->b_per_trip && !xs.empty()) {
        // The trend carried on to its crossing (at most 10 trips).
        const double ahead = rf->resonance ? std::min(rf->resonance->trips, 10.0) : 5.0;
        svg::Series line{"trend", "#555", {xs.back(), xs.back() + ahead}, {*rf->b_now, *rf->b_now + *rf->b_per_trip * ahead},
                         {}, {}, true, false, true};
        p.series.push_back(line);
      }
    }
    h += svg::render(p);
  }

  // ---- Sheaves: 2nd harmonic ----
  h += "<h2 id=\"grooves\">Groove harmonics per sheave</h2>\n";
  std::set<std::string> wheels;
  for (const auto& t : trips)
    for (const auto& w : t.wheels) wheels.insert(w.wheel);
  for (const auto& t : trips)
    for (const auto& hr : t.harmonics) wheels.insert(hr.wheel);
  std::vector<std::string> wheel_list(wheels.begin(), wheels.end());
  std::sort(wheel_list.begin(), wheel_list.end(), [](const std::string& a, const std::string& b) {
    if ((a == "drum") != (b == "drum")) return b == "drum";
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  for (const std::string& w : wheel_list) {
    svg::Plot p;
    p.id = "plot-groove-" + w;
    p.title = (w == "drum" ? std::string("Drum") : "Head sheave " + w.substr(7)) + ": groove harmonics at cruise per trip";
    p.x_label = "trip (number)";
    p.y_label = "amplitude (mm)";
    svg::Series a2{"a2, 2nd harmonic", "#d62728", xs, {}, {}, {}, true, true, false};
    svg::Series def{"deflection (half p-p)", "#1f77b4", xs, {}, {}, {}, true, true, true};
    std::optional<double> limit;
    for (const auto& t : trips) {
      a2.y.push_back(harmonic_of(t, w, 2));
      const WheelRecord* wr = wheel_of(t, w);
      def.y.push_back(wr ? wr->deflection_mm : std::nullopt);
      if (wr && wr->limit_mm) limit = wr->limit_mm;
    }
    p.series.push_back(a2);
    p.series.push_back(def);
    if (limit) p.lines.push_back({*limit, "groove limit " + fmt(limit, 1) + " mm", "#000", true});
    p.y_min = 0;
    h += svg::render(p);
  }

  // ---- Amplitudes against the collision limit ----
  h += "<h2 id=\"amplitudes\">Midspan amplitudes against the collision limit</h2>\n";
  h += "<p class=\"note\">Adjacent catenaries collide when their amplitudes add up to the clear spacing between them.</p>\n";
  std::optional<double> spacing;
  for (const auto& t : trips)
    if (t.clear_spacing_mm) spacing = t.clear_spacing_mm;
  std::vector<int> rl(ropes.begin(), ropes.end());
  for (size_t i = 0; i + 1 < rl.size(); ++i) {
    const int a = rl[i], b = rl[i + 1];
    if (b != a + 1) continue;
    svg::Plot p;
    p.id = "plot-collision-" + std::to_string(a) + "-" + std::to_string(b);
    p.title = "Catenaries " + std::to_string(a) + " and " + std::to_string(b) + ": sum of the largest amplitudes per trip";
    p.x_label = "trip (number)";
    p.y_label = "amplitude sum (mm)";
    svg::Series pred{"predicted", "#d62728", xs, {}, {}, {}, true, true, false};
    svg::Series meas{"measured", "#1f77b4", xs, {}, {}, {}, true, true, true};
    bool any_measured = false;
    for (const auto& t : trips) {
      const RopeRecord* ra = rope_of(t, a);
      const RopeRecord* rb = rope_of(t, b);
      auto sum = [](std::optional<double> x, std::optional<double> y) -> std::optional<double> {
        if (!x || !y) return std::nullopt;
        return *x + *y;
      };
      pred.y.push_back(ra && rb ? sum(ra->predicted_max_mm, rb->predicted_max_mm) : std::nullopt);
      meas.y.push_back(ra && rb ? sum(ra->measured_max_mm, rb->measured_max_mm) : std::nullopt);
      any_measured = any_measured || meas.y.back();
    }
    p.series.push_back(pred);
    if (any_measured) p.series.push_back(meas);
    if (spacing) p.lines.push_back({*spacing, "clear spacing " + fmt(spacing, 0) + " mm", "#000", true});
    p.y_min = 0;
    h += svg::render(p);
  }

  // ---- Trips table ----
  h += "<h2 id=\"trips\">Trips</h2>\n<table id=\"trip-table\">\n<tr><th>trip</th><th class=\"name\">end (UTC)</th>"
       "<th class=\"name\">direction</th><th class=\"name\">load</th><th>cruise speed (m/s)</th><th>distance (m)</th>"
       "<th>P<sub>A</sub> at cruise (kN)</th><th>alarms raised</th></tr>\n";
  for (const auto& t : trips) {
    size_t raised = 0;
    for (const auto& a : t.alarms) raised += a.raised();
    h += "<tr data-trip=\"" + std::to_string(t.id) + "\"><td>" + std::to_string(t.id) + "</td><td class=\"name\">" + utc(t.trip.end_t_s) +
         "</td><td class=\"name\">" + escape(t.trip.direction.value_or("-")) + "</td><td class=\"name\">" +
         escape(t.trip.load.value_or("-")) + "</td>" + cell("cruise_speed", fmt(t.trip.cruise_speed_m_per_s, 2)) +
         cell("distance", fmt(t.trip.distance_m, 0)) +
         cell("mean_tension", t.mean_tension_n ? fmt(*t.mean_tension_n / 1000, 1) : "&ndash;") +
         cell("alarms", std::to_string(raised)) + "</tr>\n";
  }
  h += "</table>\n";

  // ---- Baseline comparison ----
  h += "<h2 id=\"baseline\">Comparison with the baseline</h2>\n";
  if (in.baseline_trips.empty() || trips.empty()) {
    h += "<p class=\"note\" id=\"baseline-missing\">No baseline marked (cmd/history/baseline, or the first trips after "
         "commissioning).</p>\n";
  } else {
    const Fingerprint fp = fingerprint(in.baseline_trips);
    const Comparison c = compare(trips.back(), fp);
    h += "<p class=\"note\">Trip <span id=\"baseline-compared-trip\">" + std::to_string(trips.back().id) +
         "</span> minus the mean of the baseline trips.</p>\n";
    h += "<table id=\"baseline-table\">\n<tr><th class=\"name\">rope</th><th>baseline b (&ndash;)</th><th>&Delta;b (&ndash;)</th>"
         "<th>&Delta;T (%)</th><th>&Delta;f<sub>1</sub> (Hz)</th><th>&Delta;margin (% points)</th><th>&Delta;predicted (mm)</th></tr>\n";
    for (const RopeDifference& d : c.ropes) {
      const auto it = fp.ropes.find(d.rope);
      h += "<tr data-rope=\"" + std::to_string(d.rope) + "\"><td class=\"name\">" + std::to_string(d.rope) + "</td>" +
           cell("baseline_b", it != fp.ropes.end() ? fmt(it->second.b_mean, 4) : "&ndash;") + cell("d_b", fmt(d.b, 4, true)) +
           cell("d_tension_pct", fmt(d.tension_pct, 2, true)) + cell("d_f1_hz", fmt(d.f1_hz, 4, true)) +
           cell("d_margin_pct", fmt(d.resonance_margin_pct, 2, true)) + cell("d_predicted_mm", fmt(d.predicted_max_mm, 1, true)) +
           "</tr>\n";
    }
    h += "</table>\n<table id=\"baseline-harmonics\">\n<tr><th class=\"name\">wheel</th><th>n</th><th>&Delta;a<sub>n</sub> (mm)</th></tr>\n";
    for (const HarmonicDifference& d : c.harmonics)
      h += "<tr data-wheel=\"" + escape(d.wheel) + "\" data-order=\"" + std::to_string(d.order) + "\"><td class=\"name\">" +
           escape(d.wheel) + "</td><td>" + std::to_string(d.order) + "</td>" + cell("d_amplitude_mm", fmt(d.amplitude_mm, 3, true)) +
           "</tr>\n";
    h += "</table>\n";
  }

  // ---- Alarm statistics ----
  const AlarmStatistics st = alarm_statistics(in.alarm_events, from, to);
  h += "<h2 id=\"alarms\">Alarm statistics (EEMUA 191)</h2>\n";
  h += "<table id=\"alarm-summary\">\n";
  h += "<tr><td class=\"name\">alarms raised in the period</td><td id=\"alarm-total\">" + std::to_string(st.raised) + "</td></tr>\n";
  h += "<tr><td class=\"name\">average per 10 minutes (EEMUA: &le; 1 very likely acceptable, &le; 2 manageable)</td>"
       "<td id=\"alarm-rate-10min\">" + fmt(st.per_10_min, 2) + "</td></tr>\n";
  h += "<tr><td class=\"name\">peak in a 10-minute interval (EEMUA: &lt; 10)</td><td id=\"alarm-peak-10min\">" +
       std::to_string(st.peak_per_10_min) + "</td></tr>\n";
  h += "<tr><td class=\"name\">10-minute intervals with more than 10 alarms (flood)</td><td id=\"alarm-flood-pct\">" +
       fmt(st.flood_pct, 1) + " %</td></tr>\n";
  h += "<tr><td class=\"name\">standing alarms at the period's end</td><td id=\"standing-count\">" + std::to_string(st.standing.size()) +
       "</td></tr>\n";
  h += "<tr><td class=\"name\">chattering alarms (3 or more within 60 s)</td><td id=\"chattering-count\">" +
       std::to_string(st.chattering.size()) + "</td></tr>\n</table>\n";
  {
    // Alarms per 10-minute interval as bars.
    svg::Plot p;
    p.id = "plot-alarm-rate";
    p.title = "Alarms raised per 10-minute interval";
    p.x_label = "time since the period's start (min)";
    p.y_label = "alarms per 10 min (count)";
    svg::Series s{"alarms raised", "#d62728", {}, {}, {}, {}, false, false, false, 8.0};
    std::vector<double> counts(st.intervals, 0);
    for (const auto& e : in.alarm_events)
      if (e.t_s >= from && e.t_s <= to && e.raised())
        counts[std::min(st.intervals - 1, static_cast<size_t>((e.t_s - from) / 600))] += 1;
    for (size_t i = 0; i < counts.size(); ++i) {
      s.x.push_back(10.0 * static_cast<double>(i) + 5);
      s.y.push_back(counts[i]);
    }
    p.series.push_back(s);
    p.x_min = 0;
    p.x_max = 10.0 * static_cast<double>(counts.size());
    p.lines.push_back({10, "flood: 10 per 10 min", "#000", true});
    p.lines.push_back({1, "EEMUA average target: 1", "#2ca02c", true});
    p.y_min = 0;
    h += svg::render(p);
  }
  h += "<h3>Most frequent alarms</h3>\n<table id=\"alarm-top\">\n<tr><th class=\"name\">alarm</th><th>raised</th><th>share (%)</th></tr>\n";
  for (const AlarmCount& c : st.most_frequent)
    h += "<tr data-alarm=\"" + escape(c.alarm) + "\"><td class=\"name\">" + escape(c.alarm) + "</td>" +
         cell("count", std::to_string(c.raised)) + cell("share", fmt(c.share_pct, 1)) + "</tr>\n";
  h += "</table>\n<h3>Standing alarms</h3>\n<table id=\"alarm-standing\">\n<tr><th class=\"name\">alarm</th>"
       "<th class=\"name\">severity</th><th class=\"name\">active since (UTC)</th><th>active for</th></tr>\n";
  for (const StandingAlarm& s : st.standing)
    h += "<tr data-alarm=\"" + escape(s.alarm) + "\"><td class=\"name\">" + escape(s.alarm) + "</td><td class=\"name\">" +
         escape(s.severity) + "</td><td class=\"name\">" + utc(s.since_t_s) + "</td>" + cell("active", duration(s.active_s)) + "</tr>\n";
  h += "</table>\n<h3>Chattering alarms</h3>\n<table id=\"alarm-chattering\">\n<tr><th class=\"name\">alarm</th><th>raised</th></tr>\n";
  for (const AlarmCount& c : st.chattering)
    h += "<tr data-alarm=\"" + escape(c.alarm) + "\"><td class=\"name\">" + escape(c.alarm) + "</td>" +
         cell("count", std::to_string(c.raised)) + "</tr>\n";
  h += "</table>\n";
  h += "<p class=\"note\">Made by catenary-report from " + escape(in.file) + ".</p>\n</body>\n</html>\n";
  return h;
}

}  // namespace catenary::history
