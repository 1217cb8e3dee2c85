// The memory of what was seen in a team (shared through the communication module, with its loss)
// and the hand-made map-free explorer that reads it (`mapless eval --baseline openings`).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "mapless/agent/opening_action.hpp"
#include "mapless/agent/openings_explorer.hpp"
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

// The router's distances as the plain quadratic Dijkstra computes them: every pair of viewpoints
// asked for an edge, the nearest unsettled viewpoint found by a linear search (the lowest index
// among equals). The router skips pairs and points out of reach; it must give the same floats.
std::vector<float> plain_router_distances(const SeenMemory& m, Point2 here, std::span<const float, kNumBeams> scan,
                                          std::span<const Point2> walked, float clearance_m = 0.2f) {
  const auto dist = [](Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); };
  const int v = m.viewpoint_count();
  const auto openings = m.openings();
  std::vector<float> d(static_cast<size_t>(v) + openings.size(), std::numeric_limits<float>::infinity());
  std::vector<bool> done(d.size(), false);
  for (int i = 0; i < v; ++i) {
    const float di = dist(here, m.viewpoint(i));
    if (di <= m.range_towards_m(i, here) - clearance_m || in_line_of_sight(scan, here, m.viewpoint(i)))
      d[static_cast<size_t>(i)] = di;
  }
  for (size_t k = 0; k < walked.size(); ++k) {
    const float back = static_cast<float>(static_cast<double>(k + 1) * kCellSizeM);
    for (int i = 0; i < v; ++i) {
      const float dw = dist(walked[k], m.viewpoint(i));
      if (back + dw < d[static_cast<size_t>(i)] && dw <= m.range_towards_m(i, walked[k]) - clearance_m)
        d[static_cast<size_t>(i)] = back + dw;
    }
  }
  for (size_t o = 0; o < openings.size(); ++o) {
    if (in_line_of_sight(scan, here, openings[o].position))
      d[static_cast<size_t>(v) + o] = dist(here, openings[o].position);
  }
  for (;;) {
    int b = -1;
    for (int i = 0; i < v; ++i) {
      const auto u = static_cast<size_t>(i);
      if (!done[u] && d[u] < std::numeric_limits<float>::infinity() && (b < 0 || d[u] < d[static_cast<size_t>(b)]))
        b = i;
    }
    if (b < 0) break;
    done[static_cast<size_t>(b)] = true;
    const Point2 vb = m.viewpoint(b);
    const float db = d[static_cast<size_t>(b)];
    for (int j = 0; j < v; ++j) {
      const auto u = static_cast<size_t>(j);
      if (done[u]) continue;
      const float dj = dist(vb, m.viewpoint(j));
      if (db + dj >= d[u]) continue;
      if (dj <= m.range_towards_m(b, m.viewpoint(j)) - clearance_m || dj <= m.range_towards_m(j, vb) - clearance_m)
        d[u] = db + dj;
    }
    for (size_t o = 0; o < openings.size(); ++o) {
      const Point2 a = openings[o].anchor;
      const float da = dist(vb, a);
      const float to = db + da + dist(a, openings[o].position);
      const size_t k = static_cast<size_t>(v) + o;
      if (to < d[k] && da <= m.range_towards_m(b, a) - clearance_m + 1e-3f) d[k] = to;
    }
  }
  return d;
}

TEST(ViewpointRouter, ItsDistancesAreThePlainDijkstrasToTheBitOnAWalkedMemory) {
  // Given memories of 256 viewpoints filled by two robots of the hand-made explorer in the
  // 100 x 60 office (their own scans and each other's messages),
  auto e = test::default_experiment(2);
  e.clear_map();
  prepare_openings_experiment(e);
  e.mutable_exploration()->mutable_seen()->set_viewpoints(256);
  auto maps = load_map_models({test::source_path("simulator/maps/large/office_100x60.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok()) << maps.status().message();
  TeamEnv env(maps.value(), e);
  env.reset(5);
  const TeamPolicy policy = openings_policy(5);
  std::vector<Action> actions(2);
  ViewpointRouter router;
  int checked = 0, linked = 0;
  for (int t = 0; t < 400 && !env.last().done; ++t) {
    policy(env, actions);
    ASSERT_TRUE(env.step(actions).ok());
    if (t % 20 != 19) continue;
    // when the router plans from each robot's position, its scan and a few points it walked before,
    for (int r = 0; r < 2; ++r) {
      const SeenMemory& m = *env.module(r).seen_memory();
      const auto& traj = env.module(r).trajectory();
      const Point2 here = traj.point(0);
      std::vector<Point2> walked;
      for (int k = 1; k < std::min(traj.size(), 4); ++k) walked.push_back(traj.point(k));
      const auto scan = std::span<const float, kNumBeams>(env.last().robots[static_cast<size_t>(r)].scan);
      router.plan(m, here, scan, walked);
      // then every viewpoint's and opening's distance is the plain search's, float for float.
      const auto want = plain_router_distances(m, here, scan, walked);
      for (int i = 0; i < m.viewpoint_count(); ++i) {
        EXPECT_EQ(router.viewpoint_distance_m(i), want[static_cast<size_t>(i)]) << "step " << t << ", viewpoint " << i;
        linked += router.viewpoint_distance_m(i) < std::numeric_limits<float>::infinity() ? 1 : 0;
      }
      for (size_t o = 0; o < m.openings().size(); ++o) {
        EXPECT_EQ(router.opening_distance_m(static_cast<int>(o)), want[static_cast<size_t>(m.viewpoint_count()) + o])
            << "step " << t << ", opening " << o;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 40) << "the episode ended before 400 steps";
  EXPECT_GT(linked, 1000) << "routes were found, not only infinities compared";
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
