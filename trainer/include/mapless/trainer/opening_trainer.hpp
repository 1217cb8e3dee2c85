#pragma once
// Training the map-free explorer's choice of opening (OpeningScorer) with PPO: the team explores
// with the hand-made explorer's memory, router and walking, each robot's choice of opening drawn
// at every decision from the scorer's softmax over the openings it may go to; the reward is each
// robot's newly seen cells less a cost per metre walked. The scorer starts as the hand rule (the
// teacher) and the critic reads a few numbers of the robot's memory. In one process, plain C++.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "mapless/agent/opening_scorer.hpp"
#include "mapless/common/status.hpp"
#include "mapless/simulator/world.hpp"
#include "mapless_checkpoint.pb.h"
#include "mapless_config.pb.h"

namespace mapless {

/// Numbers the critic reads at a decision (opening_value_features).
inline constexpr int kOpeningValueFeatures = 8;

/// The critic's inputs at a decision: the candidates / 32, their summed utility / 10 m^2, the
/// nearest and the mean route / 10 m (1 when none), whether one is the goal in hand, the episode's
/// step / 1000, the kept viewpoints / the memory's capacity, and the teammates heard / 8.
std::array<float, kOpeningValueFeatures> opening_value_features(std::span<const OpeningCandidate> candidates,
                                                                const SeenMemory& memory, int step, int teammates);

/// PPO's loss for one decision among logits.size() candidates: -min(r A, clip(r, 1 +- clip) A)
/// - entropy_coef H, r = p(chosen) / exp(old_logp); its gradient with respect to the logits into
/// `d_logits` (same size), the choice's entropy H (nats) into *entropy when given.
float opening_choice_loss(std::span<const float> logits, int chosen, float old_logp, float advantage, float clip,
                          float entropy_coef, std::span<float> d_logits, float* entropy = nullptr);

/// Settings of a training run (`mapless train-openings`).
struct OpeningTrainConfig {
  long long env_steps = 2'000'000;  // team steps, all environments together
  int envs = 8;                     // environments stepped side by side
  int threads = 1;
  int rollout_steps = 256;  // team steps of each environment between updates
  int epochs = 4;
  int minibatch = 1024;  // decisions
  double learning_rate = 3e-4;
  double gamma = 0.99;
  double lambda = 0.95;
  double clip = 0.2;
  double entropy_coef = 0.0;
  double value_coef = 0.5;
  double max_grad_norm = 0.5;
  float cell_reward = 0.1f;    // per newly seen cell
  bool team_cells = false;     // the team's new cells, shared out over its robots, instead of the robot's own
  float metre_cost = 0.5f;     // per metre walked
  float temperature_m = 0.5f;  // the teacher's: logits are -cost / temperature
  int hidden = 16;             // the scorer's and the critic's tanh units
  int decision_steps = 1;      // steps between choices (ChoicePacing)
  std::uint64_t seed = 1;
};

/// What an update reports.
struct OpeningTrainProgress {
  long long env_steps = 0;
  int update = 0, updates = 0;
  int episodes = 0;                                                        // finished during this update's rollout
  double exploration_rate = 0.0, path_length_m = 0.0, success_rate = 0.0;  // over those episodes
  double mean_reward = 0.0;                                                // per decision
  double entropy = 0.0;                                                    // of the choice, nats, mean over decisions
};

/// Trains a scorer from the teacher on the experiment's maps (team sizes as team.min_robots and
/// max_robots say) and returns it as a policy file's message (scorer, critic, env_steps). The
/// experiment is readied with prepare_openings_experiment. `progress`, when set, is called after
/// every update; a set `stop` ends the run after the update in hand (the scorer so far is returned).
/// Fails on a config out of range (each setting named).
Result<checkpoint::OpeningPolicy> train_opening_scorer(
    std::vector<std::shared_ptr<const MapModel>> maps, config::Experiment experiment, const OpeningTrainConfig& config,
    const std::function<void(const OpeningTrainProgress&)>& progress = {}, const std::atomic<bool>* stop = nullptr);

}  // namespace mapless
