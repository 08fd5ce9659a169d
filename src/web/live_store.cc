#include "catenary/web/live_store.h"

#include "catenary/wire/topics.h"

#include <cmath>

namespace catenary::web {

namespace {

using nlohmann::json;

bool finite_number(const json& j) { return j.is_number() && std::isfinite(j.get<double>()); }

// The time a payload is about (its "t", epoch s), else the receive time.
double payload_time_s(const json& p, double received_s) {
  const auto t = p.find("t");
  return t != p.end() && finite_number(*t) ? t->get<double>() : received_s;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

// The subtrees the page uses; sensor streams and commands (also below the prefix) are not.
bool used_suffix(std::string_view s) {
  return s == "status" || starts_with(s, "alarm/") || starts_with(s, "estimate/") ||
         starts_with(s, "prediction/") || s == "event/alarm" || s == "event/command" || s == wire::kHistoryTripsPath;
}

}  // namespace

LiveStore::LiveStore(std::string prefix, double history_s, std::size_t max_events)
    : prefix_(std::move(prefix)), history_s_(history_s), max_events_(max_events) {}

void LiveStore::on_message(std::string_view topic, std::string_view payload, double received_s) {
  std::lock_guard lock(mu_);
  ++counters_.messages;
  if (!starts_with(topic, prefix_) || topic.size() <= prefix_.size() + 1 || topic[prefix_.size()] != '/') {
    ++counters_.ignored;
    return;
  }
  const std::string suffix(topic.substr(prefix_.size() + 1));
  if (!used_suffix(suffix)) {
    ++counters_.ignored;
    return;
  }
  if (suffix == wire::kHistoryTripsPath) {
    json doc = json::parse(payload, nullptr, false);
    if (payload.empty()) trips_document_.reset();
    else if (doc.is_object()) trips_document_ = std::move(doc);
    else ++counters_.bad_json;
    return;
  }
  if (payload.empty()) {  // a retained message cleared
    if (latest_.erase(suffix)) ++seq_;
    cv_.notify_all();
    return;
  }
  json doc = json::parse(payload, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    ++counters_.bad_json;
    return;
  }
  ++seq_;
  if (starts_with(suffix, "event/")) {
    events_.push_back({{"n", ++event_count_}, {"topic", suffix}, {"payload", std::move(doc)}, {"received", received_s}});
    while (events_.size() > max_events_) events_.pop_front();
  } else {
    record_history(suffix, doc, received_s);
    if (starts_with(suffix, "estimate/modal/")) {
      const auto tension = latest_.find("estimate/tension");
      if (tension != latest_.end()) paired_tension_[suffix] = tension->second.payload;
    }
    latest_[suffix] = Entry{std::move(doc), seq_};
  }
  cv_.notify_all();
}

void LiveStore::append(const std::string& name, double t_s, double value) {
  auto& s = series_[name];
  // Out of order (a retained repeat, a replay restarting): the series starts again.
  if (!s.empty() && t_s < s.back().t_s) s.clear();
  s.push_back({t_s, value, seq_});
  while (!s.empty() && s.front().t_s < t_s - history_s_) s.pop_front();
}

void LiveStore::record_history(const std::string& suffix, const json& p, double received_s) {
  const double t = payload_time_s(p, received_s);
  if (suffix == "estimate/tension") {
    if (!p.value("valid", false) || !p.contains("ropes") || !p["ropes"].is_array()) return;
    for (const json& r : p["ropes"]) {
      if (!r.is_object() || !r.contains("rope") || !r["rope"].is_number_integer()) continue;
      if (r.contains("imbalance") && finite_number(r["imbalance"]))
        append("b/rope-" + std::to_string(r["rope"].get<int>()), t, r["imbalance"].get<double>());
    }
  } else if (starts_with(suffix, "estimate/modal/")) {
    const auto f = p.find("f_hz");
    if (p.value("valid", false) && f != p.end() && f->is_array() && !f->empty() && finite_number((*f)[0]))
      append("f1_hz/" + suffix.substr(std::string("estimate/modal/").size()), t, (*f)[0].get<double>());
  } else if (starts_with(suffix, "estimate/groove/")) {
    const std::string groove = suffix.substr(std::string("estimate/groove/").size());
    const auto d = p.find("deflection_amplitude_mm");
    if (d != p.end() && finite_number(*d)) append("deflection_mm/" + groove, t, d->get<double>());
    const auto h = p.find("harmonics");
    if (p.value("valid", false) && h != p.end() && h->is_array()) {
      for (const json& one : *h) {
        if (!one.is_object() || !one.contains("n") || !one["n"].is_number_integer()) continue;
        if (one.contains("amplitude_mm") && finite_number(one["amplitude_mm"]))
          append("harmonic_mm/" + groove + "/" + std::to_string(one["n"].get<int>()), t,
                 one["amplitude_mm"].get<double>());
      }
    }
  }
}

std::uint64_t LiveStore::sequence() const {
  std::lock_guard lock(mu_);
  return seq_;
}

json LiveStore::latest(std::uint64_t after, std::uint64_t* now) const {
  std::lock_guard lock(mu_);
  json out = json::object();
  for (const auto& [suffix, e] : latest_)
    if (e.seq > after) out[suffix] = e.payload;
  if (now) *now = seq_;
  return out;
}

std::optional<json> LiveStore::get(const std::string& suffix) const {
  std::lock_guard lock(mu_);
  const auto it = latest_.find(suffix);
  if (it == latest_.end()) return std::nullopt;
  return it->second.payload;
}

std::map<std::string, json> LiveStore::alarms() const {
  std::lock_guard lock(mu_);
  std::map<std::string, json> out;
  for (auto it = latest_.lower_bound("alarm/"); it != latest_.end() && starts_with(it->first, "alarm/"); ++it)
    out[it->first.substr(6)] = it->second.payload;
  return out;
}

json LiveStore::events_after(std::uint64_t after) const {
  std::lock_guard lock(mu_);
  json out = json::array();
  for (const json& e : events_)
    if (e["n"].get<std::uint64_t>() > after) out.push_back(e);
  return out;
}

std::uint64_t LiveStore::event_count() const {
  std::lock_guard lock(mu_);
  return event_count_;
}

std::optional<json> LiveStore::wait_command_reply(const std::string& command, const std::string& alarm,
                                                  std::uint64_t after, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mu_);
  std::optional<json> found;
  cv_.wait_for(lock, timeout, [&] {
    for (const json& e : events_) {
      if (e["n"].get<std::uint64_t>() <= after || e["topic"] != "event/command") continue;
      const json& p = e["payload"];
      if (p.value("command", "") == command && p.value("alarm", "") == alarm) {
        found = p;
        return true;
      }
    }
    return false;
  });
  return found;
}

std::optional<json> LiveStore::trips_document() const {
  std::lock_guard lock(mu_);
  return trips_document_;
}

json LiveStore::history() const {
  std::lock_guard lock(mu_);
  json out = json::object();
  for (const auto& [name, points] : series_) {
    json list = json::array();
    for (const SeriesPoint& p : points) list.push_back({p.t_s, p.value});
    out[name] = std::move(list);
  }
  return out;
}

json LiveStore::history_between(std::uint64_t after, std::uint64_t through) const {
  std::lock_guard lock(mu_);
  json out = json::object();
  for (const auto& [name, points] : series_) {
    json list = json::array();
    for (const SeriesPoint& p : points)
      if (p.seq > after && p.seq <= through) list.push_back({p.t_s, p.value});
    if (!list.empty()) out[name] = std::move(list);
  }
  return out;
}

std::vector<SeriesPoint> LiveStore::series(const std::string& name) const {
  std::lock_guard lock(mu_);
  const auto it = series_.find(name);
  if (it == series_.end()) return {};
  return {it->second.begin(), it->second.end()};
}

std::optional<json> LiveStore::tension_paired_with(const std::string& modal_suffix) const {
  std::lock_guard lock(mu_);
  const auto it = paired_tension_.find(modal_suffix);
  if (it == paired_tension_.end()) return std::nullopt;
  return it->second;
}

StoreCounters LiveStore::counters() const {
  std::lock_guard lock(mu_);
  return counters_;
}

}  // namespace catenary::web
