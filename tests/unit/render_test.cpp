#include "mapless/trainer/render.hpp"

#include <gtest/gtest.h>

#include "mapless/trainer/team_env.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

TEST(Render, ReplaysARecordAndDrawsWallsExploredCellsAndPaths) {
  auto e = test::default_experiment(1);
  e.mutable_world()->set_exploration_radius_m(0.2);
  e.mutable_world()->set_max_path_m(1.0);
  std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(8, 4), 3.5, 0.2)};
  TeamEnv env(maps, e);
  record::Episode rec;
  ASSERT_TRUE(run_episode(env, 3, random_walk_policy(3, 1), &rec).ok());
  auto img = render_episode(maps, e, rec, 8);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->width, 10 * 8);
  EXPECT_EQ(img->height, 6 * 8 + 16);  // the map and a margin for the scale bar
  auto at = [&](int x, int y) { return &img->rgb[static_cast<size_t>((y * img->width + x) * 3)]; };
  EXPECT_LT(at(2, 2)[0], 100);  // the top-left corner is wall: dark
  // The start ring of robot 0 is red.
  const Cell s{rec.start_cell_xy(0), rec.start_cell_xy(1)};
  const auto* ring = at(s.x * 8 + 4 + 2, (6 - 1 - s.y) * 8 + 4);  // 2.5 px from the centre: on the ring
  EXPECT_GT(ring[0], 180);
  EXPECT_LT(ring[1], 100);
  // A tampered record does not replay.
  rec.mutable_step(0)->mutable_robot(0)->set_cell_x(rec.step(0).robot(0).cell_x() + 3);
  EXPECT_FALSE(render_episode(maps, e, rec, 8).ok());
}

TEST(Render, AnEpisodeOfMacroMovesIsRecordedWorldStepByWorldStepAndReplays) {
  // Given decisions of up to 4 cells in a corridor,
  auto e = test::default_experiment(1);
  e.mutable_exploration()->set_move_cells(4);
  std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(40, 3))};
  TeamEnv env(maps, e);
  record::Episode rec;
  // when a random walk's episode is recorded,
  auto summary = run_episode(env, 4, random_walk_policy(4, 1), &rec);
  ASSERT_TRUE(summary.ok());
  // then the record holds every world step, more than the decisions, and replays.
  EXPECT_EQ(rec.step_size(), summary->steps);
  int moves = 0;
  for (int t = 1; t < rec.step_size(); ++t) moves += rec.step(t).robot(0).action() == rec.step(t - 1).robot(0).action() ? 0 : 1;
  EXPECT_LT(moves + 1, rec.step_size());  // some decisions moved more than one cell
  auto img = render_episode(maps, e, rec, 8);
  EXPECT_TRUE(img.ok()) << img.status().message();
}

}  // namespace
}  // namespace mapless
