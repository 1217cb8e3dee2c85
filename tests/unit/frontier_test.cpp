#include "mapless/trainer/frontier.hpp"

#include <gtest/gtest.h>

#include "test_maps.hpp"

namespace mapless {
namespace {

// One robot on the reference map, the budget of the reference experiment.
config::Experiment reference_experiment() {
  auto e = test::default_experiment(1);
  e.clear_map();
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  return e;
}

// The frontier explorer's episodes of seeds 0 to 9 on the reference map under `e`, by seed.
std::vector<std::pair<std::uint64_t, EpisodeSummary>> frontier_on_reference(const config::Experiment& e) {
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  std::vector<std::pair<std::uint64_t, EpisodeSummary>> out;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto s = run_episode(env, seed, frontier_policy(e.world(), seed));
    if (!s.ok()) throw std::runtime_error(s.status().message());
    out.emplace_back(seed, s.value());
  }
  return out;
}

TEST(Frontier, GivenAKnownDeadEndWhenAFrontierLiesBehindThenTheRobotTurnsToIt) {
  // Corridor 1 cell high; radius 0.2 m: the robot at x = 1 (west end) knows x = 1, 2; the frontier is east.
  auto e = test::default_experiment(1);
  e.mutable_world()->set_exploration_radius_m(0.2);
  TeamEnv env({test::model_of(test::open_room(8, 1), 3.5, 0.2)}, e);
  const Cell start{1, 1};
  ASSERT_TRUE(env.reset(1, 0, std::span(&start, 1)).is_ok());
  FrontierPlanner planner(10, 3, 3.5, 0.2, 1, 1);
  Action a[1];
  planner.act(env.world().last(), a);
  EXPECT_EQ(a[0], Action::kPlusX);
  EXPECT_EQ(planner.cell(2, 1), FrontierPlanner::kFree);
  EXPECT_EQ(planner.cell(0, 1), FrontierPlanner::kOccupied);  // the wall west, hit at 0.2 m
  EXPECT_EQ(planner.cell(5, 1), FrontierPlanner::kUnknown);   // beyond the known radius
}

TEST(Frontier, MinPosAndTheUtilityDiscountSendTwoRobotsInACorridorDifferentWays) {
  // Given a corridor 3 cells high and 30 long, robot 0 at x = 14 and robot 1 beside it at x = 15
  // in its middle row, each knowing 1 m around it: frontiers at both ends of what they know
  auto e = test::default_experiment(2);
  e.mutable_world()->set_exploration_radius_m(1.0);
  TeamEnv env({test::model_of(test::open_room(30, 3), 3.5, 1.0)}, e);
  const Cell starts[2] = {{14, 2}, {15, 2}};
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  for (const auto a : {FrontierAssignment::kMinPos, FrontierAssignment::kUtilityDiscount}) {
    FrontierPlanner planner(32, 5, 3.5, 1.0, 2, 1, a);
    Action moves[2];
    // When the team plans
    planner.act(env.world().last(), moves);
    // Then each robot heads for the end it is nearer to: robot 0 west, robot 1 east
    EXPECT_EQ(moves[0], Action::kMinusX) << static_cast<int>(a);
    EXPECT_EQ(moves[1], Action::kPlusX) << static_cast<int>(a);
  }
}

TEST(Frontier, MinPosLeavesAFrontierToTheRobotNearerToIt) {
  // Given a corridor 3 cells high, robot 0 at x = 16 and robot 1 at x = 10, each knowing 1 m
  // around it (x 5 to 21): robot 0 is 5 cells from the east frontier (x = 21) and 11 from the
  // west (x = 5), robot 1 5 from the west and 11 from the east
  auto e = test::default_experiment(2);
  e.mutable_world()->set_exploration_radius_m(1.0);
  TeamEnv env({test::model_of(test::open_room(30, 3), 3.5, 1.0)}, e);
  const Cell starts[2] = {{16, 2}, {10, 2}};
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  FrontierPlanner planner(32, 5, 3.5, 1.0, 2, 1, FrontierAssignment::kMinPos);
  Action moves[2];
  planner.act(env.world().last(), moves);
  // Then robot 0 goes east and robot 1 west, each to the frontier where no teammate is nearer
  EXPECT_EQ(moves[0], Action::kPlusX);
  EXPECT_EQ(moves[1], Action::kMinusX);
}

TEST(Frontier, NoisyAndDroppedBeamsDoNotClearWalls) {
  // Given a noisy laser (5 cm, 25 % of beams dropped): a grid that trusted every beam marked walls
  // free where a long or dropped beam seemed to pass them, and walked into them in every episode.
  auto e = reference_experiment();
  e.mutable_world()->set_range_noise_std_m(0.05);
  e.mutable_world()->set_beam_dropout(0.25);
  for (const auto& [seed, s] : frontier_on_reference(e)) {
    EXPECT_FALSE(s.collided) << "seed " << seed;
    EXPECT_GT(s.exploration_rate, 0.8) << "seed " << seed;
  }
}

TEST(Frontier, MapsWhereTheGivenPoseSaysNotWhereTheRobotIs) {
  // Given a robot whose pose drifted 1 m east while it stayed in its cell
  auto e = test::default_experiment(1);
  e.mutable_world()->set_exploration_radius_m(0.2);
  TeamEnv env({test::model_of(test::open_room(12, 1), 3.5, 0.2)}, e);
  const Cell start{1, 1};
  ASSERT_TRUE(env.reset(1, 0, std::span(&start, 1)).is_ok());
  FrontierPlanner planner(14, 3, 3.5, 0.2, 1, 1);
  Action a[1];
  planner.act(env.world().last(), a);  // at the start: pose 0, the origin is this cell
  EXPECT_EQ(planner.cell(6, 1), FrontierPlanner::kUnknown);
  StepResult drifted = env.world().last();
  drifted.robots[0].pose.x_m += 1.0;
  // when it plans again, then its scan is put where it believes it is (5 cells east)
  planner.act(drifted, a);
  EXPECT_EQ(planner.cell(6, 1), FrontierPlanner::kFree);
  EXPECT_EQ(planner.cell(7, 1), FrontierPlanner::kFree);  // 0.2 m beyond the believed cell
}

TEST(Frontier, ExploresTheReferenceMapWithoutCollisions) {
  for (const auto& [seed, s] : frontier_on_reference(reference_experiment())) {
    EXPECT_FALSE(s.collided);
    EXPECT_TRUE(s.success) << "seed " << seed << " rate " << s.exploration_rate;
    EXPECT_LT(s.path_length_m[0], 40.0);
  }
}

TEST(Frontier, TwoRobotsShareTheMapAndSplitTheWork) {
  auto e = test::default_experiment(2);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  TeamEnv two(maps.value(), e);
  e.mutable_world()->set_num_robots(1);
  TeamEnv one(maps.value(), e);
  double path_two = 0, path_one = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto s2 = run_episode(two, seed, frontier_policy(two.world().world_config(), seed));
    auto s1 = run_episode(one, seed, frontier_policy(one.world().world_config(), seed));
    ASSERT_TRUE(s2.ok() && s1.ok());
    EXPECT_TRUE(s2->success);
    path_two += (s2->path_length_m[0] + s2->path_length_m[1]) / 2;
    path_one += s1->path_length_m[0];
  }
  EXPECT_LT(path_two, 0.8 * path_one);  // each robot walks clearly less than a lone robot
}

// Eight robots of the reference map, seeds 0 to 19: the robot collisions of the frontier team, and
// (with avoidance) every move a robot made that went into or next to a position it had heard of a
// teammate while a move clear of them and of the walls was open to it.
struct TeamRun {
  int robot_collisions = 0;
  int moves_next_to_a_teammate = 0;
  int successes = 0;
};
TeamRun eight_frontier_robots(bool avoid, FrontierAssignment assignment = FrontierAssignment::kNearest) {
  auto e = test::default_experiment(8);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  TeamRun out;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    TeamPolicy frontier = frontier_policy(e.world(), seed, avoid, assignment);
    TeamPolicy checked = [&](const TeamEnv& en, std::span<Action> actions) {
      frontier(en, actions);
      for (int r = 0; r < en.num_robots(); ++r) {
        const std::uint8_t clear = en.module(r).teammate_clear_moves();
        const std::uint8_t open = static_cast<std::uint8_t>(clear & allowed_moves(en.module(r).zones()));
        const int a = static_cast<int>(actions[static_cast<size_t>(r)]);
        if (open != 0 && !((clear >> a) & 1u)) ++out.moves_next_to_a_teammate;
      }
    };
    auto s = run_episode(env, seed, checked);
    if (!s.ok()) throw std::runtime_error(s.status().message());
    out.robot_collisions += s->hit_robot ? 1 : 0;
    out.successes += s->success ? 1 : 0;
  }
  return out;
}

TEST(Frontier, TeammateAvoidanceKeepsEightRobotsApart) {
  // Given eight frontier robots on the reference map, with and without teammate avoidance
  const TeamRun with = eight_frontier_robots(true), without = eight_frontier_robots(false);
  // Then with it no robot ever moves into or next to a teammate's heard position while it had a
  // clear move, and none collides; without it some episodes end in a robot collision
  EXPECT_EQ(with.moves_next_to_a_teammate, 0);
  EXPECT_EQ(with.robot_collisions, 0);
  EXPECT_GT(without.robot_collisions, 0);
  EXPECT_GT(without.moves_next_to_a_teammate, 0);
  EXPECT_GE(with.successes, 18) << "the team should still finish";
  // And so with the coordinated assignments
  for (const auto a : {FrontierAssignment::kMinPos, FrontierAssignment::kUtilityDiscount}) {
    const TeamRun coordinated = eight_frontier_robots(true, a);
    EXPECT_EQ(coordinated.moves_next_to_a_teammate, 0) << static_cast<int>(a);
    EXPECT_EQ(coordinated.robot_collisions, 0) << static_cast<int>(a);
    EXPECT_GE(coordinated.successes, 18) << static_cast<int>(a);
  }
}

}  // namespace
}  // namespace mapless
