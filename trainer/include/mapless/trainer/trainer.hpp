#pragma once
// In-process PPO training: vectorized TeamEnvs, one network per robot (robots learning or fixed)
// or one network for the whole team.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mapless/agent/opening_action.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/ppo.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless/trainer/worker_pool.hpp"

namespace mapless {

class FrontierPlanner;
class OptimalSearch;

/// What `mapless train` was asked beyond the experiment file.
struct TrainOptions {
  /// Folder for checkpoints and metrics; "" writes nothing.
  std::string out_dir;
  /// Overrides train.total_steps when set.
  std::optional<std::int64_t> total_steps;
  /// Overrides the experiment's seed when set.
  std::optional<std::uint64_t> seed;
  /// Checkpoint to start robot r from, overriding robot[r].policy.
  std::map<int, std::string> init;
  /// Overrides train.threads when set (0 = every core).
  std::optional<int> threads;
  /// Print a progress line.
  bool progress = true;
};

/// One finished episode, as logged.
struct EpisodeLog {
  std::int64_t env_steps = 0;
  double exploration_rate = 0.0;
  std::vector<double> returns;  // per robot
  std::vector<double> path_length_m;
  int length = 0;
  bool success = false;
  bool collided = false;
};

/// The learner of robot `robot`: fresh (seeded from `seed`) or started from `init_override`,
/// robot[r].init (learning robots) or robot[r].policy (fixed robots); throws BuildError. A critic
/// of critic_inputs > state_size (centralised) starts from a checkpoint's narrower critic widened.
std::unique_ptr<PpoLearner> build_learner(const ExperimentFile& experiment, int robot, int state_size,
                                          std::uint64_t seed, const std::string& init_override, int critic_inputs = 0);

/// Trains every learning robot's network with PPO in one process.
class Trainer {
 public:
  /// Builds envs and learners, loads initial checkpoints; throws BuildError with context.
  Trainer(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps, TrainOptions options);
  ~Trainer();

  /// Runs until total_steps or until `stop` becomes true; writes checkpoints and metrics.
  Status run(const std::atomic<bool>* stop = nullptr);

  /// The network robot `robot` runs (the one shared network with team.share_policy).
  const PpoLearner& learner(int robot) const { return *learners_[static_cast<size_t>(learner_index(robot))]; }
  int num_robots() const { return static_cast<int>(learns_.size()); }
  const std::vector<EpisodeLog>& episodes() const { return episodes_; }
  std::int64_t env_steps() const { return env_steps_; }
  /// Mean of the last `n` episodes' exploration rate and success (for progress and tests).
  double recent_exploration_rate(int n) const;
  double recent_success_rate(int n) const;
  /// Threads collecting the rollouts (at most one per environment) and running the updates
  /// (train.threads resolved).
  int threads() const { return pool_->threads(); }
  /// Wall-clock seconds run() spent collecting rollouts and updating the networks (GAE, the
  /// shared rollout's gathering and the PPO updates), summed over its updates.
  double collect_seconds() const { return collect_s_; }
  /// With the opening action (exploration.seen.opening_action): the share of robot steps that
  /// took it, over the run and over the last rollout; 0 without.
  double opening_action_share() const { return opening_tally_.share(); }
  double last_opening_action_share() const { return last_opening_tally_.share(); }
  double update_seconds() const { return update_s_; }

 private:
  struct Chunk;
  struct FinishedEpisode;
  int learner_index(int robot) const { return shared_ ? 0 : robot; }
  /// A teacher labels the transitions (ppo.teacher).
  bool teaching() const { return experiment_.config.ppo().teacher() != config::TEACHER_NONE; }
  const PpoLearner& robot_learner(int robot) const { return *learners_[static_cast<size_t>(learner_index(robot))]; }
  Status write_checkpoints() const;
  /// Gathers every robot slot's transitions of the rollout (advantages computed) that were in
  /// their episode's team into shared_rollout_, slot by slot.
  void gather_shared(int batch);
  /// Collects `steps` steps of the chunk's environments into the rollouts (on the chunk's thread).
  void collect(Chunk& chunk, int steps);

  ExperimentFile experiment_;
  TrainOptions options_;
  std::uint64_t seed_;
  std::int64_t total_steps_;
  std::vector<TeamEnv> envs_;
  // exploration.seen.opening_action: the actor's outputs (kNumActions, or one more) and, per
  // environment, the moves its opening action stands for.
  int actions_ = kNumActions;
  std::optional<OpeningScorer> opening_choice_;
  std::vector<OpeningActions> opening_actions_;
  // One per robot, or one for the whole team (team.share_policy), which then learns from every
  // robot's rollout at once (shared_rollout_).
  bool shared_ = false;
  // team.centralized_critic: the critic's inputs are the state and then kTeamStateFeatures.
  bool central_ = false;
  std::vector<std::unique_ptr<PpoLearner>> learners_;
  std::vector<bool> learns_;
  std::vector<Rollout> rollouts_;
  Rollout shared_rollout_;
  std::vector<std::int64_t> episode_counter_;
  std::vector<EpisodeLog> episodes_;
  std::int64_t env_steps_ = 0;
  std::int64_t updates_ = 0;
  double collect_s_ = 0.0, update_s_ = 0.0;
  OpeningActionTally opening_tally_, last_opening_tally_;  // over the run, over the last rollout
  // The updates' minibatch shuffles, per robot (robot 0's for a shared network): robots of their
  // own networks update side by side (update_each), each from its own stream.
  std::vector<Rng> rngs_;
  // Per environment: its sampling stream (so that a rollout does not depend on how the
  // environments are split over threads), and its robots' running episode returns.
  std::vector<Rng> env_rngs_;
  std::vector<std::vector<double>> ep_return_;
  // Per robot, step-major (t * envs + e): the rewards (time-limit cuts bootstrapped) and dones.
  std::vector<std::vector<float>> rewards_;
  std::vector<std::vector<std::uint8_t>> dones_;
  // Per robot slot, step-major: 1 where the slot was in its episode's team (team sizes drawn per
  // episode leave the others out).
  std::vector<std::vector<std::uint8_t>> active_;
  // With a recurrent actor: per robot slot, the core's state in each environment (core size x
  // envs), and per environment, 1 until its episode's first step has been decided.
  std::vector<Eigen::MatrixXf> core_state_;
  std::vector<std::uint8_t> episode_start_;
  // With TEACHER_FRONTIER: per environment, the teacher's planner (a grid of that episode's map).
  std::vector<std::unique_ptr<FrontierPlanner>> teachers_;
  // With TEACHER_OPTIMAL: per environment, the exact search of each map (index as the world's).
  std::vector<std::vector<OptimalSearch>> optimal_;
  std::vector<std::unique_ptr<Chunk>> chunks_;  // contiguous environments, four per thread
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace mapless
