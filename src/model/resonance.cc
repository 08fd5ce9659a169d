#include "catenary/model/resonance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace catenary::model {

double rotation_frequency_hz(double speed, double radius) {
  return std::abs(speed) / (2 * std::numbers::pi * radius);
}

ResonanceMap resonance_map(const std::vector<double>& natural_hz, double rotation_hz,
                           int max_harmonic) {
  ResonanceMap map;
  map.rotation_hz = rotation_hz;
  if (!(rotation_hz > 0)) return map;
  for (size_t i = 0; i < natural_hz.size(); ++i) {
    std::vector<ResonancePair> row;
    for (int m = 1; m <= max_harmonic; ++m) {
      const double fe = m * rotation_hz;
      row.push_back({static_cast<int>(i) + 1, natural_hz[i], m, fe, (natural_hz[i] - fe) / fe});
    }
    const auto nearest = std::min_element(row.begin(), row.end(), [](auto& a, auto& b) {
      return std::abs(a.relative_margin) < std::abs(b.relative_margin);
    });
    map.nearest_per_mode.push_back(*nearest);
    map.pairs.insert(map.pairs.end(), row.begin(), row.end());
  }
  std::stable_sort(map.pairs.begin(), map.pairs.end(), [](auto& a, auto& b) {
    return std::abs(a.relative_margin) < std::abs(b.relative_margin);
  });
  return map;
}

}  // namespace catenary::model
