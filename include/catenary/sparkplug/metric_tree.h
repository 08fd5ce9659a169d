// The hoist's Sparkplug metrics (docs/sparkplug.md, "The metric tree"): the catalogue that
// a DBIRTH declares, built from the configuration alone so that it is complete before the
// first estimate, and the mapping of the pipeline's messages (wire::OutMessage) onto it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "catenary/alarm/alarm_id.h"
#include "catenary/alarm/alarm_rule.h"
#include "catenary/sparkplug/payload.h"
#include "catenary/wire/message.h"

namespace catenary::sparkplug {

// An alarm identity of the hoist and the unit of its value (the rule's unit: "mm", "%", ""
// for booleans).
struct AlarmEntry {
  alarm::AlarmId id;
  std::string unit;
};

// What the catalogue is built from (the daemon fills it from its configuration).
struct CatalogueSpec {
  int rope_count = 0;        // n: ropes, catenaries and head sheaves 1..n
  int harmonic_count = 0;    // groove harmonics n = 1..H estimated for each sheave and the drum
  bool drum = true;
  std::vector<AlarmEntry> alarms;
  // A mode counts for catenary/<k>/resonance_margin_pct when the harmonic next to it is at
  // least this large at its sheave or the drum: the resonance alarm's own rule
  // (estimation/resonance_min_excitation_mm), so metric and alarm show the same margin.
  double resonance_min_excitation_mm = 0.1;
};

// The spec from the daemon's configuration: the hoist's rope count, the harmonics estimated
// (estimation.harmonics.harmonic_count), whether there is a drum channel, one entry per alarm
// rule (its identity and unit) and estimation/resonance_min_excitation_mm.
CatalogueSpec catalogue_spec(int rope_count, int harmonic_count, bool drum,
                             const std::vector<alarm::AlarmRule>& rules, double resonance_min_excitation_mm);

struct MetricDefinition {
  std::string name;          // e.g. "rope/3/tension_n"
  std::uint64_t alias = 0;   // 1..size, in catalogue order
  DataType datatype = DataType::kDouble;
  std::string unit;          // engineering unit (the "engUnit" property); "" for none
  bool writable = false;     // a command metric (DCMD): alarm/<type>/<subject>/ack, ...
};

class Catalogue {
 public:
  // Every metric of the hoist, in a fixed order (aliases follow it). Problems of the spec
  // (no ropes, negative counts, two alarms of one identity) are programming errors of the
  // caller: build() asserts on them.
  static Catalogue build(const CatalogueSpec& spec);

  const std::vector<MetricDefinition>& metrics() const { return metrics_; }
  size_t size() const { return metrics_.size(); }
  const CatalogueSpec& spec() const { return spec_; }
  // Index into metrics(), nullopt when unknown.
  std::optional<size_t> index(std::string_view name) const;
  std::optional<size_t> index_of_alias(std::uint64_t alias) const;

 private:
  void add(std::string name, DataType type, std::string unit, bool writable = false);
  CatalogueSpec spec_;
  std::vector<MetricDefinition> metrics_;
  std::unordered_map<std::string, size_t> by_name_;
};

// One new value of one metric.
struct MetricUpdate {
  size_t index = 0;               // into Catalogue::metrics()
  Value value;                    // monostate: null (no valid value now)
  std::uint64_t timestamp_ms = 0; // when the value holds (the message's event time)
};

struct MapResult {
  std::vector<MetricUpdate> updates;
  std::string problem;  // "" or what was wrong with the message (bad JSON, unknown alarm)
};

// The metric updates one pipeline message makes, by its kind and path (docs/sparkplug.md
// lists them): estimate/rotation, estimate/tension, estimate/groove/..., estimate/modal/...,
// prediction/catenary-<k>, alarm/<type>/<subject> (an empty payload clears the alarm: its
// metrics become null) and event/command. Other messages (status, event/alarm,
// event/trip, estimate/health, prediction/collision/...) map to nothing. Timestamps are the
// payload's event time ("t"; "updated" for alarm states), else now_s.
MapResult map_message(const Catalogue& catalogue, const wire::OutMessage& message, double now_s);

// Epoch seconds as Sparkplug's UTC milliseconds (rounded; 0 for a time before 1970).
std::uint64_t to_ms(double t_s);

}  // namespace catenary::sparkplug
