#include "mapless/trainer/team_env.hpp"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "mapless/common/config.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

struct Loaded {
  ExperimentFile file;
  std::vector<std::shared_ptr<const MapModel>> maps;
};

Loaded load(const std::string& experiment) {
  auto f = load_experiment(test::source_path(experiment));
  if (!f.ok()) throw std::runtime_error(f.status().message());
  auto maps = load_map_models(f->map_files, f->config.world().laser_range_m(), f->config.world().exploration_radius_m());
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  return {std::move(f).value(), std::move(maps).value()};
}

record::Episode random_walk_record(TeamEnv& env, std::uint64_t seed) {
  record::Episode rec;
  auto s = run_episode(env, seed, random_walk_policy(seed, env.num_robots()), &rec);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return rec;
}

TEST(TeamEnv, SameSeedGivesTheSameEpisodeStepForStep) {
  auto l = load("deploy/experiments/reference.pbtxt");
  TeamEnv a(l.maps, l.file.config), b(l.maps, l.file.config);
  const auto ra = random_walk_record(a, 11), rb = random_walk_record(b, 11);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ra, rb));
  EXPECT_GT(ra.step_size(), 10);
  const auto rc = random_walk_record(a, 12);
  EXPECT_FALSE(google::protobuf::util::MessageDifferencer::Equals(ra, rc));
}

TEST(TeamEnv, RandomWalkOnTheReferenceMapUsesTheWholeBudget) {
  auto l = load("deploy/experiments/reference.pbtxt");
  TeamEnv env(l.maps, l.file.config);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    auto s = run_episode(env, seed, random_walk_policy(seed, 1));
    ASSERT_TRUE(s.ok());
    EXPECT_FALSE(s->collided);  // random walk only takes collision-free moves
    EXPECT_TRUE(s->success || std::abs(s->path_length_m[0] - 60.0) < 1e-6) << s->path_length_m[0];
    EXPECT_GT(s->exploration_rate, 0.05);
    EXPECT_LE(s->exploration_rate, 1.0);
  }
}

TEST(TeamEnv, WorldsSteppedSideBySideMatchWorldsSteppedAlone) {
  auto l = load("deploy/experiments/reference.pbtxt");
  l.file.config.mutable_world()->set_num_robots(2);
  constexpr int kEnvs = 4;
  std::vector<TeamEnv> envs;
  for (int i = 0; i < kEnvs; ++i) envs.emplace_back(l.maps, l.file.config);
  std::vector<TeamPolicy> policies;
  for (int i = 0; i < kEnvs; ++i) {
    envs[static_cast<size_t>(i)].reset(100 + static_cast<std::uint64_t>(i));
    policies.push_back(random_walk_policy(100 + static_cast<std::uint64_t>(i), 2));
  }
  std::vector<std::vector<std::vector<float>>> states(kEnvs);
  std::vector<Action> actions(2);
  for (int t = 0; t < 50; ++t) {
    for (int i = 0; i < kEnvs; ++i) {
      auto& env = envs[static_cast<size_t>(i)];
      if (env.last().done) continue;
      policies[static_cast<size_t>(i)](env, actions);
      ASSERT_TRUE(env.step(actions).is_ok());
      states[static_cast<size_t>(i)].emplace_back(env.state(0).begin(), env.state(0).end());
    }
  }
  for (int i = 0; i < kEnvs; ++i) {
    TeamEnv alone(l.maps, l.file.config);
    alone.reset(100 + static_cast<std::uint64_t>(i));
    auto policy = random_walk_policy(100 + static_cast<std::uint64_t>(i), 2);
    for (const auto& expected : states[static_cast<size_t>(i)]) {
      policy(alone, actions);
      ASSERT_TRUE(alone.step(actions).is_ok());
      EXPECT_EQ(std::vector<float>(alone.state(0).begin(), alone.state(0).end()), expected);
    }
  }
}

TEST(TeamEnv, TwoRobotsSeeEachOthersTrajectoryInTheirState) {
  auto l = load("deploy/experiments/reference.pbtxt");
  l.file.config.mutable_world()->set_num_robots(2);
  TeamEnv env(l.maps, l.file.config);
  env.reset(3);
  ASSERT_EQ(env.state_size(0), 208);
  const auto own1 = env.module(1).trajectory().values();
  const auto s0 = env.state(0);
  for (size_t i = 0; i < own1.size(); ++i) EXPECT_EQ(s0[8 + 100 + i], own1[i]);
}

// Golden record: the random walk on the reference map, seed 1. Any change to the world, the laser,
// the coverage, the rewards or the random streams shows up here. After an intended change, run
// with MAPLESS_UPDATE_GOLDEN=1 and review the diff of tests/golden/.
TEST(TeamEnv, TeamSizesAreDrawnPerEpisodeFromTheSeed) {
  auto l = load("deploy/experiments/reference.pbtxt");
  l.file.config.mutable_team()->set_share_policy(true);
  TeamEnv env(l.maps, l.file.config, TeamSizes{1, 4});
  EXPECT_EQ(env.max_robots(), 4);
  std::set<int> seen;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    env.reset(seed);
    const int n = env.num_robots();
    ASSERT_GE(n, 1);
    ASSERT_LE(n, 4);
    seen.insert(n);
    for (int r = 0; r < n; ++r) EXPECT_EQ(env.state(r).size(), 208u);
    // The same seed gives the same team and episode.
    TeamEnv again(l.maps, l.file.config, TeamSizes{1, 4});
    const auto a = random_walk_record(env, seed), b = random_walk_record(again, seed);
    EXPECT_EQ(a.start_cell_xy_size(), 2 * n);
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(a, b)) << seed;
  }
  EXPECT_EQ(seen, (std::set<int>{1, 2, 3, 4}));
  // Start cells set the team size; a count outside the sizes is refused.
  env.reset(3);
  const std::vector<Cell> two = {env.world().start_cell(0), env.world().start_cell(0)};
  ASSERT_TRUE(env.reset(9, 0, std::span<const Cell>(two).first(1)).is_ok());
  EXPECT_EQ(env.num_robots(), 1);
  const std::vector<Cell> five(5, env.world().start_cell(0));
  const auto refused = env.reset(9, 0, five);
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(refused.message().find("5 start cells for teams of 1 to 4 robots"), std::string::npos) << refused.message();
  EXPECT_THROW(TeamEnv(l.maps, l.file.config, TeamSizes{3, 2}), BuildError);
}

TEST(TeamEnv, TeamStateFeaturesAreTheTeamsProgressAndSpread) {
  // Given two robots 3 cells apart on an open floor,
  config::Experiment c;
  c.mutable_world()->set_num_robots(2);
  c.mutable_world()->set_max_episode_steps(40);
  c.mutable_team()->set_share_policy(true);
  const std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(10, 10), 3.5, 1.0)};
  TeamEnv env(maps, c, TeamSizes{1, 2});
  const Cell starts[] = {{2, 2}, {5, 2}};
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  std::vector<float> f(kTeamStateFeatures);
  team_state_features(env.world(), 0, f);
  // then the features are the team's rate, no steps used, 2 of 16 robots and 0.6 m to the other;
  EXPECT_FLOAT_EQ(f[0], static_cast<float>(env.last().team_exploration_rate));
  EXPECT_GT(f[0], 0.0f);
  EXPECT_FLOAT_EQ(f[1], 0.0f);
  EXPECT_FLOAT_EQ(f[2], 2.0f / 16.0f);
  EXPECT_FLOAT_EQ(f[3], 0.06f);
  EXPECT_FLOAT_EQ(f[4], 0.06f);
  // after a step apart, time and distance move;
  const Action apart[] = {Action::kMinusX, Action::kPlusX};
  ASSERT_TRUE(env.step(apart).is_ok());
  team_state_features(env.world(), 1, f);
  EXPECT_FLOAT_EQ(f[1], 1.0f / 40.0f);
  EXPECT_FLOAT_EQ(f[3], 0.1f);
  // and a lone robot has no teammate to be near.
  ASSERT_TRUE(env.reset(1, 0, std::span<const Cell>(starts).first(1)).is_ok());
  team_state_features(env.world(), 0, f);
  EXPECT_FLOAT_EQ(f[2], 1.0f / 16.0f);
  EXPECT_FLOAT_EQ(f[3], 0.0f);
  EXPECT_FLOAT_EQ(f[4], 0.0f);
}

// A corridor 40 cells long and 3 wide, for macro moves: a robot sees a part of it at a time.
config::Experiment corridor_experiment(int move_cells) {
  config::Experiment c;
  c.mutable_world()->set_num_robots(1);
  c.mutable_exploration()->set_move_cells(move_cells);
  return c;
}

TEST(TeamEnv, AMacroMoveIsItsCellsSteppedOneByOne) {
  // Given the same robot in the same corridor, deciding every cell and every three cells,
  const std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(40, 3))};
  TeamEnv one(maps, corridor_experiment(1)), three(maps, corridor_experiment(3));
  EXPECT_EQ(three.move_cells(), 3);
  const Cell start[] = {{2, 2}};
  ASSERT_TRUE(one.reset(5, 0, start).is_ok());
  ASSERT_TRUE(three.reset(5, 0, start).is_ok());
  EXPECT_EQ(three.last().step, 0);
  const Action east[] = {Action::kPlusX};
  // when one decision moves it east three cells and the other env takes three single steps,
  ASSERT_TRUE(three.step(east).is_ok());
  double reward = 0.0;
  int new_cells = 0, team_new_cells = 0;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(one.step(east).is_ok());
    reward += one.last().robots[0].reward;
    new_cells += one.last().robots[0].new_cells;
    team_new_cells += one.last().team_new_cells;
  }
  // then both stand in the same cell after three world steps, with the same path and state, and the
  // decision's reward and new cells are the three steps' summed.
  const auto& m = three.last();
  EXPECT_EQ(m.step, 3);
  EXPECT_EQ(m.robots[0].cell.x, 5);
  EXPECT_EQ(m.robots[0].cell.x, one.last().robots[0].cell.x);
  EXPECT_NEAR(m.robots[0].path_length_m, 0.6, 1e-9);
  EXPECT_DOUBLE_EQ(m.robots[0].reward, reward);
  EXPECT_EQ(m.robots[0].new_cells, new_cells);
  EXPECT_GT(new_cells, 0);
  EXPECT_EQ(m.team_new_cells, team_new_cells);
  EXPECT_DOUBLE_EQ(m.team_exploration_rate, one.last().team_exploration_rate);
  EXPECT_FALSE(m.done);
  EXPECT_EQ(std::vector<float>(three.state(0).begin(), three.state(0).end()),
            std::vector<float>(one.state(0).begin(), one.state(0).end()));
}

TEST(TeamEnv, AMacroMoveStopsBeforeAWallItWouldHit) {
  // Given a robot 7 cells from the corridor's east wall, deciding up to 8 cells at a time,
  const std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(40, 3))};
  TeamEnv env(maps, corridor_experiment(8));
  const Cell start[] = {{33, 2}};
  ASSERT_TRUE(env.reset(1, 0, start).is_ok());
  // when it decides to go east,
  const Action east[] = {Action::kPlusX};
  ASSERT_TRUE(env.step(east).is_ok());
  // then it stops in the last cell before the wall, after 7 steps, without a collision;
  EXPECT_EQ(env.last().step, 7);
  EXPECT_EQ(env.last().robots[0].cell.x, 40);
  EXPECT_FALSE(env.last().robots[0].collided);
  EXPECT_FALSE(env.last().done);
  // and a decision to go on east is the policy's: it hits the wall and ends the episode.
  ASSERT_TRUE(env.step(east).is_ok());
  EXPECT_EQ(env.last().step, 8);
  EXPECT_TRUE(env.last().robots[0].collided);
  EXPECT_TRUE(env.last().done);
}

TEST(TeamEnv, AMacroMoveEndsWithTheEpisode) {
  // Given a step limit of 2 and macro moves of 3 cells,
  auto c = corridor_experiment(3);
  c.mutable_world()->set_max_episode_steps(2);
  const std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(40, 3))};
  TeamEnv env(maps, c);
  const Cell start[] = {{2, 2}};
  ASSERT_TRUE(env.reset(1, 0, start).is_ok());
  // when the robot decides once,
  const Action east[] = {Action::kPlusX};
  ASSERT_TRUE(env.step(east).is_ok());
  // then the move stops at the limit: the episode is cut after 2 steps, 2 cells on.
  EXPECT_EQ(env.last().step, 2);
  EXPECT_TRUE(env.last().done);
  EXPECT_TRUE(env.last().truncated);
  EXPECT_EQ(env.last().robots[0].cell.x, 4);
  // A reset starts the next episode's summary afresh.
  ASSERT_TRUE(env.reset(2, 0, start).is_ok());
  EXPECT_EQ(env.last().step, 0);
  EXPECT_FALSE(env.last().done);
  EXPECT_DOUBLE_EQ(env.last().robots[0].reward, 0.0);
}

TEST(TeamEnv, MoveCellsOutsideOneToEightAreRefused) {
  const std::vector<std::shared_ptr<const MapModel>> maps{test::model_of(test::open_room(10, 3))};
  EXPECT_THROW(TeamEnv(maps, corridor_experiment(0)), BuildError);
  EXPECT_THROW(TeamEnv(maps, corridor_experiment(9)), BuildError);
}

TEST(Golden, RandomWalkOnTheReferenceMap) {
  auto l = load("deploy/experiments/reference.pbtxt");
  TeamEnv env(l.maps, l.file.config);
  auto rec = random_walk_record(env, 1);
  rec.set_map(std::filesystem::path(rec.map()).filename().string());
  std::string text;
  google::protobuf::TextFormat::PrintToString(rec, &text);
  const auto path = test::source_path("tests/golden/random_walk_reference.pbtxt");
  if (const char* u = std::getenv("MAPLESS_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    test::write_file(path, text);
    GTEST_SKIP() << "golden record rewritten: " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing; run with MAPLESS_UPDATE_GOLDEN=1";
  record::Episode golden;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(test::read_file(path), &golden));
  std::string diff;
  google::protobuf::util::MessageDifferencer d;
  d.ReportDifferencesToString(&diff);
  EXPECT_TRUE(d.Compare(golden, rec)) << diff;
}

}  // namespace
}  // namespace mapless
