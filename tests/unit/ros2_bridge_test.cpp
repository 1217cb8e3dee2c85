// The ROS 2 bridge: scans of any beam count and range onto the agent's 360 beams, odometry onto
// the team frame and grid.
#include "mapless/agent/ros2_bridge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace mapless {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(ResampleScan, SameBeamsAreCopied) {
  std::vector<float> r(360);
  for (int i = 0; i < 360; ++i) r[static_cast<size_t>(i)] = 0.5f + 0.01f * static_cast<float>(i % 100);
  const RosScan s{r, 0.0f, static_cast<float>(2 * M_PI / 360), 0.0f, 3.5f};
  const LaserScan out = resample_scan(s, 0.0, 3.5);
  for (int b = 0; b < 360; ++b) EXPECT_EQ(out[static_cast<size_t>(b)], r[static_cast<size_t>(b)]) << b;
}

TEST(ResampleScan, RobotHeadingTurnsTheBeams) {
  std::vector<float> r(360, 3.5f);
  r[0] = 1.0f;  // straight ahead of the laser
  const RosScan s{r, 0.0f, static_cast<float>(2 * M_PI / 360), 0.0f, 3.5f};
  const LaserScan out = resample_scan(s, 90 * kDeg, 3.5);  // the robot faces the team frame's +y
  EXPECT_FLOAT_EQ(out[90], 1.0f);
  EXPECT_FLOAT_EQ(out[0], 3.5f);
}

TEST(ResampleScan, NarrowDenseLaserLeavesTheRestOutOfRange) {
  // 270 degrees in 1081 rays (a common 2D lidar), from -135 to +135 degrees, everything at 2 m.
  std::vector<float> r(1081, 2.0f);
  const RosScan s{r, static_cast<float>(-135 * kDeg), static_cast<float>(270 * kDeg / 1080), 0.1f, 30.0f};
  const LaserScan out = resample_scan(s, 0.0, 3.5);
  int covered = 0;
  for (int b = 0; b < 360; ++b) {
    const bool seen = b <= 135 || b >= 225;
    EXPECT_FLOAT_EQ(out[static_cast<size_t>(b)], seen ? 2.0f : 3.5f) << b;
    covered += seen;
  }
  EXPECT_EQ(covered, 271);
}

TEST(ResampleScan, InvalidRangesReadOutOfRangeAndLongOnesAreCut) {
  std::vector<float> r(360, 1.0f);
  r[10] = std::numeric_limits<float>::quiet_NaN();
  r[11] = std::numeric_limits<float>::infinity();
  r[12] = 0.01f;  // below range_min
  r[13] = 40.0f;  // above range_max
  r[14] = 10.0f;  // valid, beyond the agent's laser range
  const RosScan s{r, 0.0f, static_cast<float>(2 * M_PI / 360), 0.05f, 30.0f};
  const LaserScan out = resample_scan(s, 0.0, 3.5);
  for (int b : {10, 11, 12, 13, 14}) EXPECT_FLOAT_EQ(out[static_cast<size_t>(b)], 3.5f) << b;
  EXPECT_FLOAT_EQ(out[15], 1.0f);
}

TEST(ResampleScan, WrapsAroundAndSurvivesDegenerateScans) {
  // A full turn from -180 degrees: beam 0 (+x) is ray 180, beam 270 is ray 90.
  std::vector<float> r(360);
  for (int i = 0; i < 360; ++i) r[static_cast<size_t>(i)] = static_cast<float>(i) / 100.0f;
  const RosScan s{r, static_cast<float>(-M_PI), static_cast<float>(2 * M_PI / 360), 0.0f, 10.0f};
  const LaserScan out = resample_scan(s, 0.0, 5.0);
  EXPECT_FLOAT_EQ(out[0], 1.80f);
  EXPECT_FLOAT_EQ(out[270], 0.90f);
  EXPECT_FLOAT_EQ(out[90], 2.70f);
  const RosScan empty{{}, 0.0f, 0.1f, 0.0f, 1.0f};
  EXPECT_FLOAT_EQ(resample_scan(empty, 0.0, 3.5)[0], 3.5f);
  const RosScan zero_step{r, 0.0f, 0.0f, 0.0f, 10.0f};
  EXPECT_FLOAT_EQ(resample_scan(zero_step, 0.0, 3.5)[5], 3.5f);
}

TEST(Ros2Frames, OdometryToTeamAndBack) {
  config::Ros2Config c;
  c.set_odom_x_m(1.0);
  c.set_odom_y_m(-2.0);
  c.set_odom_yaw_rad(M_PI / 2);
  const Pose team = odom_to_team({0.4, 0.0, 0.1}, c);
  EXPECT_NEAR(team.x_m, 1.0, 1e-12);
  EXPECT_NEAR(team.y_m, -1.6, 1e-12);
  EXPECT_NEAR(team.theta_rad, 0.1 + M_PI / 2, 1e-12);
  const Pose back = team_to_odom(team, c);
  EXPECT_NEAR(back.x_m, 0.4, 1e-12);
  EXPECT_NEAR(back.y_m, 0.0, 1e-12);
  EXPECT_NEAR(back.theta_rad, 0.1, 1e-12);
  // The identity leaves a pose's bits alone: the grid positions of mapless's world stay exact.
  const config::Ros2Config id;
  const Pose p = odom_to_team({3.6000000000000001, -0.2, 0.0}, id);
  EXPECT_EQ(p.x_m, 3.6000000000000001);
  EXPECT_EQ(p.y_m, -0.2);
}

TEST(Ros2Frames, CellsAndMoves) {
  EXPECT_EQ(team_cell({0.29, -0.31, 0}), (Cell{1, -2}));
  EXPECT_EQ(team_cell({-0.09, 0.09, 0}), (Cell{0, 0}));
  EXPECT_EQ(neighbour({2, 3}, Action::kPlusX), (Cell{3, 3}));
  EXPECT_EQ(neighbour({2, 3}, Action::kMinusX), (Cell{1, 3}));
  EXPECT_EQ(neighbour({2, 3}, Action::kPlusY), (Cell{2, 4}));
  EXPECT_EQ(neighbour({2, 3}, Action::kMinusY), (Cell{2, 2}));
  EXPECT_EQ(neighbour({2, 3}, Action::kStay), (Cell{2, 3}));
  const Pose c = cell_centre({18, -1});
  EXPECT_EQ(c.x_m, 18 * kCellSizeM);
  EXPECT_EQ(c.y_m, -1 * kCellSizeM);
  EXPECT_DOUBLE_EQ(distance_m({0, 0, 0}, {0.3, 0.4, 1}), 0.5);
}

}  // namespace
}  // namespace mapless
