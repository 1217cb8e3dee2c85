#pragma once
// The grid world: robots on 0.2 m cells, moving one cell along +x, -x, +y or -y, sensing with a
// 360-beam Bresenham laser. Plain C++, no middleware: the simulator process is a shell around it.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mapless/common/rng.hpp"
#include "mapless/common/status.hpp"
#include "mapless/common/types.hpp"
#include "mapless/simulator/map_model.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// What one robot senses and earns at one step.
struct RobotStep {
  /// Ranges in metres; walls and other robots stop a beam.
  LaserScan scan{};
  /// Pose in the team frame (origin at robot 0's start cell), metres: what the robot is given,
  /// which drifts from `cell` with world.pose_drift_std_m (dead reckoning).
  Pose pose;
  Cell cell;
  double reward = 0.0;
  /// Cells this robot saw that the team had not explored before this step.
  int new_cells = 0;
  /// The move hit an obstacle or another robot (or two robots wanted the same cell); it stayed.
  bool collided = false;
  /// The collision was with another robot (its cell or its target), not with an obstacle.
  bool hit_robot = false;
  /// The robot's cell is new to its own path.
  bool new_position = false;
  /// Length of the robot's path so far, metres.
  double path_length_m = 0.0;
};

/// The outcome of reset() or step() for the whole team.
struct StepResult {
  std::vector<RobotStep> robots;
  /// Steps taken in this episode (0 after reset).
  int step = 0;
  /// Explored reachable cells / reachable cells, in [0, 1].
  double team_exploration_rate = 0.0;
  /// Cells the team explored for the first time at this step.
  int team_new_cells = 0;
  /// The episode is over (collision, success, step limit or path budget).
  bool done = false;
  /// The team reached success_rate.
  bool success = false;
  /// The episode was cut by the step limit or the path budget (no collision, no success).
  bool truncated = false;
};

/// A world on one of several maps (one drawn per episode). Deterministic for a seed; step()
/// allocates nothing once the cells it visits are in the map's cache (maps cached whole when
/// built: always). Many worlds may share the same MapModels and be stepped side by side, on
/// different threads.
class World {
 public:
  /// Throws BuildError if a map has fewer reachable cells than robots or configs disagree.
  World(std::vector<std::shared_ptr<const MapModel>> maps, const config::WorldConfig& world,
        const config::RewardConfig& reward);

  /// Starts an episode: draws a map, then distinct random reachable start cells.
  const StepResult& reset(std::uint64_t seed);
  /// Starts an episode on map `map_index` from the given start cells (distinct, reachable).
  Status reset(std::uint64_t seed, int map_index, std::span<const Cell> starts);

  /// Moves every robot by its action (one per robot) and senses. Fails if the episode is over
  /// or the number of actions is wrong; the result is then unchanged.
  Status step(std::span<const Action> actions);

  /// The latest reset() or step() outcome.
  const StepResult& last() const { return result_; }

  int num_robots() const { return num_robots_; }
  int map_index() const { return map_index_; }
  const MapModel& map() const { return *maps_[static_cast<size_t>(map_index_)]; }
  int num_maps() const { return static_cast<int>(maps_.size()); }
  Cell start_cell(int robot) const { return starts_[static_cast<size_t>(robot)]; }
  Cell cell(int robot) const { return cells_[static_cast<size_t>(robot)]; }
  /// Explored cells as a bitmap of map().bitmap_words() words (see MaskWord).
  std::span<const std::uint64_t> explored_bitmap() const { return explored_; }
  int explored_cells() const { return explored_count_; }
  bool is_explored(Cell c) const;
  /// Whether robots a and b see each other: no obstacle cell on the Bresenham line between their
  /// cells (the cells themselves excluded). Symmetric; a robot sees itself. For radios that do not
  /// pass walls (comm.line_of_sight).
  bool line_of_sight(int a, int b) const;
  /// Bit j set when robot j is in line of sight of robot `robot`.
  std::uint32_t in_sight_mask(int robot) const;
  const config::WorldConfig& world_config() const { return world_config_; }
  const config::RewardConfig& reward_config() const { return reward_config_; }

 private:
  void begin_episode(std::uint64_t seed, int map_index, std::span<const Cell> starts);
  void update_coverage();
  void sense();

  std::vector<std::shared_ptr<const MapModel>> maps_;
  config::WorldConfig world_config_;
  config::RewardConfig reward_config_;
  int num_robots_;
  Rng rng_;
  int map_index_ = 0;
  std::vector<Cell> starts_;
  std::vector<Cell> cells_;
  std::vector<Cell> targets_;
  std::vector<Pose> drift_;  // per robot: the given pose minus the true one, metres
  std::vector<std::uint64_t> explored_;
  int explored_count_ = 0;
  std::vector<std::vector<std::uint8_t>> visited_;  // per robot, per grid cell
  // Scratch for coverage near other robots (their cells stop rays): cells seen, and a stamp
  // per grid cell so each is counted once per robot.
  std::vector<int> scratch_cells_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
  std::vector<std::size_t> seen_begin_, seen_end_;  // per robot range in scratch_cells_, or empty
  std::vector<bool> seen_slow_;
  std::vector<CellScratch> scratch_;  // per robot, for cells the map's cache has no room for
  std::vector<CellView> views_;       // per robot: its cell's static scan and coverage this step
  // Per beam, the first step at which another robot cuts it (kNoCut: none); the beams touched.
  static constexpr std::uint16_t kNoCut = 0xFFFF;
  std::array<std::uint16_t, kNumBeams> cut_;
  std::vector<int> cut_beams_;
  StepResult result_;
};

/// Numbers of the team's state that the simulator gives a robot each step for a centralised critic
/// (team_state_features).
inline constexpr int kTeamStateFeatures = 5;

/// The team's state as the simulator knows it, for robot `robot`, into `out` (kTeamStateFeatures
/// numbers): the team's exploration rate, the share of max_episode_steps used, the team size over
/// 16, and the true distances from this robot to its nearest teammate and to its teammates on
/// average, in units of 10 m (both 0 when it is alone). Training-time information for a
/// centralised critic (team.centralized_critic): no robot's policy sees it.
void team_state_features(const World& world, int robot, std::span<float> out);

}  // namespace mapless
