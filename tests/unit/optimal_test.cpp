#include "mapless/trainer/optimal.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "mapless/trainer/team_env.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

TEST(Optimal, CorridorStepsMatchHandCountedTours) {
  // Six cells, radius 0: every cell must be stood on.
  const auto m = test::model_of("########\n#......#\n########\n", 3.5, 0.0);
  EXPECT_EQ(optimal_exploration_steps(*m, {1, 1}, 1.0).value(), 5);  // from an end: walk to the other
  EXPECT_EQ(optimal_exploration_steps(*m, {3, 1}, 1.0).value(), 7);  // 2 west, then 5 east
  EXPECT_EQ(optimal_exploration_steps(*m, {4, 1}, 1.0).value(), 7);  // 2 east, then 5 west
  EXPECT_EQ(optimal_exploration_steps(*m, {1, 1}, 0.5).value(), 2);  // 3 of 6 cells
}

TEST(Optimal, RadiusSeesAroundTheRobot) {
  // Radius 0.2 m in a 3 x 3 room: the centre sees its cross of 5; a corner must be reached too.
  const auto m = test::model_of(test::open_room(3, 3), 3.5, 0.2);
  EXPECT_EQ(optimal_exploration_steps(*m, {2, 2}, 5.0 / 9.0).value(), 0);
  // All 9 cells. From the centre: one step to an edge centre sees two corners, two more to the
  // opposite edge centre see the other two: 3. From an edge centre: through the centre to the
  // opposite edge centre: 2.
  EXPECT_EQ(optimal_exploration_steps(*m, {2, 2}, 1.0).value(), 3);
  EXPECT_EQ(optimal_exploration_steps(*m, {1, 2}, 1.0).value(), 2);
  const auto all = optimal_exploration_steps_all(*m, 1.0).value();
  ASSERT_EQ(all.size(), 9u);
  EXPECT_EQ(*std::min_element(all.begin(), all.end()), 2);
  EXPECT_FALSE(optimal_exploration_steps(*test::model_of(test::open_room(9, 9)), {1, 1}, 1.0).ok());  // 81 cells
}

TEST(OptimalSearch, ItsFirstMovesWalkAShortestTourFromAnyState) {
  // Given the six-cell corridor, radius 0 (slot s is cell x = s + 1 of row 1),
  const auto m = test::model_of("########\n#......#\n########\n", 3.5, 0.0);
  auto search = OptimalSearch::make(*m, 1.0);
  ASSERT_TRUE(search.ok());
  // when the robot starts at x = 3, the shorter tour goes west first (2 west, 5 east),
  auto a = search->from({3, 1}, 0);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->steps, 7);
  EXPECT_EQ(a->move, static_cast<int>(Action::kMinusX));
  // and following the answers, each a step shorter, reaches every cell in that many moves.
  Cell at{3, 1};
  std::uint64_t explored = 0;
  int moves = 0;
  for (int remaining = a->steps; remaining > 0; --remaining) {
    explored |= std::uint64_t{1} << (at.x - 1);
    const auto step = search->from(at, explored);
    ASSERT_TRUE(step.ok());
    EXPECT_EQ(step->steps, remaining);
    at.x += kActionDx[step->move];
    ++moves;
  }
  explored |= std::uint64_t{1} << (at.x - 1);
  EXPECT_EQ(explored, 0x3Fu);
  EXPECT_EQ(moves, 7);
  // Once everything is explored there is no move; from half explored (the west end walked), the
  // rest is a walk east.
  EXPECT_EQ(search->from({6, 1}, 0x3F)->move, -1);
  EXPECT_EQ(search->from({6, 1}, 0x3F)->steps, 0);
  EXPECT_EQ(search->from({1, 1}, 0x07)->steps, 5);
  EXPECT_EQ(search->from({1, 1}, 0x07)->move, static_cast<int>(Action::kPlusX));
  EXPECT_FALSE(search->from({0, 0}, 0).ok());  // a wall
  EXPECT_FALSE(OptimalSearch::make(*test::model_of(test::open_room(9, 9)), 1.0).ok());  // 81 cells
}

TEST(OptimalSearch, ItsMovesInAWorldReachTheRateInTheFewestSteps) {
  // Given a world on a small maze explored within a cell of the robot, from every start cell,
  const std::string maze = "#######\n#..#..#\n#.##..#\n#.....#\n#######\n";
  const auto m = test::model_of(maze, 3.5, 0.2);
  auto e = test::default_experiment();
  e.mutable_world()->set_exploration_radius_m(0.2);
  e.mutable_world()->set_success_rate(1.0);
  e.mutable_world()->set_max_episode_steps(200);
  TeamEnv env({m}, e);
  auto search = OptimalSearch::make(*m, 1.0);
  ASSERT_TRUE(search.ok());
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    env.reset(seed);
    const Cell start = env.last().robots[0].cell;
    const int fewest = optimal_exploration_steps(*m, start, 1.0).value();
    // when the robot makes the search's move from the world's state each step,
    int steps = 0;
    while (!env.last().done && steps < 200) {
      const auto a = search->from(env.last().robots[0].cell, search->explored_slots(env.world()));
      ASSERT_TRUE(a.ok());
      ASSERT_GE(a->move, 0);
      const Action move = static_cast<Action>(a->move);
      ASSERT_TRUE(env.step(std::span<const Action>(&move, 1)).is_ok());
      ++steps;
    }
    // then the episode succeeds in the fewest steps from its start.
    EXPECT_TRUE(env.last().success) << "seed " << seed;
    EXPECT_EQ(steps, fewest) << "seed " << seed;
  }
}

}  // namespace
}  // namespace mapless
