#include "mapless/agent/zones.hpp"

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

}  // namespace mapless
