// The memory of what was seen in a team (shared through the communication module, with its loss)
// and the hand-made map-free explorer that reads it (`mapless eval --baseline openings`).
#include <gtest/gtest.h>

#include "mapless/agent/opening_action.hpp"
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

// An actor with the opening action whose logits are its biases alone: `opening` for the opening
// action, 0 for the moves (so that the first move, +x, wins among them).
Actor bias_actor(int state_size, float opening) {
  Mlp<float> head({state_size, 8, kActionsWithOpening});
  head.params().setZero();
  head.bias(1)(kOpeningAction) = opening;
  return Actor{std::move(head), {}, {}};
}

// Ten episodes of `policy` on the reference map with two robots and the hand-made explorer's memory.
EvalSummary on_reference(const std::function<TeamPolicy(int state_size)>& policy, std::uint64_t seed) {
  auto e = test::default_experiment(2);
  e.clear_map();
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  prepare_openings_experiment(e);
  e.mutable_exploration()->mutable_seen()->set_opening_action(true);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  auto s = evaluate(env, policy(env.state_size(0)), 10, seed);
  if (!s.ok()) throw std::runtime_error(s.status().message());
  return s.value();
}

void expect_same_episodes(const EvalSummary& a, const EvalSummary& b) {
  ASSERT_EQ(a.per_episode.size(), b.per_episode.size());
  for (size_t i = 0; i < a.per_episode.size(); ++i) {
    EXPECT_EQ(a.per_episode[i].steps, b.per_episode[i].steps) << "episode " << i;
    EXPECT_EQ(a.per_episode[i].path_length_m, b.per_episode[i].path_length_m) << "episode " << i;
    EXPECT_EQ(a.per_episode[i].exploration_rate, b.per_episode[i].exploration_rate) << "episode " << i;
  }
}

TEST(OpeningAction, GivenAPolicyThatAlwaysTakesItThenItsRobotsWalkAsTheHandMadeExplorer) {
  // Given the hand-made explorer's episodes,
  const auto hand = on_reference([](int) { return openings_policy(4); }, 4);
  // when a network whose opening action always wins runs the same starts, greedily,
  auto tally = std::make_shared<OpeningActionTally>();
  const auto net = on_reference(
      [&tally](int n) {
        return network_policy(std::vector<Actor>{bias_actor(n, 100.0f), bias_actor(n, 100.0f)}, true, 4, nullptr, 1,
                              tally);
      },
      4);
  // then every episode is the same, step for step: the action is the explorer's move,
  expect_same_episodes(hand, net);
  EXPECT_GT(hand.exploration_rate.mean, 0.5);
  // and the tally counts every robot step of every episode as the action's.
  std::int64_t robot_steps = 0;
  for (const auto& e : net.per_episode) robot_steps += 2 * e.steps;
  EXPECT_EQ(tally->robot_steps, robot_steps);
  EXPECT_EQ(tally->opening_steps, robot_steps);
  EXPECT_EQ(tally->share(), 1.0);
}

TEST(OpeningAction, GivenAPolicyThatNeverTakesItThenItMovesAsTheSameNetworkWithoutIt) {
  // Given a network with the opening action that always loses (masked at -100),
  auto tally = std::make_shared<OpeningActionTally>();
  const auto with = on_reference(
      [&tally](int n) {
        return network_policy(std::vector<Actor>{bias_actor(n, -100.0f), bias_actor(n, -100.0f)}, true, 4, nullptr, 1,
                              tally);
      },
      4);
  EXPECT_GT(tally->robot_steps, 0);
  EXPECT_EQ(tally->opening_steps, 0);
  EXPECT_EQ(tally->share(), 0.0);
  // when the same moves' network without it runs the same starts,
  const auto without = on_reference(
      [](int n) {
        Mlp<float> head({n, 8, kNumActions});
        head.params().setZero();
        return network_policy(std::vector<Actor>{Actor{head, {}, {}}, Actor{head, {}, {}}}, true, 4);
      },
      4);
  // then the episodes are the same.
  expect_same_episodes(with, without);
}

TEST(OpeningAction, TheMovesStandForThemselvesAndTheMaskAllowsTheOpeningActionAlways) {
  EXPECT_EQ(policy_mask(0x5, kNumActions), 0x5);
  EXPECT_EQ(policy_mask(0x5, kActionsWithOpening), 0x15);
  EXPECT_EQ(policy_mask(0x0, kActionsWithOpening), 0x10);
  EXPECT_EQ(full_mask(kNumActions), 0xF);
  EXPECT_EQ(full_mask(kActionsWithOpening), 0x1F);
  auto e = test::default_experiment(1);
  prepare_openings_experiment(e);
  TeamEnv env({test::model_of(test::open_room(20, 10))}, e);
  env.reset(1);
  OpeningActions actions(1, 1, nullptr);
  for (int a = 0; a < kNumActions; ++a) {
    EXPECT_EQ(actions.move(0, a, env.module(0), env.last().robots[0].scan), static_cast<Action>(a));
  }
  const Action opening = actions.move(0, kOpeningAction, env.module(0), env.last().robots[0].scan);
  EXPECT_TRUE((env.module(0).action_mask() >> static_cast<unsigned>(opening)) & 1u) << "a move the mask allows";
}

}  // namespace
}  // namespace mapless
