// The winder's operating state as the alarm rules see it. The estimator has its own
// classification; the daemon maps it onto this one.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

namespace catenary::alarm {

enum class OperatingState : std::uint8_t {
  kStopped,
  kAccelerating,
  kSteady,        // cruising at constant speed
  kDecelerating,
  kUnknown,       // no speed yet, or speed stale
};

const char* operating_state_name(OperatingState state);  // "stopped", "accelerating", ...
std::optional<OperatingState> parse_operating_state(const std::string& name);

// The context an alarm value is evaluated in.
struct OperatingContext {
  OperatingState state = OperatingState::kUnknown;
};

// A set of operating states (a bit mask), e.g. those in which an alarm is meaningful.
class OperatingStateSet {
 public:
  constexpr OperatingStateSet() = default;
  constexpr OperatingStateSet(std::initializer_list<OperatingState> states) {
    for (OperatingState s : states) bits_ = static_cast<std::uint8_t>(bits_ | bit(s));
  }
  static constexpr OperatingStateSet all() {
    return {OperatingState::kStopped, OperatingState::kAccelerating, OperatingState::kSteady,
            OperatingState::kDecelerating, OperatingState::kUnknown};
  }
  constexpr bool contains(OperatingState s) const { return (bits_ & bit(s)) != 0; }
  constexpr void insert(OperatingState s) { bits_ = static_cast<std::uint8_t>(bits_ | bit(s)); }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr bool operator==(const OperatingStateSet&) const = default;
  // "steady" or "stopped, steady", in enum order.
  std::string text() const;

 private:
  static constexpr std::uint8_t bit(OperatingState s) {
    return static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
  }
  std::uint8_t bits_ = 0;
};

}  // namespace catenary::alarm
