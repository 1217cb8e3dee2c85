#pragma once
// The exploration module of one robot (section 5.2): zones, own trajectory, others' trajectories,
// and the state vector the policy reads. Plain C++, no middleware.

#include <array>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "mapless/agent/point_encoder.hpp"
#include "mapless/agent/seen_memory.hpp"
#include "mapless/agent/trajectory.hpp"
#include "mapless/agent/zones.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/common/types.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// Numbers in the state of a robot: 8 zones, 2k own trajectory, 2 k_others for the others'
/// trajectories when the team has more than one robot, the range sectors, 2 per teammate
/// position when the team has more than one robot, and 2 per point of the memory of what was
/// seen (exploration.seen.state_openings + state_viewpoints; none of the last three by default).
constexpr int state_size(int trajectory_points, int others_points, int num_robots, int range_sectors = 0,
                         int teammate_positions = 0, int memory_points = 0) {
  return kNumZones + 2 * trajectory_points + (num_robots > 1 ? 2 * others_points + 2 * teammate_positions : 0) +
         range_sectors + 2 * memory_points;
}
static_assert(state_size(50, 50, 1) == 108, "one robot, k = 50: 108 inputs (section 7.1.3)");
static_assert(state_size(50, 50, 2) == 208, "two robots, k = 50: 208 inputs (section 7.1.3)");

/// Inputs of robot `robot`'s policy in a team of `num_robots` under `experiment`: what its
/// ExplorationModule's state_size() is (listen, team.share_policy and the trajectory points).
int robot_state_size(const config::Experiment& experiment, int robot, int num_robots);
/// Where robot `robot`'s state holds points, for a point encoder: its own trajectory points, then
/// the others' when its state has them (as robot_state_size decides), then the memory's openings
/// and viewpoints when the state reads them (exploration.seen.state_openings, state_viewpoints).
std::vector<PointSet> robot_point_sets(const config::Experiment& experiment, int robot, int num_robots);

/// Bit a set when move a is allowed: its zone does not read collision (all four if every zone does).
std::uint8_t allowed_moves(const Zones& zones);

/// Adds a large negative number to the logits of moves not in `allowed`, so they get probability 0.
template <class S>
void mask_logits(std::span<S> logits, std::uint8_t allowed) {
  for (size_t a = 0; a < logits.size(); ++a) {
    if (!((allowed >> a) & 1u)) logits[a] -= S(1e8);
  }
}

/// Turns scans, poses and received trajectories into the state vector of one robot.
class ExplorationModule {
 public:
  /// Throws BuildError on an invalid config or robot index. A module that does not `listen`
  /// leaves the others' trajectories out of its state (the one-robot state). A listening module
  /// of a robot alone has them only with `others_when_alone` (zeros: team.share_policy, whose one
  /// network serves every team size).
  ExplorationModule(const config::ExplorationConfig& config, int num_robots, int robot_index, bool listen = true,
                    bool others_when_alone = false);

  /// Starts an episode from the first scan and pose; forgets the others' trajectories.
  void reset(std::span<const float, kNumBeams> scan_m, const Pose& pose, std::uint64_t seed);
  /// Takes the scan and pose after a step: re-encodes the zones and adds the pose to the trajectory.
  void step(std::span<const float, kNumBeams> scan_m, const Pose& pose);
  /// Stores the latest message received from robot `robot` (not this one): its trajectory vector
  /// (a vector of another size is cut or zero-padded) and, with a memory of what was seen, the
  /// memory's message after it, merged into this robot's memory. Robots never heard from
  /// contribute nothing.
  void receive(int robot, std::span<const float> message);

  /// Gives the module a memory of what was seen (exploration.seen, viewpoints > 0), which every
  /// reset() empties and every reset() and step() feeds with the scan; `radius_m` is the world's
  /// exploration radius. The state then grows by the memory's points it reads (seen.state_openings,
  /// state_viewpoints). Throws BuildError on a config outside its ranges.
  void enable_seen_memory(const config::SeenConfig& config, double radius_m);
  /// The memory of what was seen, or null without one.
  const SeenMemory* seen_memory() const { return seen_ ? &*seen_ : nullptr; }
  /// What this robot broadcasts: its trajectory vector, then its memory's message when it has one
  /// (which carries the memory's next viewpoints in turn: call it once a tick).
  std::span<const float> message();
  /// Bytes of message() on the wire: the trajectory as 32-bit floats, and the memory packed
  /// (SeenMemory::message_bytes).
  int message_bytes() const {
    return 8 * trajectory_.capacity() + (seen_ ? seen_->message_bytes() : 0);
  }
  /// Malformed memory messages received (and not merged) since construction.
  std::uint64_t rejected_messages() const { return rejected_; }

  /// The state: zones (1..4) | own trajectory | others (if more than one robot) | range sectors
  /// (0..1, with exploration.range_sectors) | the nearest teammates' last received positions
  /// (with exploration.teammate_positions, if more than one robot) | the memory's nearest
  /// openings, then its nearest viewpoints (with seen.state_openings, state_viewpoints; nearest
  /// first, zeros where it has fewer); trajectory points and positions in the team frame or, with
  /// TRAJECTORY_FRAME_EGOCENTRIC, relative to the current position.
  /// Draws random numbers (when merging many robots' trajectories): call it once per step.
  std::span<const float> state();
  int state_size() const { return static_cast<int>(state_.size()); }

  const Zones& zones() const { return zones_; }
  /// Moves the policy may choose: allowed_moves(zones()) with mask_collision_moves, else all four;
  /// with mask_teammate_moves, less the moves into a cell within one cell (4-connected) of a
  /// teammate's last received position, unless that leaves none.
  std::uint8_t action_mask() const;
  /// The moves (bit a = action a) that do not go into a cell within one cell (4-connected) of a
  /// teammate's last received position: mask_teammate_moves's rule, for baselines too. 0xF when no
  /// teammate was heard; may be 0. FrontierPlanner::block_teammates applies the same rule on the
  /// frontier explorer's grid.
  std::uint8_t teammate_clear_moves() const;
  const Trajectory& trajectory() const { return trajectory_; }
  /// The latest trajectory vector received from robot `robot` (2k numbers, team frame, metres),
  /// or empty if none came this episode or `robot` is this one.
  std::span<const float> received(int robot) const {
    if (robot < 0 || robot >= num_robots_ || robot == robot_index_ || !heard_[static_cast<size_t>(robot)]) return {};
    return received_[static_cast<size_t>(robot)];
  }
  int robot_index() const { return robot_index_; }
  int num_robots() const { return num_robots_; }

 private:
  ZoneEncoder encoder_;
  Trajectory trajectory_;
  int num_robots_;
  int robot_index_;
  int others_points_;
  bool listen_;
  bool egocentric_;
  bool mask_moves_;
  bool mask_teammates_;
  Rng rng_;
  Zones zones_{};
  int range_sectors_;
  float sector_range_m_;
  int teammate_positions_;  // inputs for this many teammates' positions (0 when not listening)
  // Writes the memory's nearest openings and viewpoints into the state's last numbers `out`.
  void write_memory_points(std::span<float> out, Point2 here);
  std::vector<std::pair<float, int>> nearest_;  // scratch: (squared distance, robot) of the heard
  std::array<float, kNumBeams> sectors_{};  // the first range_sectors_ are the scan's sectors
  std::vector<std::vector<float>> received_;  // per robot, 2k numbers
  std::vector<bool> heard_;
  std::vector<std::span<const float>> others_view_;
  MergeScratch merge_scratch_;
  std::vector<float> state_;
  std::optional<SeenMemory> seen_;
  int state_openings_ = 0, state_viewpoints_ = 0;  // the memory's points in the state
  std::vector<std::pair<float, int>> by_distance_;  // scratch: (squared distance, index) of the memory's points
  std::vector<float> message_;  // trajectory | memory, with a memory only
  std::uint64_t rejected_ = 0;
};

/// The random-walk baseline (section 6.3): a uniformly drawn move among those whose zone is not
/// collision and that `clear` allows (bit a = action a; teammate avoidance), else among those whose
/// zone is not collision, else any move. With `clear` 0xF it draws as the dissertation's walk.
Action random_walk_action(const Zones& zones, Rng& rng, std::uint8_t clear = 0xF);

}  // namespace mapless
