// Every topic name of the native interface (docs/interface.md), made from the configured
// prefix in this one place. A path is a topic below the prefix ("estimate/tension"); Topics
// joins it to the prefix ("catenary/yaoqiao/main/estimate/tension").
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "catenary/alarm/alarm_id.h"
#include "catenary/ingest/channel.h"

namespace catenary::wire {

// Paths the service publishes on.
inline constexpr std::string_view kStatusPath = "status";
inline constexpr std::string_view kAlarmEventPath = "event/alarm";
inline constexpr std::string_view kCommandReplyPath = "event/command";
inline constexpr std::string_view kTripEventPath = "event/trip";
inline constexpr std::string_view kRotationPath = "estimate/rotation";
inline constexpr std::string_view kTensionPath = "estimate/tension";
inline constexpr std::string_view kHealthPath = "estimate/health";
inline constexpr std::string_view kAdvisoryPath = "estimate/advisory";
inline constexpr std::string_view kHistoryTripsPath = "history/trips";
// Commands come in below this path: cmd/<name>, e.g. cmd/alarm/ack.
inline constexpr std::string_view kCommandPath = "cmd/";

// Inputs: the default topic of a channel, e.g. in/sheave/4/deflection, in/drum/deflection,
// in/equalizer/2/pressure, in/winder/speed, in/winder/position, in/winder/payload,
// in/catenary/3/transverse.
std::string input_path(ingest::ChannelId channel);

// alarm/<type>/<subject>: the retained state of one alarm.
std::string alarm_state_path(const alarm::AlarmId& id);
// estimate/groove/sheave-<k>, or estimate/groove/drum for k = 0.
std::string groove_estimate_path(int sheave);
// estimate/modal/catenary-<k>.
std::string modal_estimate_path(int catenary);
// estimate/transverse/catenary-<k>: the measured transverse displacement.
std::string transverse_estimate_path(int catenary);
// prediction/catenary-<k>.
std::string prediction_path(int catenary);
// prediction/collision/catenary-<k>-<k+1>.
std::string collision_prediction_path(int first_catenary);

class Topics {
 public:
  explicit Topics(std::string prefix) : prefix_(std::move(prefix)) {}

  const std::string& prefix() const { return prefix_; }
  // prefix + "/" + path (a prefix that already ends in '/' is not doubled; an empty prefix
  // gives the path itself).
  std::string full(std::string_view path) const;
  // The path of a full topic under the prefix, nullopt when the topic is not under it.
  std::optional<std::string_view> path_of(std::string_view topic) const;
  // The command name of a full topic prefix/cmd/<name> ("alarm/ack"), nullopt otherwise.
  std::optional<std::string_view> command_name(std::string_view topic) const;
  // The subscription filter of the commands: prefix/cmd/#.
  std::string command_filter() const;

 private:
  std::string prefix_;
};

}  // namespace catenary::wire
