#pragma once
// Reward presets of the dissertation (section 7.1.2.1, Listings 5.1, 7.1, 7.2) as a pure function.

#include <span>

#include "mapless_config.pb.h"

namespace mapless {

/// What one step meant for one robot, as the reward presets need it.
struct RewardFacts {
  bool collided = false;
  /// The team exploration rate reached success_rate at this step.
  bool success = false;
  /// The episode reached max_episode_steps at this step.
  bool out_of_steps = false;
  /// The robot's cell is new to its own path.
  bool new_position = false;
  /// The robot's cell had been visited by another robot before this step.
  bool on_teammate_path = false;
  /// Metres the robot moved this step (0 for a collision or a stay).
  double moved_m = 0.0;
  /// Cells this robot saw first at this step (several robots may count the same cell).
  int own_new_cells = 0;
  /// Cells the team saw first at this step (each counted once).
  int team_new_cells = 0;
  /// Sum over robots of their own_new_cells.
  int sum_new_cells = 0;
};

/// Reward of one robot for one step under `config` (the exploration preset if none is set).
double compute_reward(const config::RewardConfig& config, const RewardFacts& facts);

}  // namespace mapless
