#pragma once
// Evaluation: N episodes from random distinct starts, summarised as in tables 7.5 / 7.9.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mapless/agent/actor.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/opening_action.hpp"
#include "mapless/trainer/team_env.hpp"

namespace mapless {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // population standard deviation
};

/// Mean and population standard deviation of `v` (zeros when empty).
MeanStd mean_std(const std::vector<double>& v);

/// Figures of an evaluation.
struct EvalSummary {
  MeanStd exploration_rate;
  /// Path length per robot in metres: each episode's mean over robots, then mean/std over episodes.
  MeanStd path_length_m;
  double success_rate = 0.0;
  double collision_rate = 0.0;
  /// Shares of episodes in which a robot moved into an obstacle, and into another robot.
  double wall_collision_rate = 0.0;
  double robot_collision_rate = 0.0;
  /// World steps (ticks) per episode, and of the successful episodes alone: the team's makespan,
  /// the ticks it took to finish (zeros when none succeeded).
  MeanStd steps;
  MeanStd makespan_steps;
  int episodes = 0;
  int robots = 0;
  /// Bytes each robot broadcasts per tick (its trajectory as 32-bit floats, and its memory of what
  /// was seen packed as SeenMemory::message_bytes says); 0 for a robot alone, which sends nothing.
  int message_bytes = 0;
  std::vector<EpisodeSummary> per_episode;
};

/// Watches an evaluation: after the reset and every step of episode `episode` (from 0), and once
/// more with `finished` set when it ends.
using EvalObserver = std::function<void(const TeamEnv& env, int episode, const EpisodeSummary* finished)>;

/// Runs `episodes` episodes with seeds hash_seed(seed, e) and summarises them; with `records_dir`,
/// writes episode_<e>.pbtxt (a record::Episode) per episode there, as mapless-sim --records does.
Result<EvalSummary> evaluate(TeamEnv& env, const TeamPolicy& policy, int episodes, std::uint64_t seed,
                             const std::string& records_dir = "", const EvalObserver& observer = {});

/// Writes a record as text to `path`.
Status write_record(const record::Episode& record, const std::string& path);

/// A team policy from one actor network per robot: sampling from its categorical distribution
/// (as in training) or, with `greedy`, the most likely move.
TeamPolicy network_policy(std::vector<Mlp<float>> actors, bool greedy, std::uint64_t seed);
/// The same for actors that may be recurrent: each robot's core state starts at zero with every
/// episode (as in training) and is carried from one decision to the next. An actor of
/// kActionsWithOpening outputs takes the opening action too: the move of the map-free explorer
/// going to `opening_choice`'s opening (nullptr: the hand rule's), lasting `opening_steps` steps
/// once taken, as in training; its robots must keep a memory (exploration.seen.viewpoints > 0).
/// With `tally`, every robot step it decides is counted there, and those the opening action moved.
TeamPolicy network_policy(std::vector<Actor> actors, bool greedy, std::uint64_t seed,
                          const OpeningScorer* opening_choice = nullptr, int opening_steps = 1,
                          std::shared_ptr<OpeningActionTally> tally = nullptr);

/// The summary as JSON: {"exploration_rate": {"mean":..,"std":..}, "path_length_m": {...},
/// "success_rate":.., "collision_rate":.., "wall_collision_rate":.., "robot_collision_rate":..,
/// "steps": {...}, "makespan_steps": {...}, "episodes":.., "robots":..,
/// "message_bytes_per_robot_per_tick":..} (docs/json.md).
nlohmann::json to_json(const EvalSummary& summary);

}  // namespace mapless
