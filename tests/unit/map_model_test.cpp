#include "mapless/simulator/map_model.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "test_maps.hpp"

namespace mapless {
namespace {

int coverage_count(const MapModel& m, Cell c) {
  int n = 0;
  for (const auto& w : m.coverage(m.grid().index(c.x, c.y))) n += std::popcount(w.bits);
  return n;
}

TEST(RayTable, AxisBeamsWalkStraightCellsWithinRange) {
  RayTable rays(3.5);  // 17.5 cells
  const auto east = rays.offsets(0);
  ASSERT_EQ(east.size(), 17u);
  for (int s = 0; s < 17; ++s) {
    EXPECT_EQ(east[static_cast<size_t>(s)], (Cell{s + 1, 0}));
    EXPECT_NEAR(rays.distances_m(0)[static_cast<size_t>(s)], 0.2 * (s + 1), 1e-6);
  }
  const auto north = rays.offsets(90);
  ASSERT_EQ(north.size(), 17u);
  EXPECT_EQ(north[0], (Cell{0, 1}));
  EXPECT_EQ(rays.offsets(180)[0], (Cell{-1, 0}));
  EXPECT_EQ(rays.offsets(270)[0], (Cell{0, -1}));
}

TEST(RayTable, DiagonalBeamIsADiagonalAndEveryCellIsWithinRange) {
  RayTable rays(3.5);
  const auto d = rays.offsets(45);
  for (size_t s = 0; s < d.size(); ++s) EXPECT_EQ(d[s], (Cell{static_cast<int>(s) + 1, static_cast<int>(s) + 1}));
  for (int b = 0; b < kNumBeams; ++b) {
    for (float dist : rays.distances_m(b)) EXPECT_LE(dist, 3.5f + 1e-6f);
  }
}

TEST(RayTable, CrossingsListEveryBeamThroughAnOffset) {
  RayTable rays(3.5);
  const auto c = rays.crossings(1, 0);
  // The cell east of the robot is crossed at step 0 by the beams within about 26.6 degrees of +x.
  ASSERT_FALSE(c.empty());
  for (const auto& x : c) {
    EXPECT_EQ(x.step, 0);
    EXPECT_EQ(rays.offsets(x.beam)[0], (Cell{1, 0}));
    const int deg = x.beam > 180 ? 360 - x.beam : x.beam;
    EXPECT_LE(deg, 27);
  }
  EXPECT_TRUE(rays.crossings(100, 0).empty());
  EXPECT_THROW(RayTable(0.0), BuildError);
  EXPECT_THROW(RayTable(25.0), BuildError);
}

TEST(MapModel, StaticScanAgainstAKnownWall) {
  // Robot at x = 1 in a corridor 8 cells long: the east wall is at x = 9, 8 cells away.
  const auto m = test::model_of("##########\n#........#\n##########\n");
  const auto scan = m->static_scan(m->grid().index(1, 1));
  EXPECT_NEAR(scan[0], 8 * 0.2, 1e-6);    // east along the corridor
  EXPECT_NEAR(scan[180], 0.2, 1e-6);      // west wall adjacent
  EXPECT_NEAR(scan[90], 0.2, 1e-6);       // north wall adjacent
  EXPECT_NEAR(scan[270], 0.2, 1e-6);      // south wall adjacent
  EXPECT_NEAR(scan[45], std::hypot(1, 1) * 0.2, 1e-6);
}

TEST(MapModel, ScanReadsMaxRangeWhenNothingIsHit) {
  const auto m = test::model_of(test::open_room(40, 3), 1.0, 1.0);
  const auto scan = m->static_scan(m->grid().index(10, 2));
  EXPECT_FLOAT_EQ(scan[0], 1.0f);
  EXPECT_FLOAT_EQ(scan[180], 1.0f);
}

TEST(MapModel, CoverageMatchesHandCountedAreas) {
  const auto room = test::open_room(11, 11);
  // Radius 0: only the robot's own cell.
  EXPECT_EQ(coverage_count(*test::model_of(room, 3.5, 0.0), {6, 6}), 1);
  // Radius 0.2 m: the cell and its 4 neighbours (diagonals are 0.28 m away).
  EXPECT_EQ(coverage_count(*test::model_of(room, 3.5, 0.2), {6, 6}), 5);
  // Radius 0.3 m: the 3 x 3 block.
  EXPECT_EQ(coverage_count(*test::model_of(room, 3.5, 0.3), {6, 6}), 9);
  // Radius 0.4 m: 3 x 3 plus the 4 cells two steps along the axes.
  EXPECT_EQ(coverage_count(*test::model_of(room, 3.5, 0.4), {6, 6}), 13);
  // In a corner, walls cut the disc: radius 0.2 m sees the cell and 2 neighbours.
  EXPECT_EQ(coverage_count(*test::model_of(room, 3.5, 0.2), {1, 1}), 3);
}

TEST(MapModel, WallsHideCellsBehindThem) {
  // Two rooms joined by a door at the top; from the left room nothing of the right room but the
  // door column line of sight is visible.
  const auto m = test::model_of(
      "#######\n"
      "#.....#\n"
      "#..#..#\n"
      "#..#..#\n"
      "#######\n",
      3.5, 3.5);
  const auto cov = m->coverage(m->grid().index(1, 1));
  auto seen = [&](int x, int y) {
    const int w = y * m->words_per_row() + x / 64;
    for (const auto& mw : cov) {
      if (mw.word == w) return ((mw.bits >> (x % 64)) & 1u) != 0;
    }
    return false;
  };
  EXPECT_TRUE(seen(2, 1));
  EXPECT_FALSE(seen(4, 1));  // behind the wall at x = 3
  EXPECT_FALSE(seen(5, 1));
  EXPECT_FALSE(seen(3, 1));  // the wall itself is not a free cell
}

TEST(MapModel, ReachableAreaIsTheLargestComponent) {
  const auto m = test::model_of(
      "#######\n"
      "#...#.#\n"
      "#...###\n"
      "#######\n");
  EXPECT_EQ(m->num_reachable(), 6);
  EXPECT_FALSE(m->is_reachable(m->grid().index(5, 2)));
  EXPECT_TRUE(m->is_reachable(m->grid().index(1, 1)));
}

TEST(MapModel, SimpleRoomHasTheDocumented187Cells) {
  auto maps = load_map_models({test::source_path("simulator/maps/seed/simple_room.txt")}, 3.5, 0.8);
  ASSERT_TRUE(maps.ok()) << maps.status().message();
  EXPECT_EQ(maps.value()[0]->num_reachable(), 187);
}

TEST(MapModel, BadArgumentsThrowWithContext) {
  auto rays = std::make_shared<const RayTable>(1.0);
  EXPECT_THROW(MapModel(test::ascii_map("###\n#.#\n###\n"), rays, 2.0), BuildError);
  EXPECT_THROW(MapModel(test::ascii_map("###\n#.#\n###\n"), nullptr, 0.5), BuildError);
  auto bad = load_map_models({"/nonexistent.txt"}, 3.5, 2.0);
  EXPECT_FALSE(bad.ok());
}

TEST(MapModel, ManyMapsLoadOnEveryCoreInTheOrderOfTheirPaths) {
  // Given a list of maps with one listed twice, when loaded together (on several threads), then
  // the models come in the paths' order, the repeated one shares its first's model, and each is
  // the map loaded alone.
  std::vector<std::string> paths;
  for (int seed = 1; seed <= 12; ++seed) paths.push_back("generated:rooms_40x30_" + std::to_string(seed));
  paths.push_back(test::source_path("simulator/maps/seed/simple_room.txt"));
  paths.push_back(paths[3]);
  auto maps = load_map_models(paths, 3.5, 2.0);
  ASSERT_TRUE(maps.ok()) << maps.status().message();
  ASSERT_EQ(maps->size(), paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    auto alone = load_map_models({paths[i]}, 3.5, 2.0);
    ASSERT_TRUE(alone.ok());
    EXPECT_EQ((*maps)[i]->grid().source, (*alone)[0]->grid().source) << i;
    EXPECT_EQ((*maps)[i]->grid().occupied, (*alone)[0]->grid().occupied) << i;
    EXPECT_EQ((*maps)[i]->num_reachable(), (*alone)[0]->num_reachable()) << i;
  }
  EXPECT_EQ((*maps)[13].get(), (*maps)[3].get());
  EXPECT_EQ((*maps)[12]->num_reachable(), 187);
}

TEST(MapModel, OfManyMapsTheFirstBadOneInOrderIsReported) {
  // Given good maps with two bad paths among them, when loaded together, then the error names the
  // first bad path in the list, whichever thread met which first.
  std::vector<std::string> paths;
  for (int seed = 1; seed <= 8; ++seed) paths.push_back("generated:rooms_40x30_" + std::to_string(seed));
  paths.insert(paths.begin() + 5, "/nonexistent/second.txt");
  paths.insert(paths.begin() + 2, "/nonexistent/first.txt");
  for (int run = 0; run < 5; ++run) {
    auto bad = load_map_models(paths, 3.5, 2.0);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("/nonexistent/first.txt"), std::string::npos) << bad.status().message();
  }
}

}  // namespace
}  // namespace mapless
