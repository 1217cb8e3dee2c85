#include "mapless/trainer/frontier.hpp"

#include <gtest/gtest.h>

#include "test_maps.hpp"

namespace mapless {
namespace {

// One robot on the reference map, the budget of the reference experiment.
config::Experiment reference_experiment() {
  auto e = test::default_experiment(1);
  e.clear_map();
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  return e;
}

// The frontier explorer's episodes of seeds 0 to 9 on the reference map under `e`, by seed.
std::vector<std::pair<std::uint64_t, EpisodeSummary>> frontier_on_reference(const config::Experiment& e) {
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  std::vector<std::pair<std::uint64_t, EpisodeSummary>> out;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto s = run_episode(env, seed, frontier_policy(e.world(), seed));
    if (!s.ok()) throw std::runtime_error(s.status().message());
    out.emplace_back(seed, s.value());
  }
  return out;
}

TEST(Frontier, GivenAKnownDeadEndWhenAFrontierLiesBehindThenTheRobotTurnsToIt) {
  // Corridor 1 cell high; radius 0.2 m: the robot at x = 1 (west end) knows x = 1, 2; the frontier is east.
  auto e = test::default_experiment(1);
  e.mutable_world()->set_exploration_radius_m(0.2);
  TeamEnv env({test::model_of(test::open_room(8, 1), 3.5, 0.2)}, e);
  const Cell start{1, 1};
  ASSERT_TRUE(env.reset(1, 0, std::span(&start, 1)).is_ok());
  FrontierPlanner planner(10, 3, 3.5, 0.2, 1, 1);
  Action a[1];
  planner.act(env.world().last(), a);
  EXPECT_EQ(a[0], Action::kPlusX);
  EXPECT_EQ(planner.cell(2, 1), FrontierPlanner::kFree);
  EXPECT_EQ(planner.cell(0, 1), FrontierPlanner::kOccupied);  // the wall west, hit at 0.2 m
  EXPECT_EQ(planner.cell(5, 1), FrontierPlanner::kUnknown);   // beyond the known radius
}

TEST(Frontier, MinPosAndTheUtilityDiscountSendTwoRobotsInACorridorDifferentWays) {
  // Given a corridor 3 cells high and 30 long, robot 0 at x = 14 and robot 1 beside it at x = 15
  // in its middle row, each knowing 1 m around it: frontiers at both ends of what they know
  auto e = test::default_experiment(2);
  e.mutable_world()->set_exploration_radius_m(1.0);
  TeamEnv env({test::model_of(test::open_room(30, 3), 3.5, 1.0)}, e);
  const Cell starts[2] = {{14, 2}, {15, 2}};
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  for (const auto a : {FrontierAssignment::kMinPos, FrontierAssignment::kUtilityDiscount}) {
    FrontierPlanner planner(32, 5, 3.5, 1.0, 2, 1, a);
    Action moves[2];
    // When the team plans
    planner.act(env.world().last(), moves);
    // Then each robot heads for the end it is nearer to: robot 0 west, robot 1 east
    EXPECT_EQ(moves[0], Action::kMinusX) << static_cast<int>(a);
    EXPECT_EQ(moves[1], Action::kPlusX) << static_cast<int>(a);
  }
}

TEST(Frontier, ARobotAloneGoesWhereTheNearestRuleSendsItWhateverTheAssignment) {
  // Given one robot on the reference map, seeds 0 to 9
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  const auto e = reference_experiment();
  TeamEnv env(maps.value(), e);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto nearest = run_episode(env, seed, frontier_policy(e.world(), seed, true, FrontierAssignment::kNearest));
    ASSERT_TRUE(nearest.ok());
    for (const auto a : {FrontierAssignment::kMinPos, FrontierAssignment::kUtilityDiscount}) {
      // When it explores by MinPos or the utility discount
      auto other = run_episode(env, seed, frontier_policy(e.world(), seed, true, a));
      ASSERT_TRUE(other.ok());
      // Then its episode is the nearest rule's: no teammate to share with, the same ties
      EXPECT_EQ(other->steps, nearest->steps) << seed;
      EXPECT_EQ(other->path_length_m, nearest->path_length_m) << seed;
      EXPECT_EQ(other->exploration_rate, nearest->exploration_rate) << seed;
    }
  }
}

TEST(Frontier, MinPosLeavesAFrontierToTheRobotNearerToIt) {
  // Given a corridor 3 cells high, robot 0 at x = 16 and robot 1 at x = 10, each knowing 1 m
  // around it (x 5 to 21): robot 0 is 5 cells from the east frontier (x = 21) and 11 from the
  // west (x = 5), robot 1 5 from the west and 11 from the east
  auto e = test::default_experiment(2);
  e.mutable_world()->set_exploration_radius_m(1.0);
  TeamEnv env({test::model_of(test::open_room(30, 3), 3.5, 1.0)}, e);
  const Cell starts[2] = {{16, 2}, {10, 2}};
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  FrontierPlanner planner(32, 5, 3.5, 1.0, 2, 1, FrontierAssignment::kMinPos);
  Action moves[2];
  planner.act(env.world().last(), moves);
  // Then robot 0 goes east and robot 1 west, each to the frontier where no teammate is nearer
  EXPECT_EQ(moves[0], Action::kPlusX);
  EXPECT_EQ(moves[1], Action::kMinusX);
}

TEST(Frontier, NoisyAndDroppedBeamsDoNotClearWalls) {
  // Given a noisy laser (5 cm, 25 % of beams dropped): a grid that trusted every beam marked walls
  // free where a long or dropped beam seemed to pass them, and walked into them in every episode.
  auto e = reference_experiment();
  e.mutable_world()->set_range_noise_std_m(0.05);
  e.mutable_world()->set_beam_dropout(0.25);
  for (const auto& [seed, s] : frontier_on_reference(e)) {
    EXPECT_FALSE(s.collided) << "seed " << seed;
    EXPECT_GT(s.exploration_rate, 0.8) << "seed " << seed;
  }
}

TEST(Frontier, MapsWhereTheGivenPoseSaysNotWhereTheRobotIs) {
  // Given a robot whose pose drifted 1 m east while it stayed in its cell
  auto e = test::default_experiment(1);
  e.mutable_world()->set_exploration_radius_m(0.2);
  TeamEnv env({test::model_of(test::open_room(12, 1), 3.5, 0.2)}, e);
  const Cell start{1, 1};
  ASSERT_TRUE(env.reset(1, 0, std::span(&start, 1)).is_ok());
  FrontierPlanner planner(14, 3, 3.5, 0.2, 1, 1);
  Action a[1];
  planner.act(env.world().last(), a);  // at the start: pose 0, the origin is this cell
  EXPECT_EQ(planner.cell(6, 1), FrontierPlanner::kUnknown);
  StepResult drifted = env.world().last();
  drifted.robots[0].pose.x_m += 1.0;
  // when it plans again, then its scan is put where it believes it is (5 cells east)
  planner.act(drifted, a);
  EXPECT_EQ(planner.cell(6, 1), FrontierPlanner::kFree);
  EXPECT_EQ(planner.cell(7, 1), FrontierPlanner::kFree);  // 0.2 m beyond the believed cell
}

TEST(Frontier, ExploresTheReferenceMapWithoutCollisions) {
  for (const auto& [seed, s] : frontier_on_reference(reference_experiment())) {
    EXPECT_FALSE(s.collided);
    EXPECT_TRUE(s.success) << "seed " << seed << " rate " << s.exploration_rate;
    EXPECT_LT(s.path_length_m[0], 40.0);
  }
}

TEST(Frontier, TwoRobotsShareTheMapAndSplitTheWork) {
  auto e = test::default_experiment(2);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  TeamEnv two(maps.value(), e);
  e.mutable_world()->set_num_robots(1);
  TeamEnv one(maps.value(), e);
  double path_two = 0, path_one = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto s2 = run_episode(two, seed, frontier_policy(two.world().world_config(), seed));
    auto s1 = run_episode(one, seed, frontier_policy(one.world().world_config(), seed));
    ASSERT_TRUE(s2.ok() && s1.ok());
    EXPECT_TRUE(s2->success);
    path_two += (s2->path_length_m[0] + s2->path_length_m[1]) / 2;
    path_one += s1->path_length_m[0];
  }
  EXPECT_LT(path_two, 0.8 * path_one);  // each robot walks clearly less than a lone robot
}

// Eight robots of the reference map, seeds 0 to 19: the robot collisions of the frontier team, and
// (with avoidance) every move a robot made that went into or next to a position it had heard of a
// teammate while a move clear of them and of the walls was open to it.
struct TeamRun {
  int robot_collisions = 0;
  int moves_next_to_a_teammate = 0;
  int successes = 0;
};
TeamRun eight_frontier_robots(bool avoid, FrontierAssignment assignment = FrontierAssignment::kNearest) {
  auto e = test::default_experiment(8);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  TeamRun out;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    TeamPolicy frontier = frontier_policy(e.world(), seed, avoid, assignment);
    TeamPolicy checked = [&](const TeamEnv& en, std::span<Action> actions) {
      frontier(en, actions);
      for (int r = 0; r < en.num_robots(); ++r) {
        const std::uint8_t clear = en.module(r).teammate_clear_moves();
        const std::uint8_t open = static_cast<std::uint8_t>(clear & allowed_moves(en.module(r).zones()));
        const int a = static_cast<int>(actions[static_cast<size_t>(r)]);
        if (open != 0 && !((clear >> a) & 1u)) ++out.moves_next_to_a_teammate;
      }
    };
    auto s = run_episode(env, seed, checked);
    if (!s.ok()) throw std::runtime_error(s.status().message());
    out.robot_collisions += s->hit_robot ? 1 : 0;
    out.successes += s->success ? 1 : 0;
  }
  return out;
}

TEST(Frontier, TeammateAvoidanceKeepsEightRobotsApart) {
  // Given eight frontier robots on the reference map, with and without teammate avoidance
  const TeamRun with = eight_frontier_robots(true), without = eight_frontier_robots(false);
  // Then with it no robot ever moves into or next to a teammate's heard position while it had a
  // clear move, and none collides; without it some episodes end in a robot collision
  EXPECT_EQ(with.moves_next_to_a_teammate, 0);
  EXPECT_EQ(with.robot_collisions, 0);
  EXPECT_GT(without.robot_collisions, 0);
  EXPECT_GT(without.moves_next_to_a_teammate, 0);
  EXPECT_GE(with.successes, 18) << "the team should still finish";
  // And so with the coordinated assignments
  for (const auto a : {FrontierAssignment::kMinPos, FrontierAssignment::kUtilityDiscount}) {
    const TeamRun coordinated = eight_frontier_robots(true, a);
    EXPECT_EQ(coordinated.moves_next_to_a_teammate, 0) << static_cast<int>(a);
    EXPECT_EQ(coordinated.robot_collisions, 0) << static_cast<int>(a);
    EXPECT_GE(coordinated.successes, 18) << static_cast<int>(a);
  }
}

// Four robots on the reference map, the experiment `e`: the moves of frontier_policy (one shared
// grid) and of a FrontierMapSharing team, step by step, for seeds 0 to 7.
struct SharedAgainstSent {
  int steps = 0, differing_moves = 0, differing_episodes = 0;
};
SharedAgainstSent shared_against_sent(const config::Experiment& e, FrontierAssignment a, bool avoid) {
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv one(maps.value(), e), two(maps.value(), e);
  SharedAgainstSent out;
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    std::vector<std::vector<Action>> shared_moves, sent_moves;
    const auto logging = [](TeamPolicy p, std::vector<std::vector<Action>>& log) {
      return TeamPolicy([p, &log](const TeamEnv& env, std::span<Action> actions) {
        p(env, actions);
        log.emplace_back(actions.begin(), actions.end());
      });
    };
    FrontierMapSharing sharing(e.world(), seed, avoid, a, MapSharingOptions{});
    auto s1 = run_episode(one, seed, logging(frontier_policy(e.world(), seed, avoid, a), shared_moves));
    auto s2 = run_episode(two, seed, logging(sharing.policy(), sent_moves));
    if (!s1.ok() || !s2.ok()) throw std::runtime_error("episode failed");
    out.steps += static_cast<int>(shared_moves.size());
    const size_t common = std::min(shared_moves.size(), sent_moves.size());
    for (size_t t = 0; t < common; ++t) out.differing_moves += shared_moves[t] != sent_moves[t] ? 1 : 0;
    const bool same = shared_moves == sent_moves && s1->exploration_rate == s2->exploration_rate &&
                      s1->path_length_m == s2->path_length_m && s1->steps == s2->steps;
    out.differing_episodes += same ? 0 : 1;
  }
  return out;
}

config::Experiment four_on_reference() {
  auto e = test::default_experiment(4);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  return e;
}

TEST(FrontierMapSharing, WithNothingLostItIsTheSharedGridStepForStep) {
  // Given four frontier robots that each keep their own grid and send their scans, with no loss
  for (const auto a : {FrontierAssignment::kNearest, FrontierAssignment::kUtilityDiscount}) {
    for (const bool avoid : {false, true}) {
      // When they explore beside a team writing one shared grid, on the same seeds
      const SharedAgainstSent r = shared_against_sent(four_on_reference(), a, avoid);
      // Then every move of every step is the same
      EXPECT_GT(r.steps, 40);
      EXPECT_EQ(r.differing_moves, 0) << static_cast<int>(a) << " avoid " << avoid;
      EXPECT_EQ(r.differing_episodes, 0) << static_cast<int>(a) << " avoid " << avoid;
    }
  }
  // and with half the messages lost they are not (the test can tell)
  auto lossy = four_on_reference();
  lossy.mutable_comm()->mutable_bernoulli()->set_p(0.5);
  EXPECT_GT(shared_against_sent(lossy, FrontierAssignment::kUtilityDiscount, true).differing_moves, 0);
}

TEST(FrontierMapSharing, ALostUpdateHealsByTheHistoryAndTheKeyframes) {
  // Given two robots on the reference map whose messages are lost half of the time
  auto e = test::default_experiment(2);
  e.mutable_world()->set_max_path_m(60);
  e.mutable_comm()->mutable_bernoulli()->set_p(0.5);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  for (const int history : {0, 3}) {
    TeamEnv env(maps.value(), e);
    MapSharingOptions o;
    o.history_ticks = history;
    o.keyframe_ticks = 10;
    FrontierMapSharing team(e.world(), 1, true, FrontierAssignment::kUtilityDiscount, o);
    TeamPolicy p = team.policy();
    env.reset(3);
    std::vector<Action> actions(2);
    int gaps = 0, heard_through_history = 0, checked_keyframes = 0;
    std::vector<std::uint8_t> sender_before;
    for (int t = 0; t < 40 && !env.last().done; ++t) {
      const auto tick = static_cast<std::int64_t>(env.last().step);
      const std::int64_t before = t > 0 ? team.taken_tick(1, 0) : -1;
      if (t > 0) {
        const auto st = team.replica(0).states();
        sender_before.assign(st.begin(), st.end());  // robot 0's grid as its keyframe will carry it
      }
      p(env, actions);
      const std::int64_t after = team.taken_tick(1, 0);
      // When robot 0's message of this tick arrives, robot 1 has taken every update of robot 0 up
      // to it; if the last `history` were lost too, the history made them good.
      if (env.delivered(1, 0)) {
        EXPECT_EQ(after, tick);
        if (tick - before > 1 && tick - before <= history + 1) ++heard_through_history;
        if (tick - before > history + 1) ++gaps;
        // A keyframe fills every cell robot 0 knew and robot 1 did not: robot 1 then knows all of it
        if (tick > 0 && tick % 10 == 0) {
          const auto mine = team.replica(1).states();
          for (size_t c = 0; c < mine.size(); ++c) {
            if (sender_before[c] != FrontierPlanner::kUnknown) {
              ASSERT_NE(mine[c], FrontierPlanner::kUnknown) << c;
            }
          }
          ++checked_keyframes;
        }
      } else {
        EXPECT_EQ(after, before);  // nothing arrived
      }
      ASSERT_TRUE(env.step(actions).is_ok());
    }
    EXPECT_GT(checked_keyframes, 0) << history;
    if (history == 0) {
      EXPECT_GT(gaps, 0) << "with no history a lost message leaves a gap";
    } else {
      EXPECT_GT(heard_through_history, 0) << "the history made lost updates good";
    }
    // Bytes: (history + 1) updates a message at most, a keyframe every 10 ticks.
    EXPECT_LE(team.most_bytes(), map_message_bytes(history + 1, env.world().map().grid().num_cells()));
    EXPECT_GE(team.most_bytes(), map_message_bytes(1, 0));
  }
}

TEST(FrontierMapSharing, SharingNothingEachRobotMapsAlone) {
  // Given two robots that send no map updates
  auto e = test::default_experiment(2);
  e.mutable_world()->set_max_path_m(60);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  TeamEnv env(maps.value(), e);
  MapSharingOptions o;
  o.share = false;
  FrontierMapSharing team(e.world(), 1, true, FrontierAssignment::kUtilityDiscount, o);
  auto s = run_episode(env, 5, team.policy());
  ASSERT_TRUE(s.ok());
  // Then nothing was sent, and neither robot took the other's updates
  EXPECT_EQ(team.bytes_sent(), 0u);
  EXPECT_EQ(team.taken_tick(0, 1), -1);
  EXPECT_EQ(team.taken_tick(1, 0), -1);
  EXPECT_GT(s->exploration_rate, 0.5);
}

}  // namespace
}  // namespace mapless
