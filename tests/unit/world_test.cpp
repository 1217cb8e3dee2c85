#include "mapless/simulator/world.hpp"

#include <gtest/gtest.h>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/zones.hpp"

#include <cmath>

#include "test_maps.hpp"

namespace mapless {
namespace {

constexpr Action kE = Action::kPlusX, kW = Action::kMinusX, kN = Action::kPlusY, kS = Action::kMinusY;

config::WorldConfig world_config(int robots, double radius = 2.0) {
  config::WorldConfig w;
  w.set_num_robots(robots);
  w.set_exploration_radius_m(radius);
  w.set_success_rate(1.0);
  return w;
}

struct Fixture {
  std::shared_ptr<const MapModel> map;
  World world;
  Fixture(const std::string& text, int robots, double radius = 2.0, config::WorldConfig w = {}, config::RewardConfig r = {})
      : map(test::model_of(text, 3.5, radius)),
        world({map}, w.has_num_robots() ? w : world_config(robots, radius), r) {}
};

TEST(World, GivenAFreeCellWhenMovingThenTheRobotMovesOneCellAndPathGrows) {
  Fixture f(test::open_room(5, 5), 1, 0.0);
  const Cell start{3, 3};
  ASSERT_TRUE(f.world.reset(1, 0, std::span(&start, 1)).is_ok());
  for (auto [a, dx, dy] : {std::tuple{kE, 1, 0}, {kN, 0, 1}, {kW, -1, 0}, {kS, 0, -1}}) {
    const Cell before = f.world.cell(0);
    ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    EXPECT_EQ(f.world.cell(0), (Cell{before.x + dx, before.y + dy}));
    EXPECT_FALSE(f.world.last().robots[0].collided);
  }
  EXPECT_NEAR(f.world.last().robots[0].path_length_m, 0.8, 1e-9);
}

TEST(World, PosesAreInTheFrameOfRobotZerosStart) {
  Fixture f(test::open_room(6, 6), 2);
  const Cell starts[] = {{2, 2}, {5, 4}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  EXPECT_DOUBLE_EQ(f.world.last().robots[0].pose.x_m, 0.0);
  EXPECT_DOUBLE_EQ(f.world.last().robots[0].pose.y_m, 0.0);
  EXPECT_NEAR(f.world.last().robots[1].pose.x_m, 0.6, 1e-12);
  EXPECT_NEAR(f.world.last().robots[1].pose.y_m, 0.4, 1e-12);
  const Action a[] = {kE, kS};
  ASSERT_TRUE(f.world.step(a).is_ok());
  EXPECT_NEAR(f.world.last().robots[0].pose.x_m, 0.2, 1e-12);
  EXPECT_NEAR(f.world.last().robots[1].pose.y_m, 0.2, 1e-12);
}

TEST(World, GivenAWallWhenMovingIntoItThenCollisionAndTheRobotStays) {
  Fixture f(test::open_room(3, 3), 1);
  const Cell start{1, 1};
  ASSERT_TRUE(f.world.reset(1, 0, std::span(&start, 1)).is_ok());
  const Action a = kW;
  ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
  EXPECT_TRUE(f.world.last().robots[0].collided);
  EXPECT_FALSE(f.world.last().robots[0].hit_robot);
  EXPECT_EQ(f.world.cell(0), start);
  EXPECT_DOUBLE_EQ(f.world.last().robots[0].path_length_m, 0.0);
  EXPECT_TRUE(f.world.last().done);
  EXPECT_FALSE(f.world.last().truncated);
}

TEST(World, MovingIntoAnotherRobotsCellIsACollisionEvenIfItMovesAway) {
  Fixture f(test::open_room(6, 1), 2);
  const Cell starts[] = {{1, 1}, {2, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  const Action a[] = {kE, kE};
  ASSERT_TRUE(f.world.step(a).is_ok());
  EXPECT_TRUE(f.world.last().robots[0].collided);
  EXPECT_TRUE(f.world.last().robots[0].hit_robot);
  EXPECT_FALSE(f.world.last().robots[1].collided);
  EXPECT_FALSE(f.world.last().robots[1].hit_robot);
  EXPECT_EQ(f.world.cell(0), (Cell{1, 1}));
  EXPECT_EQ(f.world.cell(1), (Cell{3, 1}));
}

TEST(World, GivenATeammatesOldCellWhenEnteredWithoutExploringThenTheTeammateRewardAndTheDistanceCost) {
  config::RewardConfig r;
  // Listing 7.1: robot 0 is not paid for robot 1's new cells.
  r.mutable_cooperative_individual()->set_teammate_position(-3.0);
  r.mutable_cooperative_individual()->set_distance_per_m(-2.0);
  // A corridor; each robot explores 2 cells either side of it.
  Fixture f(test::open_room(30, 1), 2, 0.5, {}, r);
  const Cell starts[] = {{1, 1}, {3, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  const Action a[] = {kE, kE};
  ASSERT_TRUE(f.world.step(a).is_ok());
  // Robot 0 enters (2, 1): no teammate has been there and it sees nothing new.
  EXPECT_EQ(f.world.last().robots[0].new_cells, 0);
  EXPECT_DOUBLE_EQ(f.world.last().robots[0].reward, -1.0 - 0.4);
  EXPECT_GT(f.world.last().robots[1].reward, 0.0);
  ASSERT_TRUE(f.world.step(a).is_ok());
  // Robot 0 enters (3, 1), robot 1's start.
  EXPECT_EQ(f.world.last().robots[0].new_cells, 0);
  EXPECT_DOUBLE_EQ(f.world.last().robots[0].reward, -3.0 - 0.4);
  EXPECT_FALSE(f.world.last().done);
}

TEST(World, SwappingCellsIsACollisionForBoth) {
  Fixture f(test::open_room(6, 1), 2);
  const Cell starts[] = {{2, 1}, {3, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  const Action a[] = {kE, kW};
  ASSERT_TRUE(f.world.step(a).is_ok());
  EXPECT_TRUE(f.world.last().robots[0].collided);
  EXPECT_TRUE(f.world.last().robots[1].collided);
  EXPECT_EQ(f.world.cell(0), starts[0]);
  EXPECT_EQ(f.world.cell(1), starts[1]);
}

TEST(World, TwoRobotsAimingAtTheSameCellBothCollide) {
  Fixture f(test::open_room(6, 1), 2);
  const Cell starts[] = {{2, 1}, {4, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  const Action a[] = {kE, kW};
  ASSERT_TRUE(f.world.step(a).is_ok());
  EXPECT_TRUE(f.world.last().robots[0].collided);
  EXPECT_TRUE(f.world.last().robots[1].collided);
  EXPECT_TRUE(f.world.last().robots[0].hit_robot);
  EXPECT_TRUE(f.world.last().robots[1].hit_robot);
}

TEST(World, OtherRobotsStopBeams) {
  Fixture f(test::open_room(10, 1), 2);
  const Cell starts[] = {{1, 1}, {4, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  EXPECT_NEAR(f.world.last().robots[0].scan[0], 0.6, 1e-6);    // robot 1 three cells east
  EXPECT_NEAR(f.world.last().robots[1].scan[180], 0.6, 1e-6);  // robot 0 three cells west
  EXPECT_NEAR(f.world.last().robots[1].scan[0], 1.4, 1e-6);    // east wall at x = 11
}

TEST(World, CoverageCountsHandCountedCellsAndRateUsesReachableCells) {
  // 5 x 5 room, radius 0.2 m: the start sees itself and 4 neighbours.
  Fixture f(test::open_room(5, 5), 1, 0.2);
  const Cell start{3, 3};
  ASSERT_TRUE(f.world.reset(1, 0, std::span(&start, 1)).is_ok());
  EXPECT_EQ(f.world.explored_cells(), 5);
  EXPECT_NEAR(f.world.last().team_exploration_rate, 5.0 / 25.0, 1e-12);
  const Action a = kE;
  ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
  // From (4, 3): new are (5, 3), (4, 4), (4, 2).
  EXPECT_EQ(f.world.last().robots[0].new_cells, 3);
  EXPECT_EQ(f.world.last().team_new_cells, 3);
  EXPECT_EQ(f.world.explored_cells(), 8);
  EXPECT_TRUE(f.world.is_explored({5, 3}));
  EXPECT_FALSE(f.world.is_explored({1, 1}));
}

TEST(World, NearbyRobotsBlockCoverageButBothCountTheirOwnNewCells) {
  // Corridor 1 cell high: robot 1 stands between robot 0 and the cells behind it.
  Fixture f(test::open_room(10, 1), 2, 1.0);
  const Cell starts[] = {{1, 1}, {3, 1}};
  ASSERT_TRUE(f.world.reset(1, 0, starts).is_ok());
  // Robot 0 sees x = 1, 2 (x = 3 is robot 1); robot 1 sees x = 3..8 but not x = 2? It sees 2 and 1 is robot 0.
  EXPECT_EQ(f.world.last().robots[0].new_cells, 2);
  EXPECT_EQ(f.world.last().robots[1].new_cells, 1 + 1 + 5);  // itself, x = 2, x = 4..8
  EXPECT_EQ(f.world.explored_cells(), 8);                   // x = 1..8; both saw x = 2
  EXPECT_EQ(f.world.last().team_new_cells, 8);
}

TEST(World, RayWalkingNearARobotAgreesWithTheCachedCoverage) {
  // Robot 1 is within robot 0's radius but behind a wall, so it hides nothing from robot 0:
  // the ray walk (used when a robot is near) must give exactly the cached masks' coverage.
  const std::string text =
      "############\n"
      "#....#.....#\n"
      "#....#.....#\n"
      "#....#.....#\n"
      "#..........#\n"
      "############\n";
  Fixture one(text, 1, 1.0);
  Fixture two(text, 2, 1.0);
  const Cell s1{2, 3};
  const Cell s2[] = {{2, 3}, {7, 3}};
  ASSERT_TRUE(one.world.reset(1, 0, std::span(&s1, 1)).is_ok());
  ASSERT_TRUE(two.world.reset(1, 0, s2).is_ok());
  EXPECT_EQ(one.world.last().robots[0].new_cells, two.world.last().robots[0].new_cells);
  EXPECT_GT(one.world.last().robots[0].new_cells, 10);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 5; ++x) EXPECT_EQ(one.world.is_explored({x, y}), two.world.is_explored({x, y})) << x << "," << y;
  }
}

TEST(World, EpisodeEndsOnSuccessStepLimitAndPathBudget) {
  {
    auto w = world_config(1, 3.5);
    w.set_success_rate(0.5);
    Fixture f(test::open_room(3, 3), 1, 3.5, w);
    const Cell s{2, 2};
    ASSERT_TRUE(f.world.reset(1, 0, std::span(&s, 1)).is_ok());
    const Action a = kE;
    ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    EXPECT_TRUE(f.world.last().done);
    EXPECT_TRUE(f.world.last().success);
    EXPECT_FALSE(f.world.last().truncated);
    EXPECT_FALSE(f.world.step(std::span(&a, 1)).is_ok());  // over: must reset
  }
  {
    auto w = world_config(1, 0.0);
    w.set_max_episode_steps(3);
    Fixture f(test::open_room(9, 1), 1, 0.0, w);
    const Cell s{1, 1};
    ASSERT_TRUE(f.world.reset(1, 0, std::span(&s, 1)).is_ok());
    const Action a = kE;
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
      EXPECT_FALSE(f.world.last().done);
    }
    ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    EXPECT_TRUE(f.world.last().done);
    EXPECT_TRUE(f.world.last().truncated);
  }
  {
    auto w = world_config(1, 0.0);
    w.set_max_path_m(0.4);
    Fixture f(test::open_room(9, 1), 1, 0.0, w);
    const Cell s{1, 1};
    ASSERT_TRUE(f.world.reset(1, 0, std::span(&s, 1)).is_ok());
    const Action a = kE;
    ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    EXPECT_FALSE(f.world.last().done);
    ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    EXPECT_TRUE(f.world.last().done);
    EXPECT_TRUE(f.world.last().truncated);
  }
}

TEST(World, BadCallsReturnErrorsAndChangeNothing) {
  Fixture f(test::open_room(4, 4), 2);
  const Cell wall[] = {{0, 0}, {2, 2}};
  EXPECT_FALSE(f.world.reset(1, 0, wall).is_ok());
  const Cell same[] = {{2, 2}, {2, 2}};
  EXPECT_FALSE(f.world.reset(1, 0, same).is_ok());
  const Cell one[] = {{2, 2}};
  EXPECT_FALSE(f.world.reset(1, 0, one).is_ok());
  EXPECT_FALSE(f.world.reset(1, 3, same).is_ok());
  f.world.reset(5);
  const Action single = kE;
  EXPECT_FALSE(f.world.step(std::span(&single, 1)).is_ok());
  const Action bad[] = {static_cast<Action>(7), kE};
  const auto s = f.world.step(bad);
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("action 7 of robot 0"), std::string::npos) << s.message();
  EXPECT_EQ(f.world.last().step, 0);
}

TEST(World, TooManyRobotsForTheMapThrows) {
  const auto m = test::model_of("####\n#..#\n####\n");
  EXPECT_THROW(World({m}, world_config(3), {}), BuildError);
}

TEST(World, RandomResetDrawsDistinctReachableStartsAndRepeatsForASeed) {
  Fixture f(test::open_room(4, 4), 4);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    f.world.reset(seed);
    std::vector<Cell> starts;
    for (int r = 0; r < 4; ++r) {
      const Cell c = f.world.start_cell(r);
      EXPECT_TRUE(f.map->is_reachable(f.map->grid().index(c.x, c.y)));
      for (const Cell& o : starts) EXPECT_FALSE(o == c);
      starts.push_back(c);
    }
    f.world.reset(seed);
    for (int r = 0; r < 4; ++r) EXPECT_EQ(f.world.start_cell(r), starts[static_cast<size_t>(r)]);
  }
}

TEST(World, NoiseAndDropoutAreSeededAndBounded) {
  auto w = world_config(1);
  w.set_range_noise_std_m(0.05);
  w.set_beam_dropout(0.2);
  Fixture a(test::open_room(8, 8), 1, 2.0, w);
  Fixture b(test::open_room(8, 8), 1, 2.0, w);
  a.world.reset(9);
  b.world.reset(9);
  const auto clean = a.map->static_scan(a.map->grid().index(a.world.cell(0).x, a.world.cell(0).y));
  int dropped = 0, changed = 0;
  for (int i = 0; i < kNumBeams; ++i) {
    const float v = a.world.last().robots[0].scan[static_cast<size_t>(i)];
    EXPECT_EQ(v, b.world.last().robots[0].scan[static_cast<size_t>(i)]);
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 3.5f);
    dropped += v == 3.5f && clean[static_cast<size_t>(i)] < 3.5f;
    changed += v != clean[static_cast<size_t>(i)];
  }
  EXPECT_GT(dropped, 20);
  EXPECT_GT(changed, 300);
}

TEST(World, PoseDriftGrowsWithTheSquareRootOfDistanceAndOnlyWhenMoving) {
  // Given a robot going east and west in an open room with 5 cm of drift after each metre
  auto w = world_config(1, 0.0);  // radius 0 and success at 100 %: the episode never ends early
  w.set_success_rate(1.0);
  w.set_pose_drift_std_m(0.05);
  w.set_max_episode_steps(1000);
  Fixture f(test::open_room(12, 6), 1, 0.0, w);
  const Cell start{2, 3};
  double sum_sq = 0.0;
  const int episodes = 400, moves = 50;  // 10 m each
  for (int e = 0; e < episodes; ++e) {
    ASSERT_TRUE(f.world.reset(static_cast<std::uint64_t>(e), 0, std::span(&start, 1)).is_ok());
    EXPECT_EQ(f.world.last().robots[0].pose.x_m, 0.0);  // no drift before the first move
    for (int t = 0; t < moves; ++t) {
      const Action a = (t / 5) % 2 == 0 ? kE : kW;
      ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
    }
    // Staying does not drift.
    const Pose before = f.world.last().robots[0].pose;
    const Action stay = Action::kStay;
    ASSERT_TRUE(f.world.step(std::span(&stay, 1)).is_ok());
    EXPECT_EQ(f.world.last().robots[0].pose.x_m, before.x_m);
    EXPECT_EQ(f.world.last().robots[0].pose.y_m, before.y_m);
    // The true cell is where the moves took it; the pose is off by the drift.
    const Cell c = f.world.cell(0);
    const double ex = f.world.last().robots[0].pose.x_m - (c.x - start.x) * kCellSizeM;
    const double ey = f.world.last().robots[0].pose.y_m - (c.y - start.y) * kCellSizeM;
    sum_sq += ex * ex + ey * ey;
  }
  // then each axis's error after 10 m has standard deviation 0.05 * sqrt(10) = 0.158 m
  const double std_per_axis = std::sqrt(sum_sq / (2.0 * episodes));
  EXPECT_NEAR(std_per_axis, 0.05 * std::sqrt(10.0), 0.05 * std::sqrt(10.0) * 0.1);
  // and the same seed drifts the same way.
  Fixture g(test::open_room(12, 6), 1, 0.0, w);
  ASSERT_TRUE(f.world.reset(3, 0, std::span(&start, 1)).is_ok());
  ASSERT_TRUE(g.world.reset(3, 0, std::span(&start, 1)).is_ok());
  const Action a = kE;
  ASSERT_TRUE(f.world.step(std::span(&a, 1)).is_ok());
  ASSERT_TRUE(g.world.step(std::span(&a, 1)).is_ok());
  EXPECT_EQ(f.world.last().robots[0].pose.x_m, g.world.last().robots[0].pose.x_m);
  EXPECT_NE(f.world.last().robots[0].pose.x_m, 0.2);
}

// The cells robot i sees, by walking every ray from its cell up to a wall or another robot
// within the exploration radius: the definition the world's cached computation must match.
std::vector<int> seen_by_walking(const World& w, int i) {
  const MapModel& m = w.map();
  const GridMap& g = m.grid();
  std::vector<char> robot(static_cast<size_t>(g.num_cells()), 0), seen(static_cast<size_t>(g.num_cells()), 0);
  for (int j = 0; j < w.num_robots(); ++j) robot[static_cast<size_t>(g.index(w.cell(j).x, w.cell(j).y))] = j != i;
  const Cell c = w.cell(i);
  std::vector<int> out;
  auto see = [&](int x, int y) {
    const int idx = g.index(x, y);
    if (!m.is_reachable(idx) || seen[static_cast<size_t>(idx)]) return;
    seen[static_cast<size_t>(idx)] = 1;
    out.push_back(idx);
  };
  see(c.x, c.y);
  for (int b = 0; b < kNumBeams; ++b) {
    const auto offs = m.rays().offsets(b);
    const auto dist = m.rays().distances_m(b);
    for (size_t k = 0; k < offs.size() && dist[k] <= static_cast<float>(m.exploration_radius_m()); ++k) {
      const int x = c.x + offs[k].x, y = c.y + offs[k].y;
      if (!g.is_free(x, y) || robot[static_cast<size_t>(g.index(x, y))]) break;
      see(x, y);
    }
  }
  return out;
}

TEST(World, CoverageWithRobotsCloseByEqualsWalkingEveryRay) {
  // Given 8 robots moving at random (often near each other), on a map with walls and in a room
  for (const char* map : {"reference", "room"}) {
    SCOPED_TRACE(map);
    const bool reference = std::string(map) == "reference";
    const double radius = reference ? 2.0 : 1.0;  // the room is large enough not to be seen at once
    auto models = reference ? load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, radius).value()
                            : std::vector<std::shared_ptr<const MapModel>>{test::model_of(test::open_room(30, 20), 3.5, radius)};
    auto wc = world_config(8, radius);
    wc.set_success_rate(1.0);
    wc.set_max_episode_steps(400);
    World w(models, wc, {});
    Rng pick(11);
    int compared = 0;
    for (std::uint64_t episode = 0; episode < 20; ++episode) {
      w.reset(episode);
      std::vector<std::uint64_t> before(w.explored_bitmap().begin(), w.explored_bitmap().end());
      for (int t = 0; t < 400 && !w.last().done; ++t) {
        // One robot moves per step, by the random walk (no move into what its laser shows), so
        // episodes run long and robots crowd each other.
        Action act[8];
        for (auto& a : act) a = Action::kStay;
        const ZoneEncoder enc(config::ZoneConfig{});
        act[t % 8] = random_walk_action(enc.encode(w.last().robots[static_cast<size_t>(t % 8)].scan), pick);
        before.assign(w.explored_bitmap().begin(), w.explored_bitmap().end());
        ASSERT_TRUE(w.step(act).is_ok());
        // when it steps, then each robot's new cells and the team's coverage are those of the walk
        const MapModel& m = w.map();
        std::vector<std::uint64_t> expected = before;
        for (int i = 0; i < 8; ++i) {
          int fresh = 0;
          for (const int idx : seen_by_walking(w, i)) {
            const int x = idx % m.grid().width, y = idx / m.grid().width;
            const auto word = static_cast<size_t>(y * m.words_per_row() + x / 64);
            const std::uint64_t bit = std::uint64_t{1} << (x % 64);
            fresh += (before[word] & bit) == 0;
            expected[word] |= bit;
          }
          ASSERT_EQ(w.last().robots[static_cast<size_t>(i)].new_cells, fresh) << "episode " << episode << " step " << t << " robot " << i;
        }
        ASSERT_TRUE(std::equal(expected.begin(), expected.end(), w.explored_bitmap().begin())) << "episode " << episode << " step " << t;
        ++compared;
      }
    }
    EXPECT_GT(compared, 1000);
    // and so with robots packed around robot 0 (adjacent ones hide the most, and some cells
    // behind them are still seen past their corners), right after a reset.
    const MapModel& m = *models[0];
    int placed = 0;
    for (int trial = 0; trial < 3000 && placed < 500; ++trial) {
      std::vector<Cell> starts;
      const int c0 = m.reachable_cells()[pick.uniform_int(static_cast<std::uint32_t>(m.num_reachable()))];
      starts.push_back({c0 % m.grid().width, c0 / m.grid().width});
      for (int tries = 0; tries < 200 && starts.size() < 8; ++tries) {
        const Cell c{starts[0].x + static_cast<int>(pick.uniform_int(7)) - 3, starts[0].y + static_cast<int>(pick.uniform_int(7)) - 3};
        if (!m.grid().in_bounds(c.x, c.y) || !m.is_reachable(m.grid().index(c.x, c.y))) continue;
        if (std::find(starts.begin(), starts.end(), c) != starts.end()) continue;
        starts.push_back(c);
      }
      if (starts.size() < 8) continue;
      ASSERT_TRUE(w.reset(static_cast<std::uint64_t>(trial), 0, starts).is_ok());
      std::vector<std::uint64_t> expected(w.explored_bitmap().size(), 0);
      for (int i = 0; i < 8; ++i) {
        for (const int idx : seen_by_walking(w, i)) {
          const int x = idx % m.grid().width, y = idx / m.grid().width;
          expected[static_cast<size_t>(y * m.words_per_row() + x / 64)] |= std::uint64_t{1} << (x % 64);
        }
      }
      ASSERT_TRUE(std::equal(expected.begin(), expected.end(), w.explored_bitmap().begin())) << "placement " << trial;
      ++placed;
    }
    EXPECT_EQ(placed, 500);
  }
}

TEST(World, SameSeedSameEpisodeStepForStep) {
  const auto m = test::model_of(test::open_room(12, 9), 3.5, 1.0);
  auto w = world_config(2, 1.0);
  w.set_max_episode_steps(200);
  w.set_range_noise_std_m(0.01);
  World a({m}, w, {}), b({m}, w, {});
  a.reset(77);
  b.reset(77);
  Rng pick(5);
  for (int t = 0; t < 200 && !a.last().done; ++t) {
    const Action act[] = {static_cast<Action>(pick.uniform_int(4)), static_cast<Action>(pick.uniform_int(4))};
    ASSERT_TRUE(a.step(act).is_ok());
    ASSERT_TRUE(b.step(act).is_ok());
    for (int r = 0; r < 2; ++r) {
      EXPECT_EQ(a.cell(r), b.cell(r));
      EXPECT_EQ(a.last().robots[static_cast<size_t>(r)].scan, b.last().robots[static_cast<size_t>(r)].scan);
      EXPECT_EQ(a.last().robots[static_cast<size_t>(r)].reward, b.last().robots[static_cast<size_t>(r)].reward);
    }
    EXPECT_EQ(a.last().done, b.last().done);
  }
}

}  // namespace
}  // namespace mapless

namespace mapless {
namespace {

TEST(World, AStayingRobotDoesNotMoveOrCollideButBlocksOthers) {
  auto w = world_config(2, 0.0);
  const auto m = test::model_of(test::open_room(6, 1), 3.5, 0.0);
  World world({m}, w, {});
  const Cell starts[] = {{1, 1}, {2, 1}};
  ASSERT_TRUE(world.reset(1, 0, starts).is_ok());
  const Action a[] = {Action::kPlusX, Action::kStay};
  ASSERT_TRUE(world.step(a).is_ok());
  EXPECT_TRUE(world.last().robots[0].collided);  // into the staying robot
  EXPECT_FALSE(world.last().robots[1].collided);
  EXPECT_EQ(world.cell(1), (Cell{2, 1}));
  EXPECT_DOUBLE_EQ(world.last().robots[1].path_length_m, 0.0);
}

}  // namespace
}  // namespace mapless
