#include "mapless/trainer/evaluate.hpp"

#include <gtest/gtest.h>

#include "test_maps.hpp"

namespace mapless {
namespace {

TEST(MeanStd, PopulationStatistics) {
  const auto m = mean_std({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_DOUBLE_EQ(m.std, std::sqrt(1.25));
  EXPECT_EQ(mean_std({}).mean, 0.0);
}

TEST(Evaluate, SummarisesEveryEpisodeAndRepeatsForASeed) {
  auto e = test::default_experiment(1);
  e.mutable_world()->set_max_path_m(4.0);
  TeamEnv env({test::model_of(test::open_room(10, 8), 3.5, 1.0)}, e);
  auto a = evaluate(env, random_walk_policy(3, 1), 7, 11);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->episodes, 7);
  EXPECT_EQ(a->per_episode.size(), 7u);
  EXPECT_EQ(a->collision_rate, 0.0);  // the random walk never collides
  std::vector<double> rates;
  for (const auto& ep : a->per_episode) rates.push_back(ep.exploration_rate);
  EXPECT_DOUBLE_EQ(a->exploration_rate.mean, mean_std(rates).mean);
  EXPECT_LE(a->path_length_m.mean, 4.0 + 1e-9);
  auto b = evaluate(env, random_walk_policy(3, 1), 7, 11);
  EXPECT_DOUBLE_EQ(a->exploration_rate.mean, b->exploration_rate.mean);
  // Through text and back, as a reader of the file sees it.
  const auto json = nlohmann::json::parse(to_json(a.value()).dump());
  EXPECT_DOUBLE_EQ(json["exploration_rate"]["mean"].get<double>(), a->exploration_rate.mean);
  EXPECT_DOUBLE_EQ(json["exploration_rate"]["std"].get<double>(), a->exploration_rate.std);
  EXPECT_DOUBLE_EQ(json["path_length_m"]["mean"].get<double>(), a->path_length_m.mean);
  EXPECT_EQ(json["collision_rate"].get<double>(), 0.0);
  EXPECT_EQ(json["episodes"].get<int>(), 7);
  EXPECT_EQ(json["robots"].get<int>(), 1);
  // Steps of every episode, and the makespan of the successful ones alone.
  std::vector<double> steps, finished;
  for (const auto& ep : a->per_episode) {
    steps.push_back(ep.steps);
    if (ep.success) finished.push_back(ep.steps);
  }
  EXPECT_DOUBLE_EQ(json["steps"]["mean"].get<double>(), mean_std(steps).mean);
  EXPECT_GT(a->steps.mean, 0.0);
  EXPECT_DOUBLE_EQ(json["makespan_steps"]["mean"].get<double>(), mean_std(finished).mean);
}

TEST(Evaluate, CollisionsWithWallsAndWithRobotsAreCountedApart) {
  const TeamPolicy west = [](const TeamEnv& env, std::span<Action> actions) {
    for (int r = 0; r < env.num_robots(); ++r) actions[static_cast<size_t>(r)] = Action::kMinusX;
  };
  // One robot walking west in a room meets the wall.
  auto one = test::default_experiment(1);
  TeamEnv room({test::model_of(test::open_room(5, 3), 3.5, 0.0)}, one);
  auto a = evaluate(room, west, 5, 1);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->collision_rate, 1.0);
  EXPECT_EQ(a->wall_collision_rate, 1.0);
  EXPECT_EQ(a->robot_collision_rate, 0.0);
  // Two robots filling a corridor of two cells: the western one hits the wall, the other it.
  TeamEnv corridor({test::model_of(test::open_room(2, 1), 3.5, 0.0)}, test::default_experiment(2));
  auto b = evaluate(corridor, west, 3, 1);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->wall_collision_rate, 1.0);
  EXPECT_EQ(b->robot_collision_rate, 1.0);
  const auto json = nlohmann::json::parse(to_json(b.value()).dump());
  EXPECT_EQ(json["wall_collision_rate"].get<double>(), 1.0);
  EXPECT_EQ(json["robot_collision_rate"].get<double>(), 1.0);
}

TEST(Evaluate, TeammateMasksKeepACrowdFromRunningIntoEachOther) {
  // Given eight robots drawing moves uniformly (a network of zero weights) in a small room,
  auto e = test::default_experiment(8);
  e.mutable_world()->set_max_episode_steps(200);
  e.mutable_exploration()->set_trajectory_points(8);
  e.mutable_exploration()->set_mask_collision_moves(true);
  const auto room = [] { return std::vector<std::shared_ptr<const MapModel>>{test::model_of(test::open_room(12, 8), 3.5, 0.4)}; };
  const auto run = [&](bool mask_teammates) {
    e.mutable_exploration()->set_mask_teammate_moves(mask_teammates);
    TeamEnv env(room(), e);
    std::vector<Mlp<float>> actors;
    for (int r = 0; r < 8; ++r) actors.emplace_back(std::vector<int>{env.state_size(r), kNumActions});  // uniform
    auto s = evaluate(env, network_policy(std::move(actors), false, 3), 30, 5);
    EXPECT_TRUE(s.ok());
    return s.value();
  };
  // when moves next to a teammate are masked, then no episode ends with robots colliding,
  const auto masked = run(true);
  EXPECT_EQ(masked.robot_collision_rate, 0.0);
  EXPECT_EQ(masked.wall_collision_rate, 0.0);
  // where without that mask most do.
  EXPECT_GT(run(false).robot_collision_rate, 0.5);
}

TEST(NetworkPolicy, GreedyTakesTheLargestLogit) {
  auto e = test::default_experiment(1);
  TeamEnv env({test::model_of(test::open_room(10, 8), 3.5, 1.0)}, e);
  env.reset(1);
  Mlp<float> actor({env.state_size(0), 4});
  actor.bias(0) << 0.0f, 0.0f, 5.0f, 0.0f;  // weights zero: always +y
  auto policy = network_policy({actor}, true, 1);
  Action a[1];
  policy(env, a);
  EXPECT_EQ(a[0], Action::kPlusY);
}

}  // namespace
}  // namespace mapless
