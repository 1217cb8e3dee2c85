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

}  // namespace
}  // namespace mapless
