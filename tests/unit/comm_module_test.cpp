#include "mapless/agent/comm_module.hpp"

#include <gtest/gtest.h>

#include "mapless/trainer/team_env.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

config::CommConfig bernoulli(double p) {
  config::CommConfig c;
  c.mutable_bernoulli()->set_p(p);
  return c;
}

TEST(LossModel, BernoulliLossIsWithinTwoPointsOverManyMessages) {
  for (double p : {0.0, 0.1, 0.25, 0.5, 0.75, 1.0}) {
    LossModel m(bernoulli(p), 7, 2);
    int lost = 0;
    for (std::uint64_t t = 0; t < 6000; ++t) lost += !m.delivered(0, 1, t, 1.0);
    EXPECT_NEAR(lost / 6000.0, p, 0.02) << p;
    EXPECT_EQ(m.decided(0, 1), 6000u);
    EXPECT_EQ(m.delivered_count(0, 1), 6000u - static_cast<unsigned>(lost));
  }
}

TEST(LossModel, BernoulliDecisionsDependOnlyOnSeedLinkEpisodeAndTick) {
  LossModel a(bernoulli(0.5), 3, 3), b(bernoulli(0.5), 3, 3);
  // b decides the links in another order and skips some ticks: same answers.
  std::vector<bool> first;
  for (std::uint64_t t = 0; t < 200; ++t) first.push_back(a.delivered(0, 2, t, 0));
  for (std::uint64_t t = 200; t-- > 0;) {
    b.delivered(1, 2, t, 0);
    EXPECT_EQ(b.delivered(0, 2, t, 0), first[t]) << t;
  }
  LossModel c(bernoulli(0.5), 4, 3);
  int same = 0;
  for (std::uint64_t t = 0; t < 200; ++t) same += c.delivered(0, 2, t, 0) == first[t];
  EXPECT_LT(same, 150);  // another seed, other decisions
  a.reset(1);
  same = 0;
  for (std::uint64_t t = 0; t < 200; ++t) same += a.delivered(0, 2, t, 0) == first[t];
  EXPECT_LT(same, 150);  // another episode, other decisions
}

TEST(LossModel, GilbertElliottIsBurstyWithTheStationaryLossRate) {
  config::CommConfig c;
  auto* g = c.mutable_gilbert_elliott();
  g->set_p_good_to_bad(0.1);
  g->set_p_bad_to_good(0.3);
  LossModel m(c, 5, 2);
  int lost = 0, bursts = 0;
  bool prev = true;
  const int n = 20000;
  for (std::uint64_t t = 0; t < static_cast<std::uint64_t>(n); ++t) {
    const bool ok = m.delivered(0, 1, t, 0);
    lost += !ok;
    bursts += prev && !ok;
    prev = ok;
  }
  EXPECT_NEAR(lost / static_cast<double>(n), 0.1 / (0.1 + 0.3), 0.02);  // time in the bad state
  EXPECT_NEAR(lost / static_cast<double>(bursts), 1 / 0.3, 0.4);       // mean burst length
}

TEST(LossModel, RangeLimitDropsFarMessages) {
  config::CommConfig c;
  c.set_max_range_m(2.0);
  LossModel m(c, 1, 2);
  EXPECT_TRUE(m.delivered(0, 1, 0, 1.99));
  EXPECT_FALSE(m.delivered(0, 1, 1, 2.01));
}

TEST(LossModel, LineOfSightDropsMessagesThroughWalls) {
  config::CommConfig c;
  c.set_line_of_sight(true);
  LossModel m(c, 1, 2);
  EXPECT_TRUE(m.delivered(0, 1, 0, 5.0, true));
  EXPECT_FALSE(m.delivered(0, 1, 1, 5.0, false));
  c.set_line_of_sight(false);  // off: sight is not asked
  LossModel off(c, 1, 2);
  EXPECT_TRUE(off.delivered(0, 1, 1, 5.0, false));
}

TEST(CommModule, DelayHandsMessagesOverLater) {
  config::CommConfig c;
  c.set_delay_ticks(2);
  config::ExplorationConfig x;
  x.set_trajectory_points(2);
  ExplorationModule module(x, 2, 1);
  LaserScan scan;
  scan.fill(3.5f);
  module.reset(scan, {}, 1);
  CommModule comm(c, 1, 2, 1);
  comm.reset(0);
  const float sent[] = {1.0f, 2.0f, 0.0f, 0.0f};
  ASSERT_TRUE(comm.decide(0, 5, 0.0));
  comm.accept(0, 5, sent);
  comm.release(6, module);
  EXPECT_EQ(module.state()[12], 0.0f);  // not yet
  comm.release(7, module);
  EXPECT_EQ(module.state()[12], 1.0f);
  EXPECT_EQ(module.state()[13], 2.0f);
}

TEST(TeamEnv, WithAllMessagesLostTheOthersPartOfTheStateStaysEmpty) {
  auto e = test::default_experiment(2);
  *e.mutable_comm() = bernoulli(1.0);
  TeamEnv lossy({test::model_of(test::open_room(10, 8))}, e);
  e.clear_comm();
  TeamEnv perfect({test::model_of(test::open_room(10, 8))}, e);
  lossy.reset(1);
  perfect.reset(1);
  Action a[2] = {Action::kPlusX, Action::kMinusX};
  for (int t = 0; t < 3 && !lossy.last().done; ++t) {
    ASSERT_TRUE(lossy.step(a).is_ok());
    ASSERT_TRUE(perfect.step(a).is_ok());
  }
  bool perfect_has_other = false;
  for (size_t i = 108; i < 208; ++i) {
    EXPECT_EQ(lossy.state(0)[i], 0.0f);
    perfect_has_other = perfect_has_other || perfect.state(0)[i] != 0.0f;
  }
  EXPECT_TRUE(perfect_has_other);
  EXPECT_EQ(lossy.comm(0).loss().delivered_count(1, 0), 0u);
  EXPECT_GT(lossy.comm(0).loss().decided(1, 0), 0u);
}

TEST(TeamEnv, WithLineOfSightRobotsOnEitherSideOfAWallDoNotHearEachOther) {
  // Given two rooms joined by a door at the top, robots in different rooms below the door
  const std::string map =
      "###########\n"
      "#....#....#\n"
      "#.........#\n"
      "#....#....#\n"
      "#....#....#\n"
      "###########\n";
  auto e = test::default_experiment(2);
  e.mutable_comm()->set_line_of_sight(true);
  e.mutable_world()->set_exploration_radius_m(0.2);  // the episode must not end by success
  e.mutable_world()->set_success_rate(1.0);
  TeamEnv env({test::model_of(map, 3.5, 0.2)}, e);
  const Cell starts[2] = {{2, 1}, {8, 1}};  // row 1 from the bottom: the wall is between them
  ASSERT_TRUE(env.reset(1, 0, starts).is_ok());
  EXPECT_FALSE(env.world().line_of_sight(0, 1));
  EXPECT_FALSE(env.world().line_of_sight(1, 0));
  EXPECT_TRUE(env.world().line_of_sight(0, 0));
  EXPECT_EQ(env.world().in_sight_mask(0), 1u);
  const Action stay[2] = {Action::kStay, Action::kStay};
  ASSERT_TRUE(env.step(stay).is_ok());
  // then nothing is delivered; and once both stand in the door's row, they hear each other.
  EXPECT_EQ(env.comm(0).loss().delivered_count(1, 0), 0u);
  EXPECT_GT(env.comm(0).loss().decided(1, 0), 0u);
  const Action up[2] = {Action::kPlusY, Action::kPlusY};
  for (int t = 0; t < 2; ++t) ASSERT_TRUE(env.step(up).is_ok());
  EXPECT_EQ(env.world().cell(0).y, 3);
  EXPECT_TRUE(env.world().line_of_sight(0, 1));
  EXPECT_EQ(env.world().in_sight_mask(1), 3u);
  EXPECT_GT(env.comm(0).loss().delivered_count(1, 0), 0u);
}

}  // namespace
}  // namespace mapless
