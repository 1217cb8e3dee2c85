#pragma once
// Proximity zones (section 5.2.1): 360 ranges compressed into 8 statuses.

#include <array>
#include <cstdint>
#include <span>

#include "mapless/common/types.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// Zone statuses as they enter the state vector.
enum class ZoneStatus : std::uint8_t { kSafe = 1, kCaution = 2, kRisk = 3, kCollision = 4 };

using Zones = std::array<ZoneStatus, kNumZones>;

/// Zone z holds the 45 beams centred on 45*z degrees (beams 45z-22 .. 45z+22), so zones 0, 2, 4, 6
/// look along +x, +y, -x, -y: the four moves.
constexpr int zone_of_beam(int beam) { return ((beam + kBeamsPerZone / 2) % kNumBeams) / kBeamsPerZone; }

/// Encodes a scan: a zone is collision if at least k_l of its beams read under d1, else risk if
/// at least k_l read under d2, else caution if at least k_l read under d3, else safe. Distances in
/// metres; a NaN range counts as no return.
class ZoneEncoder {
 public:
  explicit ZoneEncoder(const config::ZoneConfig& config);
  Zones encode(std::span<const float, kNumBeams> ranges_m) const;

 private:
  float d1_, d2_, d3_;
  int k_l_;
};

/// Writes the nearest return of each of out.size() sectors of the scan (sector s holds the
/// 360 / out.size() beams centred on 360 / out.size() * s degrees, as zone s does with 8) over
/// `range_m`: 0 = a return at the robot, 1 = none nearer than range_m (NaN and infinite ranges
/// count as no return). out.size() must divide kNumBeams.
void encode_sectors(std::span<const float, kNumBeams> ranges_m, float range_m, std::span<float> out);

}  // namespace mapless
