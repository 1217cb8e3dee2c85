#include "mapless/agent/zones.hpp"

#include <algorithm>
#include <array>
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
  // Each beam's part in its sector's minimum first (range_m where it has no finite return; zero
  // for a negative one, and +0 for -0, so that the minimum does not depend on the order), then
  // the minima over contiguous runs of beams: no modulo and no branch per beam.
  std::array<float, kNumBeams> clean;
  for (int b = 0; b < kNumBeams; ++b) {
    const float r = ranges[static_cast<size_t>(b)];
    clean[static_cast<size_t>(b)] = std::isfinite(r) ? (r > 0.0f ? r : 0.0f) : range_m;
  }
  auto nearest_of = [&](int first, int count, float nearest) {
    for (int k = 0; k < count; ++k) nearest = std::min(nearest, clean[static_cast<size_t>(first + k)]);
    return nearest;
  };
  for (int s = 0; s < n; ++s) {
    const int first = s * width - width / 2;
    float nearest = range_m;
    if (first < 0) {  // sector 0 is centred on beam 0: it starts at the scan's end
      nearest = nearest_of(first + kNumBeams, -first, nearest);
      nearest = nearest_of(0, width + first, nearest);
    } else {
      nearest = nearest_of(first, width, nearest);
    }
    out[static_cast<size_t>(s)] = nearest / range_m;
  }
}

}  // namespace mapless
