// The map's scan and coverage cache: built lazily per tile within a memory budget, the same values
// from a tile, from the per-step fallback once the budget is spent, and with many threads asking.
#include <gtest/gtest.h>

#include <bit>
#include <thread>

#include "mapless/common/config.hpp"
#include "mapless/simulator/world.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

// A w x h building-like map: a border, a wall every 30 columns with a door, pillars.
std::string hall(int w, int h) {
  std::string text;
  for (int y = h - 1; y >= 0; --y) {
    std::string row(static_cast<size_t>(w), '.');
    for (int x = 0; x < w; ++x) {
      const bool border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
      const bool wall = x % 30 == 15 && (y % 40) > 4;
      const bool pillar = x % 7 == 3 && y % 9 == 4;
      if (border || wall || pillar) row[static_cast<size_t>(x)] = '#';
    }
    text += row + '\n';
  }
  return text;
}

std::shared_ptr<const MapModel> model(const std::string& text, std::size_t cache_bytes) {
  return std::make_shared<const MapModel>(test::ascii_map(text), std::make_shared<const RayTable>(3.5), 2.0,
                                          cache_bytes);
}

// The scan from a cell walked ray by ray, without any cache.
std::array<float, kNumBeams> walked_scan(const MapModel& m, Cell c) {
  std::array<float, kNumBeams> scan;
  scan.fill(3.5f);
  for (int b = 0; b < kNumBeams; ++b) {
    const auto offs = m.rays().offsets(b);
    for (size_t k = 0; k < offs.size(); ++k) {
      if (!m.grid().is_free(c.x + offs[k].x, c.y + offs[k].y)) {
        scan[static_cast<size_t>(b)] = m.rays().distances_m(b)[k];
        break;
      }
    }
  }
  return scan;
}

config::WorldConfig world_of(int robots) {
  config::WorldConfig w;
  w.set_num_robots(robots);
  w.set_max_episode_steps(600);
  w.set_success_rate(1.0);
  return w;
}

TEST(MapCache, SmallMapsAreCachedWholeWhenBuilt) {
  const auto m = model(hall(60, 40), MapModel::kDefaultCacheBytes);
  ASSERT_LE(m->num_reachable(), MapModel::kEagerCells);
  const CacheStats s = m->cache_stats();
  EXPECT_GT(s.tiles_cached, 0u);
  EXPECT_EQ(s.uncached_lookups, 0u);
  for (int c : m->reachable_cells()) (void)m->static_scan(c);
  EXPECT_EQ(m->cache_stats().tiles_cached, s.tiles_cached);  // nothing was left to build
}

TEST(MapCache, LargeMapsCacheOnlyTheTilesAskedFor) {
  // Given a map over the eager limit, when one cell is asked for, then one tile is built.
  const auto m = model(hall(240, 160), MapModel::kDefaultCacheBytes);
  ASSERT_GT(m->num_reachable(), MapModel::kEagerCells);
  EXPECT_EQ(m->cache_stats().tiles_cached, 0u);
  const int c = m->reachable_cells()[1234];
  EXPECT_EQ(m->static_scan(c), walked_scan(*m, {c % 240, c / 240}));
  EXPECT_EQ(m->cache_stats().tiles_cached, 1u);
  EXPECT_EQ(m->cache_stats().tiles_total, static_cast<size_t>(30 * 20));
}

TEST(MapCache, TileAndFallbackGiveTheSameScanAndCoverage) {
  // Given the same map with room for every tile and with room for none, every reachable cell's
  // scan and coverage are equal, and the scans equal rays walked without a cache.
  const std::string text = hall(240, 160);
  const auto cached = model(text, MapModel::kDefaultCacheBytes);
  const auto starved = model(text, 240 * 160 * 9 + 30 * 20 * 8 + 1024);  // the indexes and 1 KiB
  for (int c : cached->reachable_cells()) {
    const auto a = cached->static_scan(c);
    ASSERT_EQ(a, starved->static_scan(c)) << "cell " << c;
    if (c % 7 == 0) {
      ASSERT_EQ(a, walked_scan(*cached, {c % 240, c / 240})) << "cell " << c;
    }
    const auto ca = cached->coverage(c), cb = starved->coverage(c);
    ASSERT_EQ(ca.size(), cb.size()) << "cell " << c;
    for (size_t k = 0; k < ca.size(); ++k) {
      ASSERT_EQ(ca[k].word, cb[k].word);
      ASSERT_EQ(ca[k].bits, cb[k].bits);
      if (k > 0) {
        ASSERT_LT(ca[k - 1].word, ca[k].word);  // ascending words
      }
    }
  }
  const CacheStats s = starved->cache_stats();
  EXPECT_EQ(s.tiles_cached, 0u);
  EXPECT_EQ(s.uncached_lookups, 2 * static_cast<size_t>(starved->num_reachable()));
  EXPECT_LE(s.cached_bytes, s.budget_bytes - s.index_bytes);
  EXPECT_GT(cached->cache_stats().cached_bytes, 0u);
}

TEST(MapCache, ASpentBudgetChangesNoEpisode) {
  // Given two worlds on the same map, one with a budget of a few tiles, when both run the same
  // seeded random walk, then every step is the same, and the small cache stayed within budget.
  const std::string text = hall(240, 160);
  const std::size_t budget = 240 * 160 * 9 + 30 * 20 * 8 + (std::size_t{600} << 10);
  const auto big = model(text, MapModel::kDefaultCacheBytes), small = model(text, budget);
  World a({big}, world_of(3), {}), b({small}, world_of(3), {});
  Rng rng(5);
  for (int episode = 0; episode < 4; ++episode) {
    const std::uint64_t seed = rng.next_u64();
    a.reset(seed);
    b.reset(seed);
    while (!a.last().done) {
      std::vector<Action> acts(3);
      for (auto& act : acts) act = static_cast<Action>(rng.uniform_int(kNumActions));
      ASSERT_TRUE(a.step(acts).is_ok());
      ASSERT_TRUE(b.step(acts).is_ok());
      for (int r = 0; r < 3; ++r) {
        ASSERT_EQ(a.last().robots[static_cast<size_t>(r)].scan, b.last().robots[static_cast<size_t>(r)].scan);
        ASSERT_EQ(a.last().robots[static_cast<size_t>(r)].new_cells, b.last().robots[static_cast<size_t>(r)].new_cells);
      }
      ASSERT_EQ(a.last().team_exploration_rate, b.last().team_exploration_rate);
      ASSERT_EQ(a.last().done, b.last().done);
    }
  }
  const CacheStats s = small->cache_stats();
  EXPECT_GT(s.uncached_lookups, 0u);
  EXPECT_GT(s.tiles_cached, 0u);
  EXPECT_LE(s.cached_bytes + s.index_bytes, s.budget_bytes);
}

TEST(MapCache, WorldsOnManyThreadsShareOneLazyMap) {
  // Given one lazily cached map, when four worlds step on four threads at once, then each world's
  // episode equals the same world stepped alone on a map of its own.
  const std::string text = hall(240, 160);
  auto run = [](std::shared_ptr<const MapModel> m, std::uint64_t seed) {
    World w({std::move(m)}, world_of(2), {});
    Rng rng(seed);
    std::uint64_t digest = 0;
    for (int episode = 0; episode < 3; ++episode) {
      w.reset(rng.next_u64());
      while (!w.last().done) {
        std::vector<Action> acts(2);
        for (auto& act : acts) act = static_cast<Action>(rng.uniform_int(kNumActions));
        if (!w.step(acts).is_ok()) return std::uint64_t{0};
        for (const auto& r : w.last().robots)
          digest = digest * 1000003u + static_cast<std::uint64_t>(r.cell.x * 977 + r.cell.y + r.new_cells);
        digest ^= static_cast<std::uint64_t>(w.explored_cells());
      }
    }
    return digest;
  };
  const auto shared = model(text, MapModel::kDefaultCacheBytes);
  std::vector<std::uint64_t> together(4), alone(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back([&, t] { together[static_cast<size_t>(t)] = run(shared, 100 + t); });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) alone[static_cast<size_t>(t)] = run(model(text, MapModel::kDefaultCacheBytes), 100 + t);
  EXPECT_EQ(together, alone);
  EXPECT_NE(together[0], 0u);
}

TEST(MapCache, AMapTooLargeForTheBudgetIsRefusedByName) {
  // 2000 x 2000 cells need about 36 MiB of indexes; 16 MiB cannot hold them.
  GridMap g;
  g.width = g.height = 2000;
  g.occupied.assign(static_cast<size_t>(g.width) * g.height, 0);
  g.source = "big_hall.txt";
  try {
    MapModel m(std::move(g), std::make_shared<const RayTable>(3.5), 2.0, std::size_t{16} << 20);
    FAIL() << "a 2000 x 2000 map was built within 16 MiB";
  } catch (const BuildError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("big_hall.txt"), std::string::npos) << what;
    EXPECT_NE(what.find("2000 x 2000"), std::string::npos) << what;
    EXPECT_NE(what.find("world.cache_mb = 16"), std::string::npos) << what;
  }
  // Through the loader: a file's name and the budget of the experiment.
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/wide.txt", test::open_room(1500, 1500));
  auto loaded = load_map_models({dir + "/wide.txt"}, 3.5, 2.0, 0, 16);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("wide.txt"), std::string::npos) << loaded.status().message();
  EXPECT_NE(loaded.status().message().find("1502 x 1502"), std::string::npos) << loaded.status().message();
}

TEST(MapCache, BudgetOutsideItsRangeIsRefusedInTheExperiment) {
  auto e = test::default_experiment();
  e.mutable_world()->set_cache_mb(8);
  const Status s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("world.cache_mb"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("[16, 65536]"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace mapless
