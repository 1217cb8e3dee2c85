#pragma once
// Sizes and plain types that the world, the exploration module and the policy share.

#include <array>
#include <cstdint>

namespace mapless {

/// Side of one grid cell in metres; a robot fills one cell and moves one cell per step.
inline constexpr double kCellSizeM = 0.2;
/// Laser beams per scan, one per degree, beam i pointing at i degrees from +x (counter-clockwise).
inline constexpr int kNumBeams = 360;
/// Proximity zones of the exploration module, each of kBeamsPerZone beams.
inline constexpr int kNumZones = 8;
inline constexpr int kBeamsPerZone = kNumBeams / kNumZones;
static_assert(kNumZones * kBeamsPerZone == kNumBeams, "zones must split the scan evenly");
/// Discrete actions: move one cell along +x, -x, +y or -y without turning.
inline constexpr int kNumActions = 4;

/// The four moves. The values are the policy's output indices. kStay is not a policy output: the
/// simulator uses it for a robot whose action missed the deadline (it stays put, no collision).
enum class Action : std::uint8_t { kPlusX = 0, kMinusX = 1, kPlusY = 2, kMinusY = 3, kStay = 255 };

/// Cell displacement of each action, indexed by the action value.
inline constexpr std::array<int, kNumActions> kActionDx = {1, -1, 0, 0};
inline constexpr std::array<int, kNumActions> kActionDy = {0, 0, 1, -1};
/// The proximity zone that looks along each action's direction (zone z is centred on 45*z degrees).
inline constexpr std::array<int, kNumActions> kActionZone = {0, 4, 2, 6};

/// One laser scan: kNumBeams ranges in metres.
using LaserScan = std::array<float, kNumBeams>;

/// A pose in the team's shared frame (origin at robot 1's start): metres and radians.
struct Pose {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

/// A grid cell: column and row counted from the bottom-left of the map.
struct Cell {
  int x = 0;
  int y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

}  // namespace mapless
