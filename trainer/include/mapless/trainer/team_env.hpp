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

/// World + exploration modules, trajectories exchanged after every step through each robot's
/// communication module (loss, range and delay of the experiment's `comm`; perfect by default).
class TeamEnv {
 public:
  /// Throws BuildError on inconsistent maps or config.
  TeamEnv(std::vector<std::shared_ptr<const MapModel>> maps, const config::Experiment& experiment);

  /// Starts an episode; module r draws from hash_seed(seed, r).
  void reset(std::uint64_t seed);
  /// Starts an episode on map `map_index` from given start cells (see World::reset).
  Status reset(std::uint64_t seed, int map_index, std::span<const Cell> starts);
  /// Steps every robot and refreshes their states; fails as World::step does.
  Status step(std::span<const Action> actions);

  /// State of robot r after the latest reset()/step().
  std::span<const float> state(int robot) const { return states_[static_cast<size_t>(robot)]; }
  int state_size(int robot) const { return modules_[static_cast<size_t>(robot)].state_size(); }
  int num_robots() const { return world_.num_robots(); }
  const StepResult& last() const { return world_.last(); }
  const World& world() const { return world_; }
  const ExplorationModule& module(int robot) const { return modules_[static_cast<size_t>(robot)]; }
  const CommModule& comm(int robot) const { return comms_[static_cast<size_t>(robot)]; }
  /// Episodes started so far (the loss model's episode counter).
  std::uint32_t episodes_started() const { return episode_; }

 private:
  void begin(std::uint64_t seed);
  void exchange_and_assemble();

  World world_;
  std::vector<ExplorationModule> modules_;
  std::vector<CommModule> comms_;
  std::vector<std::span<const float>> states_;
  std::uint32_t episode_ = 0;
  bool line_of_sight_ = false;  // comm.line_of_sight: the world decides who sees whom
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
TeamPolicy random_walk_policy(std::uint64_t seed, int num_robots);

}  // namespace mapless
