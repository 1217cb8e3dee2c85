#pragma once
// mapless-trainer: collects every learning robot's rollouts over DDS, runs the PPO update of that
// robot's network (the same PpoLearner as in-process training), publishes the new weights, and
// writes checkpoints and metrics like `mapless train`.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mapless/common/config.hpp"
#include "mapless/dds/participant.hpp"

namespace mapless::dds {

/// How a trainer process runs.
struct TrainerOptions {
  int domain_id = 0;
  Profile profile;
  /// Environments the simulator hosts: one rollout per environment and robot makes an update.
  int envs = 1;
  /// Overrides train.total_steps (environment steps over all environments).
  std::optional<std::int64_t> total_steps;
  /// Folder for checkpoints and metrics; "" writes none.
  std::string out_dir;
  std::uint64_t seed = 1;
  bool progress = true;
  /// Resume from the checkpoints in out_dir (robot<r>.ckpt): weights, optimiser, step and update
  /// counts; metrics are appended.
  bool resume = false;
};

/// The trainer process around PpoLearner.
class TrainerApp {
 public:
  /// Builds the learners (from scratch or robot[r].init) and the DDS entities; throws BuildError.
  TrainerApp(const ExperimentFile& experiment, TrainerOptions options);
  ~TrainerApp();

  /// Updates until total steps or `stop`; writes the checkpoints at the end.
  Status run(const std::atomic<bool>& stop);

  std::int64_t env_steps() const;
  /// Mean return of the last `n` finished episodes of robot `robot` (0 if none).
  double recent_return(int robot, int n) const;
  /// Mean return of the first `n` finished episodes of robot `robot` (0 if none).
  double first_return(int robot, int n) const;
  /// Robots that learn.
  std::vector<int> learning_robots() const;
  std::uint64_t rejected_samples() const;
  /// What rejected_samples() counts, by topic and fault ("" when none).
  std::string rejected_summary() const;
  /// Rollouts acted by an older policy than the current round's: not used.
  std::uint64_t stale_rollouts() const;
  /// The largest difference, over every used rollout, between the log-probability of an action as
  /// its agent computed it and as the learner computes it before the update: float rounding
  /// (about 1e-5) when the agents ran the trainer's actor, and a recurrent core over the sequences
  /// the trainer replays. None with policy lag (a transition may come from the weights before) or
  /// before any rollout was used.
  std::optional<double> max_logprob_gap() const;
  /// Well-formed rollouts received, and those of them used in an update.
  std::uint64_t rollouts_received() const;
  std::uint64_t rollouts_used() const;
  /// Where an update cycle's wall time went, summed over the run (seconds): from one update's end
  /// to the next round's last rollout in (the agents acting, and the rollouts coming), and the
  /// updates themselves (every robot's).
  double collecting_s() const;
  double updating_s() const;
  /// The update the run started from (0, or the checkpoints' with resume).
  std::int64_t resumed_from_update() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapless::dds
