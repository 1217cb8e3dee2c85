#pragma once
// What a mapless agent needs to drive a ROS 2 robot, without any middleware: a laser scan of any
// beam count and angular range resampled to the agent's 360 team-frame beams, odometry mapped to
// the team frame and grid, and a move turned into a goal in the odometry frame.

#include <cstdint>
#include <span>

#include "mapless/common/types.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// A planar laser scan as sensor_msgs/LaserScan gives it: ranges at angle_min + i * angle_increment
/// in the laser's frame (radians, counterclockwise), valid within [range_min, range_max] (metres).
struct RosScan {
  std::span<const float> ranges;
  float angle_min = 0.0f;
  float angle_increment = 0.0f;
  float range_min = 0.0f;
  float range_max = 0.0f;
};

/// The scan as the agent's kNumBeams beams, beam b pointing b degrees counterclockwise from the
/// team frame's +x, for a laser whose frame points `laser_yaw_team_rad` in the team frame. Each
/// beam takes the nearest ray; a beam no ray covers, or whose ray reads NaN, inf or outside
/// [range_min, range_max], reads `max_range_m` (out of range), as do ranges beyond it.
LaserScan resample_scan(const RosScan& scan, double laser_yaw_team_rad, double max_range_m);

/// A pose in the robot's odometry frame (metres, radians) in the team frame, by `ros2`'s odometry
/// origin and heading.
Pose odom_to_team(const Pose& odom, const config::Ros2Config& ros2);
/// The inverse of odom_to_team.
Pose team_to_odom(const Pose& team, const config::Ros2Config& ros2);

/// The grid cell a team-frame position is in, counted from the team origin's cell (0.2 m cells).
Cell team_cell(const Pose& team);
/// The team-frame pose of a cell's centre (heading 0): what the agent takes as its position when
/// it decides, so that the grid, not the odometry's last millimetres, sets its trajectory.
Pose cell_centre(Cell cell);
/// The cell one move away (0 = +x, 1 = -x, 2 = +y, 3 = -y).
Cell neighbour(Cell cell, Action move);

/// Distance in the plane between two poses, metres.
double distance_m(const Pose& a, const Pose& b);

}  // namespace mapless
