// Generated buildings: deterministic for a seed, walled, connected, of the asked size and kind.
#include "mapless/simulator/building.hpp"

#include <gtest/gtest.h>

#include "mapless/simulator/map_model.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

int free_cells(const GridMap& g) {
  int n = 0;
  for (auto c : g.occupied) n += c == 0;
  return n;
}

BuildingSpec spec_of(BuildingKind kind, int w, int h) {
  BuildingSpec s;
  s.kind = kind;
  s.width = w;
  s.height = h;
  return s;
}

TEST(Building, TheSameSeedGivesTheSameBuildingAndAnotherSeedAnother) {
  for (auto kind : {BuildingKind::kRooms, BuildingKind::kCorridors, BuildingKind::kHall}) {
    const auto spec = spec_of(kind, 60, 40);
    const auto a = generate_building(spec, 7), b = generate_building(spec, 7), c = generate_building(spec, 8);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(a->occupied, b->occupied) << to_string(kind);
    EXPECT_NE(a->occupied, c->occupied) << to_string(kind);
  }
}

TEST(Building, EveryFreeCellIsReachableAndTheBorderIsWall) {
  // Given 30 buildings of each kind and sizes from the smallest to 120 x 80, then each is walled
  // all round, and its reachable area (what robots live in) is every free cell.
  const auto rays = std::make_shared<const RayTable>(3.5);
  for (auto kind : {BuildingKind::kRooms, BuildingKind::kCorridors, BuildingKind::kHall}) {
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const int w = 20 + static_cast<int>(seed * 3 % 101), h = 15 + static_cast<int>(seed * 7 % 66);
      auto g = generate_building(spec_of(kind, w, h), seed);
      ASSERT_TRUE(g.ok()) << g.status().message();
      ASSERT_EQ(g->width, w);
      ASSERT_EQ(g->height, h);
      for (int x = 0; x < w; ++x) ASSERT_TRUE(!g->is_free(x, 0) && !g->is_free(x, h - 1));
      for (int y = 0; y < h; ++y) ASSERT_TRUE(!g->is_free(0, y) && !g->is_free(w - 1, y));
      const int free = free_cells(*g);
      ASSERT_GT(free, (w - 2) * (h - 2) / 2) << to_string(kind) << " " << w << "x" << h << " seed " << seed;
      const MapModel model(*g, rays, 2.0);
      ASSERT_EQ(model.num_reachable(), free) << to_string(kind) << " " << w << "x" << h << " seed " << seed;
    }
  }
}

TEST(Building, KindsDifferAsNamed) {
  // Rooms and corridors are split by walls; a hall without clutter is one open room.
  auto hall = spec_of(BuildingKind::kHall, 100, 60);
  hall.clutter = 0.0;
  const auto h = generate_building(hall, 3);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(free_cells(*h), 98 * 58);
  const auto rooms = generate_building(spec_of(BuildingKind::kRooms, 100, 60), 3);
  const auto corridors = generate_building(spec_of(BuildingKind::kCorridors, 100, 60), 3);
  ASSERT_TRUE(rooms.ok() && corridors.ok());
  // Walls inside: each split costs a line of cells.
  EXPECT_LT(free_cells(*rooms), 98 * 58 * 95 / 100);
  EXPECT_LT(free_cells(*corridors), free_cells(*rooms));  // more, narrower rooms: more walls
}

TEST(Building, ClutterCoversAboutTheAskedShare) {
  auto s = spec_of(BuildingKind::kHall, 100, 60);
  s.clutter = 0.1;
  const auto g = generate_building(s, 5);
  ASSERT_TRUE(g.ok());
  const double covered = 1.0 - static_cast<double>(free_cells(*g)) / (98 * 58);
  EXPECT_GT(covered, 0.08);
  EXPECT_LT(covered, 0.2);
}

TEST(Building, AsciiRoundTripKeepsEveryCell) {
  const auto g = generate_building(spec_of(BuildingKind::kRooms, 45, 33), 11);
  ASSERT_TRUE(g.ok());
  const auto back = parse_ascii_map(to_ascii(*g), "round trip");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->occupied, g->occupied);
}

TEST(Building, OutOfRangeSpecsAreRefusedByField) {
  auto s = spec_of(BuildingKind::kRooms, 19, 30);
  EXPECT_NE(generate_building(s, 1).status().message().find("width 19"), std::string::npos);
  s = spec_of(BuildingKind::kRooms, 40, 14);
  EXPECT_NE(generate_building(s, 1).status().message().find("height 14"), std::string::npos);
  s = spec_of(BuildingKind::kRooms, 40, 30);
  s.min_door_cells = 5;
  s.max_door_cells = 3;
  EXPECT_NE(generate_building(s, 1).status().message().find("door widths 5 to 3"), std::string::npos);
  s = spec_of(BuildingKind::kRooms, 40, 30);
  s.clutter = 0.5;
  EXPECT_NE(generate_building(s, 1).status().message().find("clutter"), std::string::npos);
  EXPECT_FALSE(building_kind("castle").ok());
  EXPECT_NE(building_kind("castle").status().message().find("rooms, corridors or hall"), std::string::npos);
  EXPECT_EQ(*building_kind("corridors"), BuildingKind::kCorridors);
}

TEST(Building, AGeneratedNameStandsForTheBuildingOfItsSpecAndSeed) {
  const auto named = generate_named_building("generated:corridors_64x40_12");
  ASSERT_TRUE(named.ok()) << named.status().message();
  const auto direct = generate_building(spec_of(BuildingKind::kCorridors, 64, 40), 12);
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(named->occupied, direct->occupied);
  EXPECT_EQ(named->source, "generated:corridors_64x40_12");
  // load_map takes the name where it takes a file path.
  const auto loaded = load_map("generated:corridors_64x40_12");
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_EQ(loaded->occupied, direct->occupied);
}

TEST(Building, ABadGeneratedNameSaysWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {"generated:castle_40x30_1", "castle"},        {"generated:rooms_40x30", "missing '_'"},
      {"generated:rooms_40by30_1", "not WxH"},       {"generated:rooms_40x30_-1", "not a whole number"},
      {"generated:rooms_10x30_1", "width 10 cells"}, {"generated:rooms_40x30_1x", "not a whole number"},
  };
  for (const auto& [name, why] : cases) {
    const auto r = generate_named_building(name);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_NE(r.status().message().find(name), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(why), std::string::npos) << r.status().message();
  }
}

}  // namespace
}  // namespace mapless
