#include "mapless/simulator/reward.hpp"

namespace mapless {
namespace {

// The shared else-if chain of Listings 5.1, 7.1 and 7.2; `explored` and `cells` differ by preset.
double exploration_chain(const config::ExplorationReward& r, const RewardFacts& f, bool explored, int cells) {
  if (f.collided) return r.collision();
  const double distance = r.distance_per_m() * f.moved_m;
  if (f.success) return r.success() + distance;
  if (explored) return r.new_cell() * cells + distance;
  if (!f.new_position) return r.old_position() + distance;
  if (f.on_teammate_path && r.has_teammate_position()) return r.teammate_position() + distance;
  return r.new_position() + distance;
}

}  // namespace

double compute_reward(const config::RewardConfig& config, const RewardFacts& f) {
  switch (config.preset_case()) {
    case config::RewardConfig::kCollisionAvoidance: {
      const auto& r = config.collision_avoidance();
      if (f.collided) return r.collision();
      if (f.out_of_steps) return r.survive();
      return f.new_position ? r.new_position() : 0.0;
    }
    case config::RewardConfig::kCooperativeIndividual:
      return exploration_chain(config.cooperative_individual(), f, f.own_new_cells > 0, f.sum_new_cells);
    case config::RewardConfig::kCooperativeTeam:
      return exploration_chain(config.cooperative_team(), f, f.sum_new_cells > 0, f.sum_new_cells);
    case config::RewardConfig::kExploration:
      return exploration_chain(config.exploration(), f, f.team_new_cells > 0, f.team_new_cells);
    case config::RewardConfig::PRESET_NOT_SET:
      break;
  }
  return exploration_chain(config.exploration(), f, f.team_new_cells > 0, f.team_new_cells);
}

}  // namespace mapless
