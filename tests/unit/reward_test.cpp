#include "mapless/simulator/reward.hpp"

#include <gtest/gtest.h>

namespace mapless {
namespace {

RewardFacts facts(int own, int team, int sum, bool new_pos = false) {
  RewardFacts f;
  f.own_new_cells = own;
  f.team_new_cells = team;
  f.sum_new_cells = sum;
  f.new_position = new_pos;
  return f;
}

TEST(Reward, ExplorationPresetFollowsListing51) {
  config::RewardConfig c;
  c.mutable_exploration();  // defaults -100, 100, 1, -1, -5
  RewardFacts f = facts(3, 3, 3);
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 3.0);
  f.collided = true;
  f.success = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -100.0);  // collision comes first
  f.collided = false;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 100.0);
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 0, 0, true)), -1.0);
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 0, 0, false)), -5.0);
}

TEST(Reward, UnsetPresetIsTheExplorationPreset) {
  const config::RewardConfig c;
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(2, 2, 2)), 2.0);
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 0, 0, false)), -5.0);
}

TEST(Reward, CooperativeIndividualPaysOnlyWhenThisRobotExplores) {
  config::RewardConfig c;
  c.mutable_cooperative_individual()->set_new_cell(0.5);
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(2, 5, 6)), 0.5 * 6);  // robot 1 + robot 2 cells
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 4, 4, true)), -1.0);  // the other explored, not this one
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 4, 4, false)), -5.0);
}

TEST(Reward, CooperativeTeamPaysWhenAnyRobotExplores) {
  config::RewardConfig c;
  c.mutable_cooperative_team();
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 4, 4, false)), 4.0);
  EXPECT_DOUBLE_EQ(compute_reward(c, facts(0, 0, 0, true)), -1.0);
}

TEST(Reward, DistanceCostIsAddedToEveryMoveButACollision) {
  config::RewardConfig c;
  c.mutable_exploration()->set_distance_per_m(-2.0);
  RewardFacts f = facts(3, 3, 3);
  f.moved_m = 0.2;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 3.0 - 0.4);
  f.success = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 100.0 - 0.4);
  f.collided = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -100.0);
  RewardFacts revisit = facts(0, 0, 0, false);
  revisit.moved_m = 0.2;
  EXPECT_DOUBLE_EQ(compute_reward(c, revisit), -5.0 - 0.4);
  revisit.moved_m = 0.0;  // a stay costs nothing for distance
  EXPECT_DOUBLE_EQ(compute_reward(c, revisit), -5.0);
}

TEST(Reward, TeammatePositionReplacesNewPositionOnlyWhenSet) {
  config::RewardConfig c;
  c.mutable_cooperative_individual();
  RewardFacts f = facts(0, 0, 0, true);
  f.on_teammate_path = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -1.0);  // unset: new_position
  c.mutable_cooperative_individual()->set_teammate_position(-3.0);
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -3.0);
  f.on_teammate_path = false;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -1.0);
  f.on_teammate_path = true;
  f.new_position = false;  // a revisit of its own path stays a revisit
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -5.0);
  f.own_new_cells = f.sum_new_cells = 2;  // exploring comes first
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 2.0);
}

TEST(Reward, CollisionAvoidanceFollowsSection7121) {
  config::RewardConfig c;
  c.mutable_collision_avoidance();  // -1, +1, 0.01
  RewardFacts f;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 0.0);
  f.new_position = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 0.01);
  f.out_of_steps = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), 1.0);
  f.collided = true;
  EXPECT_DOUBLE_EQ(compute_reward(c, f), -1.0);
}

}  // namespace
}  // namespace mapless
