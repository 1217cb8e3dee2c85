#pragma once
// A team in one process: the world plus one exploration module per robot, trajectories exchanged
// after every step. This is the environment of in-process training and evaluation.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "mapless/agent/comm_module.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/simulator/world.hpp"
#include "mapless_config.pb.h"
#include "mapless_record.pb.h"

namespace mapless {

/// The team sizes of a TeamEnv's episodes, in robots: [min, max], each 0 = world.num_robots.
struct TeamSizes {
  int min = 0;
  int max = 0;
};

/// World + exploration modules, trajectories exchanged after every step through each robot's
/// communication module (loss, range and delay of the experiment's `comm`; perfect by default).
class TeamEnv {
 public:
  /// A team of world.num_robots, or of a size drawn per episode from `sizes` (in [1, 16]). Throws
  /// BuildError on inconsistent maps, config or sizes.
  TeamEnv(std::vector<std::shared_ptr<const MapModel>> maps, const config::Experiment& experiment,
          TeamSizes sizes = {});

  /// Starts an episode, with a team size drawn from `seed` when there are several; module r draws
  /// from hash_seed(seed, r).
  void reset(std::uint64_t seed);
  /// Starts an episode on map `map_index` from given start cells (see World::reset), one per
  /// robot: their count is the team size (kInvalidArgument outside the sizes).
  Status reset(std::uint64_t seed, int map_index, std::span<const Cell> starts);
  /// Steps every robot and refreshes their states; fails as World::step does. With
  /// exploration.move_cells > 1, one step is a macro move: the same actions repeated for up to
  /// move_cells world steps, stopped early after the step that ends the episode or after which a
  /// robot's repeated move would go into a zone that reads collision or a masked move (the
  /// module's action_mask); last() then sums the steps'
  /// rewards and new cells and ORs their collisions. `each_step`, when set, is called with every
  /// world step's own outcome (an episode record replays world steps).
  Status step(std::span<const Action> actions, const std::function<void(const StepResult&)>& each_step = {});

  /// State of robot r after the latest reset()/step().
  std::span<const float> state(int robot) const { return team_->states[static_cast<size_t>(robot)]; }
  /// Inputs of robot r's policy, r < max_robots() (the same for every team size it is in).
  int state_size(int robot) const { return teams_.back()->modules[static_cast<size_t>(robot)].state_size(); }
  /// Robots of the current episode.
  int num_robots() const { return team_->world.num_robots(); }
  /// The largest team size of any episode.
  int max_robots() const { return teams_.back()->world.num_robots(); }
  /// The outcome of the latest reset()/step() (a macro move's, summed: see step()).
  const StepResult& last() const { return move_cells_ > 1 ? macro_ : team_->world.last(); }
  /// World steps a decision may take (exploration.move_cells).
  int move_cells() const { return move_cells_; }
  const World& world() const { return team_->world; }
  const ExplorationModule& module(int robot) const { return team_->modules[static_cast<size_t>(robot)]; }
  const CommModule& comm(int robot) const { return team_->comms[static_cast<size_t>(robot)]; }
  /// Whether the message robot `from` sent at the latest tick reaches robot `to` (after its comm
  /// module's delay): the loss model's one decision for that link and tick, which anything else a
  /// robot sends in the same message (a frontier robot's map updates) shares. True for to == from.
  bool delivered(int to, int from) const {
    return to == from || team_->delivered[static_cast<size_t>(to * num_robots() + from)] != 0;
  }
  /// Episodes started so far (the loss model's episode counter).
  std::uint32_t episodes_started() const { return episode_; }

 private:
  // One world and its robots' modules for each team size.
  struct Team {
    World world;
    std::vector<ExplorationModule> modules;
    std::vector<CommModule> comms;
    std::vector<std::span<const float>> states;
    std::vector<std::span<const float>> sent;  // each robot's message of this tick
    std::vector<std::uint8_t> delivered;       // [to * n + from] of this tick
  };
  void begin(std::uint64_t seed);
  Status advance(std::span<const Action> actions);
  bool repeatable(std::span<const Action> actions) const;
  void exchange_and_assemble();

  std::vector<std::unique_ptr<Team>> teams_;  // sizes min..max
  Team* team_ = nullptr;                      // the current episode's
  int min_robots_ = 1;
  std::uint32_t episode_ = 0;
  bool line_of_sight_ = false;         // comm.line_of_sight: the world decides who sees whom
  int move_cells_ = 1;                 // exploration.move_cells
  StepResult macro_;                   // the latest macro move, summed (move_cells_ > 1 only)
  std::vector<RobotStep> macro_sums_;  // scratch of step()
};

/// Chooses every robot's action from the env's current states.
using TeamPolicy = std::function<void(const TeamEnv& env, std::span<Action> actions)>;

/// Summary of one finished episode.
struct EpisodeSummary {
  double exploration_rate = 0.0;
  std::vector<double> path_length_m;
  int steps = 0;
  bool success = false;
  bool collided = false;
  bool hit_wall = false;      // a robot moved into an obstacle
  bool hit_robot = false;     // a robot moved into another (or two into one cell)
  double total_reward = 0.0;  // summed over robots and steps
};

/// Starts an episode record: map, seed and start cells of `world`'s current episode.
void record_start(record::Episode& record, const World& world, std::uint64_t seed);
/// Appends one step (the actions taken and what they gave) to a record.
void record_step(record::Episode& record, const StepResult& result, std::span<const Action> actions);
/// Closes a record with the final exploration rate and path lengths.
void record_finish(record::Episode& record, const StepResult& result);

/// Called after the reset and after every step of an episode (a viewer or recorder watching it).
using StepObserver = std::function<void(const TeamEnv& env)>;

/// Runs one episode from reset(seed) to done with `policy`; fills `record` if given and calls
/// `observer` (if set) after the reset and after every step.
Result<EpisodeSummary> run_episode(TeamEnv& env, std::uint64_t seed, const TeamPolicy& policy,
                                   record::Episode* record = nullptr, const StepObserver& observer = {});

/// The random-walk team policy: each robot draws from random_walk_action with its own stream.
/// With `avoid_teammates`, a robot draws among the moves its module's teammate_clear_moves() leaves.
TeamPolicy random_walk_policy(std::uint64_t seed, int num_robots, bool avoid_teammates = false);

}  // namespace mapless
