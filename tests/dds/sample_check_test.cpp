#include "mapless/dds/sample_check.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace mapless::dds {
namespace {

namespace gen = mapless::msg;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

SampleLimits limits() {
  SampleLimits l;
  l.robots = 2;
  l.envs = 3;
  l.trajectory_values = 10;
  l.max_tick = 100;
  l.max_episodes_ahead = 1000;
  return l;
}

gen::Rollout good_rollout(int state_size, int steps) {
  gen::Rollout r;
  r.robot_id(1);
  r.env_id(2);
  r.state_size(static_cast<std::uint16_t>(state_size));
  r.steps(static_cast<std::uint32_t>(steps));
  r.states(std::vector<float>(static_cast<size_t>(state_size * steps), 0.5f));
  r.actions(std::vector<std::uint8_t>(static_cast<size_t>(steps), 3));
  r.masks(std::vector<std::uint8_t>(static_cast<size_t>(steps), 15));
  r.logprobs(std::vector<float>(static_cast<size_t>(steps), -1.0f));
  r.rewards(std::vector<float>(static_cast<size_t>(steps), 0.1f));
  r.dones(std::vector<std::uint8_t>(static_cast<size_t>(steps), 0));
  r.next_state(std::vector<float>(static_cast<size_t>(state_size), 0.0f));
  r.team_states(std::vector<float>(static_cast<size_t>(steps * gen::kTeamState), 0.25f));
  r.starts(std::vector<std::uint8_t>(static_cast<size_t>(steps), 0));
  return r;
}

gen::Action action_of(int robot, int env) {
  gen::Action a;
  a.robot_id(static_cast<std::uint16_t>(robot));
  a.env_id(static_cast<std::uint16_t>(env));
  return a;
}

TEST(SampleCheck, BatchHoldsEachEnvOfItsPartOnceForItsRobot) {
  SampleLimits l = limits();
  gen::ActionBatch b;
  b.robot_id(1);
  b.actions({action_of(1, 0), action_of(1, 2), action_of(1, 1)});
  EXPECT_EQ(check(b, l), SampleFault::kNone);
  b.actions({});
  EXPECT_EQ(check(b, l), SampleFault::kSize);  // empty
  b.actions({action_of(1, 0), action_of(1, 0)});
  EXPECT_EQ(check(b, l), SampleFault::kInconsistent);  // an env twice
  b.actions({action_of(0, 0)});
  EXPECT_EQ(check(b, l), SampleFault::kRobotId);  // another robot's element
  b.actions({action_of(1, 3)});
  EXPECT_EQ(check(b, l), SampleFault::kEnvId);  // beyond the experiment's envs
  b.robot_id(2);
  b.actions({action_of(2, 0)});
  EXPECT_EQ(check(b, l), SampleFault::kRobotId);  // a robot the experiment has not
  // Parts: envs 64..127 travel in part 1; an element of part 0 in it, or part 1 of 3 envs, is refused.
  l.envs = 100;
  gen::LaserScanBatch s;
  s.robot_id(0);
  s.part(1);
  gen::LaserScan e;
  e.robot_id(0);
  e.env_id(70);
  s.scans({e});
  EXPECT_EQ(check(s, l), SampleFault::kNone);
  e.env_id(3);
  s.scans({e});
  EXPECT_EQ(check(s, l), SampleFault::kEnvId);
  l.envs = 3;
  e.env_id(70);
  s.scans({e});
  EXPECT_EQ(check(s, l), SampleFault::kEnvId);
  EXPECT_EQ(batch_part(63), 0);
  EXPECT_EQ(batch_part(64), 1);
  EXPECT_EQ(batch_parts(64), 1);
  EXPECT_EQ(batch_parts(65), 2);
}

TEST(SampleCheck, BatchOfMoreThanItsBoundIsRefused) {
  SampleLimits l = limits();
  l.envs = 1024;
  gen::TrajectoryBatch b;
  b.robot_id(0);
  std::vector<gen::Trajectory> many(static_cast<size_t>(gen::kBatchEnvs) + 1);
  for (size_t i = 0; i < many.size(); ++i) many[i].env_id(static_cast<std::uint16_t>(i % gen::kBatchEnvs));
  b.trajectories(many);
  EXPECT_EQ(check(b, l), SampleFault::kSize);
}

TEST(SampleCheck, ScanBatchCarriesFeedbackCheckedLikeItsScans) {
  SampleLimits l = limits();
  gen::LaserScanBatch b;
  b.robot_id(1);
  EXPECT_EQ(check(b, l), SampleFault::kSize);  // neither scans nor feedback
  gen::StepFeedback f;
  f.robot_id(1);
  f.env_id(2);
  b.feedback({f});
  EXPECT_EQ(check(b, l), SampleFault::kNone);  // feedback alone: the step that ended an episode
  gen::LaserScan scan;
  scan.robot_id(1);
  scan.env_id(2);
  b.scans({scan});
  EXPECT_EQ(check(b, l), SampleFault::kNone);  // a scan and the feedback of the step to it, same env
  b.feedback({f, f});
  EXPECT_EQ(check(b, l), SampleFault::kInconsistent);  // one env's feedback twice
  f.robot_id(0);
  b.feedback({f});
  EXPECT_EQ(check(b, l), SampleFault::kRobotId);  // another robot's feedback
  f.robot_id(1);
  f.env_id(3);
  b.feedback({f});
  EXPECT_EQ(check(b, l), SampleFault::kEnvId);  // beyond the experiment's envs
  l.envs = 1024;
  f.env_id(0);
  std::vector<gen::StepFeedback> many(static_cast<size_t>(gen::kBatchEnvs) + 1, f);
  for (size_t i = 0; i < many.size(); ++i) many[i].env_id(static_cast<std::uint16_t>(i % gen::kBatchEnvs));
  b.feedback(many);
  EXPECT_EQ(check(b, l), SampleFault::kSize);
}

TEST(SampleCheck, ScanIdsAndRanges) {
  gen::LaserScan s;
  s.ranges_m().fill(2.0f);
  s.env_id(2);
  s.robot_id(1);
  EXPECT_EQ(check(s, limits()), SampleFault::kNone);
  s.env_id(3);
  EXPECT_EQ(check(s, limits()), SampleFault::kEnvId);
  s.env_id(0);
  s.robot_id(2);
  EXPECT_EQ(check(s, limits()), SampleFault::kRobotId);
  s.robot_id(0);
  s.ranges_m()[359] = kNaN;
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  s.ranges_m()[359] = kInf;
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  s.ranges_m()[359] = -0.1f;
  EXPECT_EQ(check(s, limits()), SampleFault::kValue);
}

TEST(SampleCheck, ScanPoseMustBeFinite) {
  // The scan carries the pose it was taken from; the agent steps its trajectory with it.
  gen::LaserScan s;
  s.ranges_m().fill(2.0f);
  s.x_m(-3.0);
  s.theta_rad(7.0);
  EXPECT_EQ(check(s, limits()), SampleFault::kNone);
  s.y_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  s.y_m(0.0);
  s.theta_rad(std::numeric_limits<double>::infinity());
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  // So does the team's state it passes on to the trainer.
  s.theta_rad(0.0);
  s.team_state()[2] = kInf;
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
}

TEST(SampleCheck, PoseCoordinatesMustBeFinite) {
  gen::Pose p;
  EXPECT_EQ(check(p, limits()), SampleFault::kNone);
  p.theta_rad(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(check(p, limits()), SampleFault::kNonFinite);
}

TEST(SampleCheck, TrajectorySizeAndValues) {
  gen::Trajectory t;
  t.values_m().assign(10, 0.0f);
  EXPECT_EQ(check(t, limits()), SampleFault::kNone);
  t.values_m().assign(12, 0.0f);
  EXPECT_EQ(check(t, limits()), SampleFault::kSize) << "not the experiment's size";
  t.values_m().assign(9, 0.0f);
  EXPECT_EQ(check(t, limits()), SampleFault::kSize) << "half a point";
  SampleLimits any = limits();
  any.trajectory_values = 0;
  t.values_m().assign(200, 0.0f);
  EXPECT_EQ(check(t, any), SampleFault::kSize) << "beyond the wire's bound, whatever the experiment";
  t.values_m().assign(10, 0.0f);
  t.values_m()[9] = kNaN;
  EXPECT_EQ(check(t, limits()), SampleFault::kNonFinite);
  t.values_m()[9] = 0.0f;
  EXPECT_EQ(check(t, limits()), SampleFault::kNone);
  t.tick(101);
  EXPECT_EQ(check(t, limits()), SampleFault::kFuture) << "beyond any episode (max_tick 100)";
}

// A trajectory sample that carries a memory of `viewpoints` viewpoints of `sectors` sectors and
// `openings` openings.
gen::Trajectory with_memory(int sectors, int viewpoints, int openings) {
  gen::Trajectory t;
  t.values_m().assign(10, 0.0f);
  gen::SeenMemory m;
  m.sectors(static_cast<std::uint8_t>(sectors));
  m.viewpoint_xy(std::vector<std::int16_t>(2 * static_cast<size_t>(viewpoints), 40));
  m.viewpoint_ranges(std::vector<std::uint8_t>(static_cast<size_t>(viewpoints * sectors), 200));
  m.opening_xy(std::vector<std::int16_t>(4 * static_cast<size_t>(openings), -8));
  t.seen({m});
  return t;
}

TEST(SampleCheck, TrajectoryCarriesTheExperimentsMemoryOfWhatWasSeen) {
  SampleLimits l = limits();
  config::ExplorationConfig x;
  x.mutable_seen()->set_viewpoints(16);
  x.mutable_seen()->set_broadcast_viewpoints(4);
  x.mutable_seen()->set_openings(2);
  limit_seen(l, x);  // 24 sectors (the default), 4 viewpoints a message, 2 openings
  EXPECT_EQ(check(with_memory(24, 4, 2), l), SampleFault::kNone);
  EXPECT_EQ(check(with_memory(24, 0, 0), l), SampleFault::kNone) << "nothing seen yet";
  gen::Trajectory none;
  none.values_m().assign(10, 0.0f);
  EXPECT_EQ(check(none, l), SampleFault::kInconsistent) << "the experiment keeps a memory: it must come";
  EXPECT_EQ(check(with_memory(12, 2, 0), l), SampleFault::kSize) << "another number of sectors";
  EXPECT_EQ(check(with_memory(7, 2, 0), l), SampleFault::kValue) << "no divisor of 360";
  EXPECT_EQ(check(with_memory(72, 1, 0), l), SampleFault::kValue) << "more sectors than the wire's bound";
  EXPECT_EQ(check(with_memory(24, 5, 0), l), SampleFault::kSize) << "more viewpoints than a message sends";
  EXPECT_EQ(check(with_memory(24, 1, 3), l), SampleFault::kSize) << "more openings than the memory holds";
  gen::Trajectory odd = with_memory(24, 2, 0);
  odd.seen()[0].viewpoint_xy().pop_back();
  EXPECT_EQ(check(odd, l), SampleFault::kInconsistent) << "half a position";
  gen::Trajectory short_ranges = with_memory(24, 2, 0);
  short_ranges.seen()[0].viewpoint_ranges().pop_back();
  EXPECT_EQ(check(short_ranges, l), SampleFault::kInconsistent) << "a range missing";
  gen::Trajectory short_opening = with_memory(24, 2, 2);
  short_opening.seen()[0].opening_xy().pop_back();
  EXPECT_EQ(check(short_opening, l), SampleFault::kInconsistent) << "an opening's anchor half missing";
  // An experiment without a memory takes none.
  SampleLimits without = limits();
  limit_seen(without, config::ExplorationConfig());
  EXPECT_EQ(check(none, without), SampleFault::kNone);
  EXPECT_EQ(check(with_memory(24, 1, 0), without), SampleFault::kInconsistent);
}

TEST(SampleCheck, ActionMustBeAMove) {
  gen::Action a;
  for (std::uint8_t m = 0; m < 4; ++m) {
    a.move(m);
    EXPECT_EQ(check(a, limits()), SampleFault::kNone);
  }
  a.move(4);
  EXPECT_EQ(check(a, limits()), SampleFault::kValue);
  a.move(255);
  EXPECT_EQ(check(a, limits()), SampleFault::kValue) << "kStay is the simulator's own, never sent";
}

TEST(SampleCheck, FeedbackRewardMustBeFinite) {
  gen::StepFeedback f;
  EXPECT_EQ(check(f, limits()), SampleFault::kNone);
  f.reward(-kInf);
  EXPECT_EQ(check(f, limits()), SampleFault::kNonFinite);
}

TEST(SampleCheck, FeedbackMoveIsAMoveOrAStayForWantOfOne) {
  gen::StepFeedback f;
  for (int m : {0, 1, 2, 3, 255}) {
    f.move(static_cast<std::uint8_t>(m));
    EXPECT_EQ(check(f, limits()), SampleFault::kNone) << m;
  }
  for (int m : {4, 7, 254}) {
    f.move(static_cast<std::uint8_t>(m));
    EXPECT_EQ(check(f, limits()), SampleFault::kValue) << m;
  }
}

TEST(SampleCheck, PolicyShapeAndWeights) {
  const std::vector<int> sizes{3, 2, 4};  // (3+1)*2 + (2+1)*4 = 20 parameters
  gen::PolicyUpdate u;
  u.robot_id(1);
  u.sizes({3, 2, 4});
  u.params(std::vector<float>(20, 0.1f));
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kNone);
  EXPECT_EQ(check(u, limits(), {}), SampleFault::kNone);
  u.params().pop_back();
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kSize);
  u.params().push_back(kNaN);
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kNonFinite);
  u.params().back() = 0.0f;
  u.sizes({3, 4, 2});
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kSize);
  u.robot_id(5);
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kRobotId);
}

TEST(SampleCheck, ARecurrentPolicyCarriesItsCore) {
  // Given an agent whose actor has a core of 6 parameters, a policy must bring exactly those, and
  // finite; a feedforward agent refuses a policy that brings a core.
  const std::vector<int> sizes{3, 2, 4};
  gen::PolicyUpdate u;
  u.robot_id(1);
  u.sizes({3, 2, 4});
  u.params(std::vector<float>(20, 0.1f));
  u.core_params(std::vector<float>(6, 0.2f));
  EXPECT_EQ(check(u, limits(), sizes, 6), SampleFault::kNone);
  EXPECT_EQ(check(u, limits(), sizes), SampleFault::kSize) << "a core for a feedforward actor";
  EXPECT_EQ(check(u, limits(), sizes, 7), SampleFault::kSize);
  u.core_params()[3] = kInf;
  EXPECT_EQ(check(u, limits(), sizes, 6), SampleFault::kNonFinite);
  EXPECT_EQ(check(u, limits(), {}), SampleFault::kNonFinite) << "the shape-free check looks at the core too";
}

TEST(SampleCheck, ARecurrentRolloutCarriesItsStartsAndCoreState) {
  // Given a rollout of a core of 2 states: its core state before step 0 must be 2 finite numbers,
  // its starts one per transition, each 0 or 1.
  auto r = good_rollout(3, 4);
  r.core_h0({0.5f, -0.5f});
  r.starts()[2] = 1;
  EXPECT_EQ(check(r, limits(), 3, 4, 2), SampleFault::kNone);
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kInconsistent) << "a core state for a feedforward actor";
  EXPECT_EQ(check(r, limits(), 3, 4, 3), SampleFault::kInconsistent);
  r.starts()[2] = 2;
  EXPECT_EQ(check(r, limits(), 3, 4, 2), SampleFault::kValue);
  r.starts()[2] = 1;
  r.starts().pop_back();
  EXPECT_EQ(check(r, limits(), 3, 4, 2), SampleFault::kInconsistent);
  r.starts().push_back(0);
  r.core_h0()[1] = kNaN;
  EXPECT_EQ(check(r, limits(), 3, 4, 2), SampleFault::kNonFinite);
}

TEST(SampleCheck, RolloutLengthsMustAgree) {
  EXPECT_EQ(check(good_rollout(3, 4), limits(), 3, 4), SampleFault::kNone);
  EXPECT_EQ(check(good_rollout(3, 4), limits(), 5, 4), SampleFault::kSize);
  EXPECT_EQ(check(good_rollout(3, 4), limits(), 3, 8), SampleFault::kSize);
  auto r = good_rollout(3, 4);
  r.states().pop_back();
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kInconsistent);
  r = good_rollout(3, 4);
  r.dones().push_back(0);
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kInconsistent);
  r = good_rollout(3, 4);
  r.next_state().clear();
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kInconsistent);
  r = good_rollout(3, 4);
  r.team_states().pop_back();
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kInconsistent) << "a team state per transition";
  r = good_rollout(3, 4);
  r.rewards()[2] = kNaN;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kNonFinite);
  r = good_rollout(3, 4);
  r.team_states()[1] = kNaN;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kNonFinite);
  r = good_rollout(3, 4);
  r.next_team_state()[4] = kNaN;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kNonFinite);
  r = good_rollout(3, 4);
  r.actions()[0] = 7;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kValue);
  r = good_rollout(3, 4);
  r.logprobs()[0] = 0.5f;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kValue) << "a log-probability above 0";
  r = good_rollout(3, 4);
  r.dones()[0] = 3;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kValue);
  r = good_rollout(3, 4);
  r.masks()[0] = 16;
  EXPECT_EQ(check(r, limits(), 3, 4), SampleFault::kValue);
}

TEST(SampleCheck, LinkFiguresMustAddUp) {
  gen::LinkStats s;
  s.robot_id(0);
  s.sender(1);
  s.sent(10);
  s.arrived(9);
  s.decided(9);
  s.let_through(7);
  EXPECT_EQ(check(s, limits()), SampleFault::kNone);
  s.sender(0);
  EXPECT_EQ(check(s, limits()), SampleFault::kRobotId) << "a link from a robot to itself";
  s.sender(2);
  EXPECT_EQ(check(s, limits()), SampleFault::kRobotId);
  s.sender(1);
  s.let_through(10);
  EXPECT_EQ(check(s, limits()), SampleFault::kInconsistent) << "more let through than decided";
  s.let_through(7);
  s.arrived(11);
  EXPECT_EQ(check(s, limits()), SampleFault::kInconsistent) << "more arrived than sent";
}

TEST(SampleCheck, EpisodeSummaryShapeAndValues) {
  gen::EpisodeSummary s;
  s.env_id(2);
  s.steps(50);
  s.exploration_rate(0.9f);
  s.path_length_m({1.0f, 2.0f});
  s.missed_deadlines({0, 0});
  EXPECT_EQ(check(s, limits()), SampleFault::kNone);
  s.env_id(3);
  EXPECT_EQ(check(s, limits()), SampleFault::kEnvId);
  s.env_id(0);
  s.path_length_m({1.0f});
  EXPECT_EQ(check(s, limits()), SampleFault::kSize) << "one path length per robot";
  s.path_length_m({1.0f, kInf});
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  s.path_length_m({1.0f, 2.0f});
  s.exploration_rate(kNaN);
  EXPECT_EQ(check(s, limits()), SampleFault::kNonFinite);
  s.exploration_rate(0.5f);
  s.steps(101);
  EXPECT_EQ(check(s, limits()), SampleFault::kFuture);
}

TEST(SampleCheck, TimeAgainstTheCurrentTick) {
  const auto l = limits();
  EXPECT_EQ(check_time(2, 10, 2, 10, l), SampleFault::kNone);
  EXPECT_EQ(check_time(2, 9, 2, 10, l), SampleFault::kStale);
  EXPECT_EQ(check_time(1, 500, 2, 10, l), SampleFault::kStale);
  EXPECT_EQ(check_time(2, 100, 2, 10, l), SampleFault::kNone) << "the episode's last tick";
  EXPECT_EQ(check_time(2, 101, 2, 10, l), SampleFault::kFuture) << "beyond the episode's length";
  EXPECT_EQ(check_time(3, 0, 2, 10, l), SampleFault::kNone) << "the next episode";
  EXPECT_EQ(check_time(900, 0, 2, 10, l), SampleFault::kNone) << "episodes of one env are not consecutive";
  EXPECT_EQ(check_time(1003, 0, 2, 10, l), SampleFault::kFuture);
  EXPECT_EQ(check_time(0xffffffffu, 0, 0xffffffffu - 1, 0, l), SampleFault::kNone) << "no overflow at the top";
}

TEST(SampleRejects, CountsByKindAndSummarises) {
  SampleRejects r("test");
  EXPECT_TRUE(r.ok(SampleTopic::kScan, SampleFault::kNone));
  EXPECT_EQ(r.total(), 0u);
  EXPECT_EQ(r.summary(), "");
  testing::internal::CaptureStderr();
  EXPECT_FALSE(r.ok(SampleTopic::kScan, SampleFault::kNonFinite, "beam 7"));
  EXPECT_FALSE(r.ok(SampleTopic::kScan, SampleFault::kNonFinite));
  EXPECT_FALSE(r.ok(SampleTopic::kAction, SampleFault::kValue));
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.count(SampleTopic::kScan, SampleFault::kNonFinite), 2u);
  EXPECT_EQ(r.total(), 3u);
  EXPECT_EQ(r.summary(), "scan/non-finite value: 2, action/value out of its domain: 1");
  // Logged once per kind: two lines for three samples.
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2) << log;
  EXPECT_NE(log.find("test: dropped a bad scan sample: non-finite value, beam 7"), std::string::npos) << log;
}

}  // namespace
}  // namespace mapless::dds
