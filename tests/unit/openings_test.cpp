// The memory of what was seen in a team (shared through the communication module, with its loss)
// and the hand-made map-free explorer that reads it (`mapless eval --baseline openings`).
#include <gtest/gtest.h>

#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/openings_policy.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

config::Experiment memory_experiment(int robots) {
  auto e = test::default_experiment(robots);
  e.mutable_exploration()->mutable_seen()->set_viewpoints(32);
  return e;
}

// Robot 1's memory after `steps` random-walk steps of a team of two in a 30 x 10 room.
int merged_viewpoints(config::Experiment e, int steps) {
  TeamEnv env({test::model_of(test::open_room(30, 10))}, e);
  const Cell starts[] = {{2, 5}, {27, 5}};
  EXPECT_TRUE(env.reset(3, 0, starts).is_ok());
  const auto walk = random_walk_policy(5, 2);
  std::vector<Action> a(2);
  for (int t = 0; t < steps && !env.last().done; ++t) {
    walk(env, a);
    EXPECT_TRUE(env.step(a).is_ok());
  }
  // Viewpoints robot 1 holds that lie nearer robot 0's start than its own: robot 0's, merged.
  const SeenMemory* m = env.module(1).seen_memory();
  int theirs = 0;
  // In the team frame robot 0 starts at 0 and robot 1 at +5 m: robot 0's viewpoints lie west of 2.5 m.
  for (int i = 0; i < m->viewpoint_count(); ++i) theirs += m->viewpoint(i).x < 2.5f ? 1 : 0;
  return theirs;
}

TEST(TeamMemory, GivenPerfectLinksWhenTheTeamWalksThenEachRobotHoldsTheOthersViewpoints) {
  EXPECT_GT(merged_viewpoints(memory_experiment(2), 20), 0);
}

TEST(TeamMemory, GivenLinksThatLoseEveryMessageThenNothingOfTheOthersArrives) {
  auto e = memory_experiment(2);
  e.mutable_comm()->mutable_bernoulli()->set_p(1.0);
  EXPECT_EQ(merged_viewpoints(e, 20), 0);
}

TEST(TeamMemory, GivenHalfTheMessagesLostThenTheMemoryStillFillsFromTheRest) {
  // Every message carries the whole memory, so a lost one is healed by the next that arrives.
  auto e = memory_experiment(2);
  e.mutable_comm()->mutable_bernoulli()->set_p(0.5);
  const int lossy = merged_viewpoints(e, 30), perfect = merged_viewpoints(memory_experiment(2), 30);
  EXPECT_GT(lossy, 0);
  EXPECT_GE(lossy, perfect - 1) << "at most the viewpoint of the last tick or two missing";
}

TEST(TeamMemory, WithoutAMemoryTheMessageIsTheTrajectoryAsBefore) {
  TeamEnv env({test::model_of(test::open_room(30, 10))}, test::default_experiment(2));
  env.reset(1);
  EXPECT_EQ(env.module(0).seen_memory(), nullptr);
}

// The hand-made explorer's summary of 10 episodes on the simple room.
EvalSummary openings_on(const std::string& map, int robots, std::uint64_t seed) {
  auto e = test::default_experiment(robots);
  e.clear_map();
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  prepare_openings_experiment(e);
  auto maps = load_map_models({test::source_path(map)}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  auto s = evaluate(env, openings_policy(seed), 10, seed);
  if (!s.ok()) throw std::runtime_error(s.status().message());
  return s.value();
}

TEST(OpeningsExplorer, GivenTheSimpleRoomWhenItExploresThenItFinishesWithoutCollisions) {
  const auto s = openings_on("simulator/maps/seed/simple_room.txt", 1, 1);
  EXPECT_GE(s.success_rate, 0.9);
  EXPECT_EQ(s.collision_rate, 0.0);
  // A random walk on the same budget reaches about 0.6 here (docs/evaluation.md).
  EXPECT_GT(s.exploration_rate.mean, 0.9);
}

TEST(OpeningsExplorer, GivenTwoRobotsThenTheyNeverCollideWithEachOther) {
  const auto s = openings_on("simulator/maps/seed/reference.txt", 2, 2);
  EXPECT_EQ(s.robot_collision_rate, 0.0);
  EXPECT_EQ(s.wall_collision_rate, 0.0);
}

TEST(OpeningsExplorer, TheSameSeedGivesTheSameEpisodes) {
  const auto a = openings_on("simulator/maps/seed/reference.txt", 2, 4),
             b = openings_on("simulator/maps/seed/reference.txt", 2, 4);
  ASSERT_EQ(a.per_episode.size(), b.per_episode.size());
  for (size_t i = 0; i < a.per_episode.size(); ++i) {
    EXPECT_EQ(a.per_episode[i].steps, b.per_episode[i].steps);
    EXPECT_EQ(a.per_episode[i].path_length_m, b.per_episode[i].path_length_m);
  }
}

}  // namespace
}  // namespace mapless
