#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/status.hpp"

#include <gtest/gtest.h>

namespace mapless {
namespace {

LaserScan far_scan() {
  LaserScan s;
  s.fill(3.5f);
  return s;
}

TEST(ExplorationModule, StateSizesMatchTheDissertation) {
  config::ExplorationConfig c;
  EXPECT_EQ(ExplorationModule(c, 1, 0).state_size(), 108);
  EXPECT_EQ(ExplorationModule(c, 2, 1).state_size(), 208);
  EXPECT_EQ(ExplorationModule(c, 8, 3).state_size(), 208);
  c.set_trajectory_points(30);
  EXPECT_EQ(ExplorationModule(c, 1, 0).state_size(), 68);
}

TEST(ExplorationModule, StateIsZonesThenOwnTrajectoryThenOthers) {
  config::ExplorationConfig c;
  c.set_trajectory_points(3);
  ExplorationModule m(c, 2, 0);
  auto scan = far_scan();
  for (int b = 85; b <= 95; ++b) scan[static_cast<size_t>(b)] = 0.2f;  // wall north
  m.reset(scan, {0.0, 0.0, 0.0}, 1);
  m.step(far_scan(), {0.2, 0.0, 0.0});
  const float other[] = {1.0f, 1.2f, 0.8f, 1.2f, 0.0f, 0.0f};
  m.receive(1, other);
  const auto s = m.state();
  ASSERT_EQ(s.size(), 8u + 6u + 6u);
  for (int z = 0; z < 8; ++z) EXPECT_EQ(s[static_cast<size_t>(z)], 1.0f);  // the wall is gone after the step
  EXPECT_FLOAT_EQ(s[8], 0.2f);   // newest first
  EXPECT_FLOAT_EQ(s[9], 0.0f);
  EXPECT_FLOAT_EQ(s[10], 0.0f);  // the start
  EXPECT_FLOAT_EQ(s[11], 0.0f);
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(s[14 + static_cast<size_t>(i)], other[i]);
}

TEST(ExplorationModule, OthersAreZeroUntilHeardAndResetForgetsThem) {
  config::ExplorationConfig c;
  c.set_trajectory_points(2);
  ExplorationModule m(c, 3, 2);
  m.reset(far_scan(), {0.0, 0.0, 0.0}, 1);
  auto s = m.state();
  for (size_t i = 8 + 4; i < s.size(); ++i) EXPECT_EQ(s[i], 0.0f);
  const float other[] = {1.0f, 1.0f, 0.4f, 0.4f};
  m.receive(0, other);
  m.receive(2, other);  // its own id: ignored
  s = m.state();
  EXPECT_FLOAT_EQ(s[12], 1.0f);
  EXPECT_FLOAT_EQ(s[14], 0.4f);
  m.reset(far_scan(), {0.0, 0.0, 0.0}, 1);
  s = m.state();
  for (size_t i = 12; i < s.size(); ++i) EXPECT_EQ(s[i], 0.0f);
}

TEST(ExplorationModule, ASharedPolicyGivesEveryTeamSizeTheSameInputs) {
  config::Experiment e;
  e.mutable_exploration()->set_trajectory_points(5);
  // One network per robot: a lone robot has the one-robot state.
  EXPECT_EQ(robot_state_size(e, 0, 1), 18);
  EXPECT_EQ(robot_state_size(e, 0, 3), 28);
  e.mutable_team()->set_share_policy(true);
  for (int n : {1, 2, 4, 8}) EXPECT_EQ(robot_state_size(e, n - 1, n), 28) << n;
  // Alone, the others' part of the state is there and zero.
  ExplorationModule alone(e.exploration(), 1, 0, true, true);
  ASSERT_EQ(alone.state_size(), 28);
  alone.reset(far_scan(), Pose{1.0, 2.0}, 3);
  alone.step(far_scan(), Pose{1.2, 2.0});
  const auto s = alone.state();
  EXPECT_FLOAT_EQ(s[8], 1.2f);
  for (size_t i = 18; i < s.size(); ++i) EXPECT_EQ(s[i], 0.0f) << i;
  // A robot that does not listen keeps the one-robot state.
  e.add_robot()->set_listen(false);
  EXPECT_EQ(robot_state_size(e, 3, 4), 18);
}

TEST(ExplorationModule, RangeSectorsComeLastSoANarrowerNetworkWidensToThem) {
  config::Experiment e;
  auto& x = *e.mutable_exploration();
  x.set_trajectory_points(2);
  x.set_range_sectors(4);
  x.set_sector_range_m(2.0);
  EXPECT_EQ(robot_state_size(e, 0, 1), 8 + 4 + 4);
  EXPECT_EQ(robot_state_size(e, 0, 2), 8 + 4 + 4 + 4);
  ExplorationModule m(x, 2, 0);
  ASSERT_EQ(m.state_size(), 20);
  auto scan = far_scan();
  scan[90] = 0.5f;  // sector 1 (+y)
  m.reset(far_scan(), {0.0, 0.0, 0.0}, 1);
  m.step(scan, {0.2, 0.0, 0.0});
  const float other[] = {1.0f, 1.2f, 0.8f, 1.2f};
  m.receive(1, other);
  const auto s = m.state();
  EXPECT_FLOAT_EQ(s[8], 0.2f);  // own trajectory where it was
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(s[12 + static_cast<size_t>(i)], other[i]);
  EXPECT_FLOAT_EQ(s[16], 1.0f);
  EXPECT_FLOAT_EQ(s[17], 0.25f);
  EXPECT_FLOAT_EQ(s[18], 1.0f);
  EXPECT_FLOAT_EQ(s[19], 1.0f);
  // The sectors follow each scan, from the reset on.
  m.reset(scan, {0.0, 0.0, 0.0}, 1);
  EXPECT_FLOAT_EQ(m.state()[17], 0.25f);
  m.step(far_scan(), {0.0, 0.2, 0.0});
  EXPECT_FLOAT_EQ(m.state()[17], 1.0f);
}

TEST(ExplorationModule, TeammatePositionsComeLastNearestFirst) {
  // Given robot 0 of 4 with 2 teammate positions after 4 range sectors, egocentric: when robots 3
  // and 1 are heard (robot 2 never), then the state ends with robot 1's then robot 3's newest
  // point relative to robot 0 (nearest first), after the sectors; with one heard, the second slot
  // is zeros; a robot that does not listen has none.
  config::Experiment e;
  auto& x = *e.mutable_exploration();
  x.set_trajectory_points(2);
  x.set_range_sectors(4);
  x.set_teammate_positions(2);
  x.set_trajectory_frame(config::TRAJECTORY_FRAME_EGOCENTRIC);
  EXPECT_EQ(robot_state_size(e, 0, 1), 8 + 4 + 4) << "alone, no teammates";
  EXPECT_EQ(robot_state_size(e, 0, 4), 8 + 4 + 4 + 4 + 4);
  ExplorationModule m(x, 4, 0);
  ASSERT_EQ(m.state_size(), 24);
  m.reset(far_scan(), {1.0, 1.0, 0.0}, 1);
  const float far_one[] = {3.0f, 1.0f, 2.8f, 1.0f};   // robot 3: 2 m away
  const float near_one[] = {1.0f, 1.4f, 1.0f, 1.6f};  // robot 1: 0.4 m away
  m.receive(3, far_one);
  auto s = m.state();
  EXPECT_FLOAT_EQ(s[20], 2.0f);
  EXPECT_FLOAT_EQ(s[21], 0.0f);
  EXPECT_EQ(s[22], 0.0f);
  EXPECT_EQ(s[23], 0.0f);
  EXPECT_FLOAT_EQ(s[16], 1.0f) << "the sectors stay where they were";
  m.receive(1, near_one);
  s = m.state();
  EXPECT_FLOAT_EQ(s[20], 0.0f);
  EXPECT_NEAR(s[21], 0.4f, 1e-6);
  EXPECT_FLOAT_EQ(s[22], 2.0f);
  EXPECT_FLOAT_EQ(s[23], 0.0f);
  // In the team frame, the positions themselves.
  x.set_trajectory_frame(config::TRAJECTORY_FRAME_TEAM);
  ExplorationModule team(x, 4, 0);
  team.reset(far_scan(), {1.0, 1.0, 0.0}, 1);
  team.receive(3, far_one);
  EXPECT_FLOAT_EQ(team.state()[20], 3.0f);
  EXPECT_FLOAT_EQ(team.state()[21], 1.0f);
  // A new episode forgets who was heard.
  team.reset(far_scan(), {1.0, 1.0, 0.0}, 2);
  EXPECT_EQ(team.state()[20], 0.0f);
  EXPECT_EQ(ExplorationModule(x, 4, 0, false).state_size(), 8 + 4 + 4) << "not listening: none";
  x.set_teammate_positions(8);
  EXPECT_THROW(ExplorationModule(x, 4, 0), BuildError);
}

TEST(ExplorationModule, RangeSectorsThatDoNotSplitTheScanAreRefused) {
  config::ExplorationConfig c;
  c.set_range_sectors(7);
  EXPECT_THROW(ExplorationModule(c, 1, 0), BuildError);
  c.set_range_sectors(8);
  c.set_sector_range_m(0.0);
  EXPECT_THROW(ExplorationModule(c, 1, 0), BuildError);
}

TEST(ExplorationModule, BadRobotIndexThrows) {
  config::ExplorationConfig c;
  EXPECT_THROW(ExplorationModule(c, 2, 2), BuildError);
  EXPECT_THROW(ExplorationModule(c, 0, 0), BuildError);
}

TEST(RandomWalk, NeverPicksAMoveIntoACollisionZone) {
  Zones z;
  z.fill(ZoneStatus::kSafe);
  z[static_cast<size_t>(kActionZone[0])] = ZoneStatus::kCollision;
  z[static_cast<size_t>(kActionZone[2])] = ZoneStatus::kCollision;
  Rng rng(1);
  int counts[4] = {};
  for (int i = 0; i < 1000; ++i) ++counts[static_cast<int>(random_walk_action(z, rng))];
  EXPECT_EQ(counts[0], 0);
  EXPECT_EQ(counts[2], 0);
  EXPECT_GT(counts[1], 400);
  EXPECT_GT(counts[3], 400);
}

}  // namespace
}  // namespace mapless

namespace mapless {
namespace {

TEST(ExplorationModule, EgocentricFrameGivesPointsRelativeToTheCurrentPosition) {
  config::ExplorationConfig c;
  c.set_trajectory_points(3);
  c.set_trajectory_frame(config::TRAJECTORY_FRAME_EGOCENTRIC);
  ExplorationModule m(c, 2, 0);
  LaserScan far;
  far.fill(3.5f);
  m.reset(far, {0.0, 0.0, 0.0}, 1);
  m.step(far, {0.2, 0.0, 0.0});
  const float other[] = {1.0f, 1.2f, 0.0f, 0.0f, 0.0f, 0.0f};
  m.receive(1, other);
  const auto s = m.state();
  EXPECT_FLOAT_EQ(s[8], 0.0f);    // here
  EXPECT_FLOAT_EQ(s[10], -0.2f);  // the start, 0.2 m behind
  EXPECT_FLOAT_EQ(s[12], 0.0f);   // empty slot stays zero
  EXPECT_FLOAT_EQ(s[14], 0.8f);   // the other robot's point, from here
  EXPECT_FLOAT_EQ(s[15], 1.2f);
  EXPECT_FLOAT_EQ(s[16], 0.0f);   // its empty slots stay zero
}

TEST(Trajectory, FilledMarksPointsAndEmptySlots) {
  Rng rng(1);
  Trajectory t(10, config::MERGE_LAST);
  t.reset({1, 1});
  EXPECT_TRUE(t.filled(0));
  EXPECT_FALSE(t.filled(1));
  for (int i = 0; i < 10; ++i) t.push({static_cast<float>(i), 2}, rng);
  // Past capacity and merged: slots 7, 8 are empty (see MergeLastKeepsFreshPointsAndStart...).
  EXPECT_TRUE(t.filled(6));
  EXPECT_FALSE(t.filled(7));
  EXPECT_FALSE(t.filled(8));
  EXPECT_TRUE(t.filled(9));
}

}  // namespace
}  // namespace mapless

namespace mapless {
namespace {

TEST(ActionMask, CollisionZonesAreMaskedUnlessEveryMoveIsBlocked) {
  Zones z;
  z.fill(ZoneStatus::kRisk);
  EXPECT_EQ(allowed_moves(z), 0xF);
  z[static_cast<size_t>(kActionZone[1])] = ZoneStatus::kCollision;
  EXPECT_EQ(allowed_moves(z), 0xF & ~(1u << 1));
  z.fill(ZoneStatus::kCollision);
  EXPECT_EQ(allowed_moves(z), 0xF);  // boxed in: nothing to prefer
  float logits[4] = {0.0f, 3.0f, 0.0f, 0.0f};
  mask_logits<float>(logits, 0xF & ~(1u << 1));
  EXPECT_EQ(argmax<float>(logits), 0);
  Rng rng(1);
  for (int i = 0; i < 200; ++i) EXPECT_NE(sample_categorical<float>(logits, rng), 1);
}

TEST(ActionMask, MovesNextToATeammateAreMaskedUnlessNoneWouldBeLeft) {
  config::ExplorationConfig c;
  c.set_trajectory_points(4);
  c.set_mask_teammate_moves(true);
  ExplorationModule m(c, 3, 0);
  m.reset(far_scan(), Pose{1.0, 1.0}, 1);
  EXPECT_EQ(m.action_mask(), 0xF);  // no teammate heard yet
  const auto at = [](float x, float y) { return std::vector<float>{x, y, 0, 0, 0, 0, 0, 0}; };
  // A teammate two cells east: +x would aim at the cell it can step into.
  m.receive(1, at(1.4f, 1.0f));
  EXPECT_EQ(m.action_mask(), 0xF & ~(1u << static_cast<int>(Action::kPlusX)));
  // Another diagonal to the north-west: -x and +y lead next to it.
  m.receive(2, at(0.8f, 1.2f));
  EXPECT_EQ(m.action_mask(), 1u << static_cast<int>(Action::kMinusY));
  // Boxed in on every side: the moves the zones allow are kept.
  m.receive(2, at(1.0f, 0.6f));
  m.receive(1, at(1.0f, 1.4f));
  ExplorationModule boxed(c, 5, 0);
  boxed.reset(far_scan(), Pose{1.0, 1.0}, 1);
  boxed.receive(1, at(1.4f, 1.0f));
  boxed.receive(2, at(0.6f, 1.0f));
  boxed.receive(3, at(1.0f, 1.4f));
  boxed.receive(4, at(1.0f, 0.6f));
  EXPECT_EQ(boxed.action_mask(), 0xF);
  EXPECT_EQ(boxed.teammate_clear_moves(), 0);  // what the baselines read: nothing is clear
  // Off by default, but the rule stays there for the baselines.
  c.set_mask_teammate_moves(false);
  ExplorationModule off(c, 2, 0);
  off.reset(far_scan(), Pose{1.0, 1.0}, 1);
  off.receive(1, at(1.2f, 1.0f));
  EXPECT_EQ(off.action_mask(), 0xF);
  EXPECT_EQ(off.teammate_clear_moves(), 0xF & ~(1u << static_cast<int>(Action::kPlusX)));
}

TEST(RandomWalk, DrawsOnlyAmongTheMovesTeammateAvoidanceLeaves) {
  Zones open{};
  open.fill(ZoneStatus::kSafe);
  Zones west_wall = open;
  west_wall[static_cast<size_t>(kActionZone[static_cast<int>(Action::kMinusX)])] = ZoneStatus::kCollision;
  Rng rng(3), same(3), plain(3);
  int counts[kNumActions] = {};
  for (int i = 0; i < 400; ++i) {
    // Given +x and +y next to a teammate, and -x into a wall
    const auto clear = static_cast<std::uint8_t>(0xF & ~(1u << 0) & ~(1u << 2));
    const Action a = random_walk_action(west_wall, rng, clear);
    ++counts[static_cast<int>(a)];
    // With every move clear it draws as the dissertation's walk.
    EXPECT_EQ(random_walk_action(west_wall, same), random_walk_action(west_wall, plain, 0xF));
  }
  // Then only -y is drawn; with nothing clear, the moves the zones allow.
  EXPECT_EQ(counts[static_cast<int>(Action::kMinusY)], 400);
  for (int i = 0; i < 100; ++i) EXPECT_NE(random_walk_action(west_wall, rng, 0), Action::kMinusX);
}

TEST(ActionMask, TheModuleMasksOnlyWhenConfigured) {
  config::ExplorationConfig c;
  LaserScan s;
  s.fill(3.5f);
  for (int b = 0; b < 23; ++b) s[static_cast<size_t>(b)] = s[static_cast<size_t>(359 - b)] = 0.2f;  // wall at +x
  ExplorationModule plain(c, 1, 0);
  plain.reset(s, {}, 1);
  EXPECT_EQ(plain.action_mask(), 0xF);
  c.set_mask_collision_moves(true);
  ExplorationModule masked(c, 1, 0);
  masked.reset(s, {}, 1);
  EXPECT_EQ(masked.action_mask(), 0xE);
}

}  // namespace
}  // namespace mapless
