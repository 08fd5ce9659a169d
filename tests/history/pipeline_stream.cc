#include "pipeline_stream.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "catenary/wire/payload_decoder.h"
#include "catenary/wire/recorded_log.h"

namespace catenary::history::testing {

namespace {

wire::Kind kind_of(const std::string& path) {
  auto starts = [&](const char* p) { return path.rfind(p, 0) == 0; };
  if (path == "status") return wire::Kind::kStatus;
  if (path == "event/alarm") return wire::Kind::kAlarmEvent;
  if (path == "event/command") return wire::Kind::kReply;
  if (path == "event/trip") return wire::Kind::kTrip;
  if (starts("alarm/")) return wire::Kind::kAlarmState;
  if (starts("prediction/")) return wire::Kind::kPrediction;
  return wire::Kind::kEstimate;
}

struct Sample {
  double t, v;
};

}  // namespace

std::vector<TimedMessage> read_replay_output(const std::string& file, const std::string& prefix) {
  std::vector<TimedMessage> out;
  std::ifstream in(file);
  wire::LogReader reader(in);
  for (;;) {
    const wire::LogLine line = reader.next();
    if (line.kind == wire::LogLine::Kind::kEnd) break;
    if (line.kind != wire::LogLine::Kind::kRecord) continue;
    std::string path = line.record.topic;
    if (path.rfind(prefix + "/", 0) == 0) path = path.substr(prefix.size() + 1);
    std::optional<std::uint64_t> id;
    wire::OutMessage m{kind_of(path), path, line.record.payload, std::nullopt};
    if (m.kind == wire::Kind::kAlarmEvent) {
      const auto j = nlohmann::json::parse(m.payload, nullptr, false);
      if (j.is_object() && j.contains("id")) m.event_id = j["id"].get<std::uint64_t>();
    }
    out.push_back({line.record.receive_time_s, std::move(m)});
  }
  return out;
}

std::vector<FoundTrip> find_trips(const std::string& log_file, const std::string& prefix) {
  std::vector<Sample> speed;
  std::vector<Sample> payload;
  std::map<int, std::vector<Sample>> transverse;
  std::ifstream in(log_file);
  wire::LogReader reader(in);
  const std::string tr = prefix + "/in/catenary/";
  for (;;) {
    const wire::LogLine line = reader.next();
    if (line.kind == wire::LogLine::Kind::kEnd) break;
    if (line.kind != wire::LogLine::Kind::kRecord) continue;
    const std::string& topic = line.record.topic;
    std::vector<Sample>* into = nullptr;
    if (topic == prefix + "/in/winder/speed") into = &speed;
    else if (topic == prefix + "/in/winder/payload") into = &payload;
    else if (topic.rfind(tr, 0) == 0 && topic.size() > tr.size() + 11 && topic.ends_with("/transverse"))
      into = &transverse[std::stoi(topic.substr(tr.size()))];
    if (!into) continue;
    const auto d = wire::decode_payload(line.record.payload);
    if (!d.block) continue;
    for (size_t i = 0; i < d.block->values.size(); ++i)
      if (d.block->values[i]) into->push_back({d.block->t0_s + static_cast<double>(i) * d.block->dt_s, *d.block->values[i]});
  }
  std::sort(speed.begin(), speed.end(), [](const Sample& a, const Sample& b) { return a.t < b.t; });
  std::vector<FoundTrip> trips;
  size_t i = 0;
  while (i < speed.size()) {
    if (std::abs(speed[i].v) <= 0.05) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < speed.size() && std::abs(speed[j + 1].v) > 0.05) ++j;
    FoundTrip f;
    f.start_t_s = speed[i].t;
    f.end_t_s = speed[j].t;
    double vmax = 0;
    for (size_t k = i; k <= j; ++k) vmax = std::max(vmax, std::abs(speed[k].v));
    size_t c0 = i, c1 = j;
    while (std::abs(speed[c0].v) < 0.99 * vmax) ++c0;
    while (std::abs(speed[c1].v) < 0.99 * vmax) --c1;
    f.cruise_start_t_s = speed[c0].t;
    f.cruise_end_t_s = speed[c1].t;
    f.cruise_speed_m_per_s = vmax;
    f.accel_m_per_s2 = vmax / std::max(1e-3, f.cruise_start_t_s - f.start_t_s);
    f.decel_m_per_s2 = vmax / std::max(1e-3, f.end_t_s - f.cruise_end_t_s);
    for (size_t k = i + 1; k <= j; ++k) f.distance_m += 0.5 * (std::abs(speed[k].v) + std::abs(speed[k - 1].v)) * (speed[k].t - speed[k - 1].t);
    f.descending = speed[(i + j) / 2].v > 0;
    for (const Sample& p : payload)
      if (p.t <= f.start_t_s) f.full = p.v > 0;
    for (const auto& [k, ys] : transverse) {
      if (f.transverse_max_mm.size() < static_cast<size_t>(k)) f.transverse_max_mm.resize(static_cast<size_t>(k), 0.0);
      double m = 0;
      for (const Sample& y : ys)
        if (y.t >= f.start_t_s && y.t <= f.end_t_s) m = std::max(m, std::abs(y.v));
      f.transverse_max_mm[static_cast<size_t>(k - 1)] = m;
    }
    trips.push_back(f);
    i = j + 1;
  }
  return trips;
}

std::vector<TimedMessage> with_trips(std::vector<TimedMessage> stream, const std::vector<FoundTrip>& trips) {
  std::vector<TimedMessage> extra;
  for (const FoundTrip& f : trips) {
    const double t = f.end_t_s + 1.0;
    for (size_t k = 0; k < f.transverse_max_mm.size(); ++k) {
      const nlohmann::json j = {{"t", f.end_t_s}, {"valid", true}, {"amplitude_mm", f.transverse_max_mm[k]}};
      extra.push_back({t, {wire::Kind::kEstimate, "estimate/transverse/catenary-" + std::to_string(k + 1), j.dump(), std::nullopt}});
    }
    const nlohmann::json trip = {{"start_t", f.start_t_s}, {"end_t", f.end_t_s}, {"cruise_start_t", f.cruise_start_t_s},
                                 {"cruise_end_t", f.cruise_end_t_s}, {"direction", f.descending ? "down" : "up"},
                                 {"load", f.full ? "full" : "empty"}, {"cruise_speed_m_per_s", f.cruise_speed_m_per_s},
                                 {"accel_m_per_s2", f.accel_m_per_s2}, {"decel_m_per_s2", f.decel_m_per_s2},
                                 {"distance_m", f.distance_m}, {"source", "speed"}, {"degraded", nullptr}};
    extra.push_back({t, {wire::Kind::kTrip, "event/trip", trip.dump(), std::nullopt}});
  }
  stream.insert(stream.end(), extra.begin(), extra.end());
  std::stable_sort(stream.begin(), stream.end(), [](const TimedMessage& a, const TimedMessage& b) { return a.t_s < b.t_s; });
  return stream;
}

}  // namespace catenary::history::testing
