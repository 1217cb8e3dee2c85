#include "mapless/agent/ros2_bridge.hpp"

#include <cmath>

namespace mapless {

LaserScan resample_scan(const RosScan& scan, double laser_yaw_team_rad, double max_range_m) {
  LaserScan out;
  out.fill(static_cast<float>(max_range_m));
  const auto n = static_cast<long>(scan.ranges.size());
  if (n == 0 || !(scan.angle_increment != 0.0f) || !std::isfinite(scan.angle_increment) || !std::isfinite(scan.angle_min)) return out;
  constexpr double kTwoPi = 2.0 * M_PI;
  const double inc = scan.angle_increment;
  for (int b = 0; b < kNumBeams; ++b) {
    // The beam's bearing in the laser frame, then the nearest ray: the rays may wrap around (a
    // 360-degree laser whose angle_min is not 0), so the bearing is tried a turn either way.
    const double bearing = b * kTwoPi / kNumBeams - laser_yaw_team_rad;
    long best = -1;
    double best_err = 0.5 * std::abs(inc) + 1e-9;
    for (int turn = -2; turn <= 2; ++turn) {
      const double x = (bearing + turn * kTwoPi - scan.angle_min) / inc;
      const long i = std::lround(x);
      if (i < 0 || i >= n) continue;
      const double err = std::abs((static_cast<double>(i) - x) * inc);
      if (err <= best_err) {
        best_err = err;
        best = i;
      }
    }
    if (best < 0) continue;
    const float r = scan.ranges[static_cast<size_t>(best)];
    if (!std::isfinite(r) || r < scan.range_min || r > scan.range_max) continue;
    out[static_cast<size_t>(b)] = std::min(r, static_cast<float>(max_range_m));
  }
  return out;
}

Pose odom_to_team(const Pose& odom, const config::Ros2Config& ros2) {
  const double c = std::cos(ros2.odom_yaw_rad()), s = std::sin(ros2.odom_yaw_rad());
  return {c * odom.x_m - s * odom.y_m + ros2.odom_x_m(), s * odom.x_m + c * odom.y_m + ros2.odom_y_m(),
          odom.theta_rad + ros2.odom_yaw_rad()};
}

Pose team_to_odom(const Pose& team, const config::Ros2Config& ros2) {
  const double c = std::cos(ros2.odom_yaw_rad()), s = std::sin(ros2.odom_yaw_rad());
  const double dx = team.x_m - ros2.odom_x_m(), dy = team.y_m - ros2.odom_y_m();
  return {c * dx + s * dy, -s * dx + c * dy, team.theta_rad - ros2.odom_yaw_rad()};
}

Cell team_cell(const Pose& team) {
  return {static_cast<int>(std::lround(team.x_m / kCellSizeM)), static_cast<int>(std::lround(team.y_m / kCellSizeM))};
}

Pose cell_centre(Cell cell) { return {cell.x * kCellSizeM, cell.y * kCellSizeM, 0.0}; }

Cell neighbour(Cell cell, Action move) {
  switch (move) {
    case Action::kPlusX:
      return {cell.x + 1, cell.y};
    case Action::kMinusX:
      return {cell.x - 1, cell.y};
    case Action::kPlusY:
      return {cell.x, cell.y + 1};
    case Action::kMinusY:
      return {cell.x, cell.y - 1};
    default:
      return cell;
  }
}

double distance_m(const Pose& a, const Pose& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

}  // namespace mapless
