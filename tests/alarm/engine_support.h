// What the alarm engine tests share: the operating contexts, the epoch of their samples, and
// an engine of one rule.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "catenary/alarm/alarm_engine.h"

namespace catenary::alarm::testing {

inline constexpr OperatingContext kSteady{OperatingState::kSteady};
inline constexpr OperatingContext kAccelerating{OperatingState::kAccelerating};
inline constexpr double kT0 = 1765650000.0;  // epoch seconds, as in the contract's samples

// An engine of the one rule `r` (a test failure when the rule is refused).
inline AlarmEngine engine_with(const AlarmRule& r) {
  std::string error;
  auto engine = AlarmEngine::create({r}, &error);
  EXPECT_TRUE(engine) << error;
  return std::move(*engine);
}

}  // namespace catenary::alarm::testing
