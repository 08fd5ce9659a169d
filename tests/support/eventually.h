// Test support: waiting for a condition with a bound.
#pragma once

#include <chrono>
#include <functional>

namespace catenary::test {

// Polls `pred` every 10 ms until it is true (true) or `timeout` passes (false).
bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

}  // namespace catenary::test
