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

}  // namespace
}  // namespace mapless
