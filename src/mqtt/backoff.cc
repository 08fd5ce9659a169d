#include "catenary/mqtt/backoff.h"

#include <algorithm>
#include <cmath>

namespace catenary::mqtt {

namespace {
// splitmix64: a tiny, portable generator, so a seed gives the same delays everywhere.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

Backoff::Backoff(const BackoffOptions& options) : options_(options), state_(options.seed) {}

double Backoff::next_s() {
  // min_s * 2^n, computed without overflow for any n.
  const int n = std::min(failures_, 62);
  double base = options_.min_s * std::ldexp(1.0, n);
  base = std::min(base, options_.max_s);
  if (failures_ < 1 << 20) ++failures_;
  if (options_.jitter <= 0) return base;
  const double u = static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;  // [0, 1)
  return base * (1.0 - options_.jitter * u);
}

}  // namespace catenary::mqtt
