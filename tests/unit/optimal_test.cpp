#include "mapless/trainer/optimal.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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

}  // namespace
}  // namespace mapless
