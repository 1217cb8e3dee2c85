#pragma once
// `mapless-agent --ros2`: one robot's agent driving a ROS 2 robot. It takes the robot's laser
// (sensor_msgs/LaserScan on rt/NS/scan, sensor-data QoS) and odometry (nav_msgs/Odometry on
// rt/NS/odom), maps them to the team frame and grid (robot[k].ros2 of the experiment), runs the
// exploration module and its policy, and sends each move as a goal: geometry_msgs/PoseStamped on
// rt/NS/goal_pose (Nav2's convention) or, with --cmd-vel, geometry_msgs/Twist on rt/NS/cmd_vel.
// The next move is chosen once the goal is reached (or its timeout passed) and a scan taken after.
// The other robots' trajectories come over mapless's own topics, through the communication module.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "mapless/common/config.hpp"
#include "mapless/dds/participant.hpp"

namespace mapless::dds {

/// How a ROS 2 agent runs.
struct Ros2AgentOptions {
  int domain_id = 0;
  Profile profile;
  int robot_id = 0;
  /// ROS 2 namespace of the robot's topics ("" or "/": none): rt/NS/scan, rt/NS/odom, ...
  std::string ros_namespace;
  /// Send geometry_msgs/Twist on NS/cmd_vel (a robot without a planner) instead of goal poses.
  bool cmd_vel = false;
  std::string policy;
  bool greedy = false;
  /// Drive by the hand-made map-free explorer (OpeningsRobot) instead of a policy; the experiment
  /// must keep a memory of what was seen (exploration.seen).
  bool openings = false;
  /// The experiment's seed by default: the first decision's module starts as episode 0 of
  /// `mapless eval` does (the same seed gives the same moves on the same scans).
  std::uint64_t seed = 1;
  /// Stop after this many moves (0: when stopped).
  std::int64_t steps = 0;
  bool progress = false;
};

/// Counts of a ROS 2 agent.
struct Ros2AgentStats {
  std::uint64_t decisions = 0;
  std::uint64_t goals_reached = 0;
  std::uint64_t goals_timed_out = 0;
  std::uint64_t rejected_samples = 0;
};

/// The agent on a ROS 2 robot.
class Ros2AgentApp {
 public:
  /// Loads the policy, builds the DDS entities; throws BuildError with context.
  Ros2AgentApp(const ExperimentFile& experiment, Ros2AgentOptions options);
  ~Ros2AgentApp();
  /// Drives the robot until `stop` or the step count. Errors only when the middleware fails.
  Status run(const std::atomic<bool>& stop);
  Ros2AgentStats stats() const;
  /// The ROS 2 topic names it uses ("rt/NS/scan", ...), for messages.
  std::string topic(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "rt/" + the namespace (without leading or trailing slashes, then a slash) + name: ROS 2's
/// topic name on DDS.
std::string ros2_topic(const std::string& ros_namespace, const std::string& name);

}  // namespace mapless::dds
