#include "mapless/agent/zones.hpp"

#include <algorithm>
#include <cmath>

namespace mapless {

ZoneEncoder::ZoneEncoder(const config::ZoneConfig& config)
    : d1_(static_cast<float>(config.d1_m())),
      d2_(static_cast<float>(config.d2_m())),
      d3_(static_cast<float>(config.d3_m())),
      k_l_(config.k_l()) {}

Zones ZoneEncoder::encode(std::span<const float, kNumBeams> ranges) const {
  Zones zones{};
  for (int z = 0; z < kNumZones; ++z) {
    int under1 = 0, under2 = 0, under3 = 0;
    const int first = z * kBeamsPerZone - kBeamsPerZone / 2;
    for (int k = 0; k < kBeamsPerZone; ++k) {
      const float r = ranges[static_cast<size_t>((first + k + kNumBeams) % kNumBeams)];
      under1 += r < d1_;
      under2 += r < d2_;
      under3 += r < d3_;
    }
    zones[static_cast<size_t>(z)] = under1 >= k_l_   ? ZoneStatus::kCollision
                                    : under2 >= k_l_ ? ZoneStatus::kRisk
                                    : under3 >= k_l_ ? ZoneStatus::kCaution
                                                     : ZoneStatus::kSafe;
  }
  return zones;
}

void encode_sectors(std::span<const float, kNumBeams> ranges, float range_m, std::span<float> out) {
  const int n = static_cast<int>(out.size());
  if (n == 0) return;
  const int width = kNumBeams / n;
  for (int s = 0; s < n; ++s) {
    float nearest = range_m;
    const int first = s * width - width / 2;
    for (int k = 0; k < width; ++k) {
      const float r = ranges[static_cast<size_t>((first + k + kNumBeams) % kNumBeams)];
      if (std::isfinite(r)) nearest = std::min(nearest, std::max(r, 0.0f));
    }
    out[static_cast<size_t>(s)] = nearest / range_m;
  }
}

}  // namespace mapless
