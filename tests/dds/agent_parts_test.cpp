// The plain pieces of the agent process, without participants: rollout collection and the choice
// of policy updates.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/dds/policy_versions.hpp"
#include "mapless/dds/rollout_builder.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/dds/map_wire.hpp"
#include "mapless/dds/seen_wire.hpp"

namespace mapless::dds {
namespace {

// The simulator's feedback for the step to `tick`, in which it applied `move` (255: the robot stayed).
msg::StepFeedback feedback(std::uint32_t episode, std::uint64_t tick, float reward, std::uint8_t move, bool done = false,
                           bool truncated = false) {
  msg::StepFeedback f;
  f.move(move);
  f.episode(episode);
  f.tick(tick);
  f.reward(reward);
  f.done(done);
  f.truncated(truncated);
  return f;
}

const std::vector<float> kState = {1.f, 2.f, 3.f};
const std::array<float, 5> kTeam = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f};
const std::array<float, 5> kNextTeam = {0.6f, 0.7f, 0.8f, 0.9f, 1.0f};

TEST(RolloutBuilder, GivenATransitionWhenTheNextTicksFeedbackArrivesThenItIsCompleted) {
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 2, 0b1011, -0.7f, 4, 10), 0u);
  EXPECT_TRUE(b.awaiting_feedback());
  EXPECT_EQ(b.offer_feedback(feedback(4, 10, 9.f, 2)), 0u);  // the same tick's: not this transition's
  EXPECT_TRUE(b.awaiting_feedback());
  EXPECT_TRUE(b.current().rewards().empty());
  EXPECT_EQ(b.offer_feedback(feedback(4, 11, 1.5f, 2)), 0u);
  EXPECT_FALSE(b.awaiting_feedback());
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b.current().states(), kState);
  EXPECT_EQ(b.current().actions()[0], 2);
  EXPECT_EQ(b.current().masks()[0], 0b1011);
  EXPECT_FLOAT_EQ(b.current().logprobs()[0], -0.7f);
  EXPECT_EQ(b.current().rewards(), std::vector<float>{1.5f});
  EXPECT_EQ(b.current().dones(), std::vector<std::uint8_t>{0});
}

TEST(RolloutBuilder, FeedbackThatCameFirstCompletesTheTransitionRecordedLate) {
  RolloutBuilder b;
  EXPECT_EQ(b.offer_feedback(feedback(0, 6, 2.f, 1, true)), 0u);  // in before the transition is recorded
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 5), 0u);
  EXPECT_FALSE(b.awaiting_feedback());
  EXPECT_EQ(b.current().dones(), std::vector<std::uint8_t>{1});
  // Used once: the next transition waits for its own.
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 6), 0u);
  EXPECT_TRUE(b.awaiting_feedback());
}

TEST(RolloutBuilder, ATransitionWhoseMoveTheSimulatorDidNotApplyIsDropped) {
  // Given a transition waiting for its feedback, when the feedback says the robot stayed (its
  // action came after the deadline) or made another move, then the transition is dropped, not
  // completed with another move's reward; the one before it stays.
  for (const std::uint8_t applied : {std::uint8_t{255}, std::uint8_t{0}}) {
    RolloutBuilder b;
    EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 0), 0u);
    EXPECT_EQ(b.offer_feedback(feedback(0, 1, 1.f, 2)), 0u);
    const std::vector<float> second = {4.f, 5.f, 6.f};
    EXPECT_EQ(b.record(second, kTeam, 3, 0xf, -2.f, 0, 1), 0u);
    EXPECT_EQ(b.offer_feedback(feedback(0, 2, 7.f, applied)), 1u) << int{applied};
    EXPECT_FALSE(b.awaiting_feedback());
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b.current().states(), kState);
    EXPECT_EQ(b.current().rewards(), std::vector<float>{1.f});
    EXPECT_EQ(b.current().team_states().size(), kTeam.size());
  }
  // And when that feedback was in before the late transition was recorded, record() drops it.
  RolloutBuilder b;
  EXPECT_EQ(b.offer_feedback(feedback(0, 6, 2.f, 255)), 0u);
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 5), 1u);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_FALSE(b.awaiting_feedback());
}

TEST(RolloutBuilder, AnEpisodeWhoseLastTransitionWasDroppedEndsInACut) {
  // Given a kept transition of episode 0 and the one after it dropped (the robot stayed: its action
  // came late, and that step ended the episode), when the next transition recorded is of episode
  // 1, then the kept one is marked as a cut (2, bootstrapped by the trainer) rather than running on
  // into episode 1; a drop within an episode marks nothing.
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 7), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 8, 0.5f, 1)), 0u);
  EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 8), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 9, 0.5f, 255)), 1u);  // dropped within episode 0
  EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 9), 0u);
  EXPECT_EQ(b.current().dones(), std::vector<std::uint8_t>{0});
  EXPECT_EQ(b.offer_feedback(feedback(0, 10, 9.f, 255, true)), 1u);  // the step that ended it, dropped
  EXPECT_EQ(b.record(kState, kTeam, 3, 0xf, -1.f, 1, 0), 0u);
  EXPECT_EQ(b.current().dones(), std::vector<std::uint8_t>{2});
  // An episode that ended in a kept transition needs no mark.
  EXPECT_EQ(b.offer_feedback(feedback(1, 1, 0.f, 3, true)), 0u);
  EXPECT_EQ(b.record(kState, kTeam, 3, 0xf, -1.f, 2, 0), 0u);
  EXPECT_EQ(b.current().dones(), (std::vector<std::uint8_t>{2, 1}));
}

TEST(RolloutBuilder, ADroppedTransitionAfterAZeroedCorePassesTheZeroingOn) {
  // Given a recurrent actor's first transition of an episode (its core zeroed before it), when it
  // is dropped, then the next transition recorded is the one after the zeroing, as the trainer
  // must replay it; a drop of a transition without one passes nothing on.
  const std::vector<float> zero = {0.f, 0.f};
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 0, 1, zero), 0u);
  EXPECT_EQ(b.drop_pending(), 1u);
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 1, 0, zero), 0u);
  EXPECT_EQ(b.current().starts(), std::vector<std::uint8_t>{1});
  EXPECT_EQ(b.offer_feedback(feedback(0, 2, 0.5f, 1)), 0u);
  EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 2), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 3, 0.5f, 255)), 1u);
  EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 3), 0u);
  EXPECT_EQ(b.current().starts(), (std::vector<std::uint8_t>{1, 0}));
}

TEST(RolloutBuilder, ACutByTheStepLimitIsMarkedForBootstrapping) {
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 0, 0xf, -1.f, 1, 999), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(1, 1000, 0.f, 0, true, true)), 0u);
  EXPECT_EQ(b.current().dones(), std::vector<std::uint8_t>{2});
}

TEST(RolloutBuilder, FeedbackComesWithTheNextTickOrTheNextEpisodesFirst) {
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 0, 0xf, -1.f, 3, 7), 0u);
  EXPECT_TRUE(b.feedback_comes_with(3, 8));
  EXPECT_TRUE(b.feedback_comes_with(4, 0));
  EXPECT_FALSE(b.feedback_comes_with(3, 9));
  EXPECT_FALSE(b.feedback_comes_with(4, 1));
  EXPECT_FALSE(b.feedback_comes_with(3, 7));
}

TEST(RolloutBuilder, DroppingThePendingTransitionOrAll) {
  RolloutBuilder b;
  EXPECT_EQ(b.record(kState, kTeam, 0, 0xf, -1.f, 0, 0), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 1, 1.f, 0)), 0u);
  const std::vector<float> second = {4.f, 5.f, 6.f};
  EXPECT_EQ(b.record(second, kTeam, 3, 0xf, -2.f, 0, 1), 0u);
  EXPECT_EQ(b.drop_pending(), 1u);
  EXPECT_FALSE(b.awaiting_feedback());
  EXPECT_EQ(b.size(), 1u);
  EXPECT_EQ(b.current().states(), kState);  // the second state went with its transition
  EXPECT_EQ(b.current().team_states().size(), kTeam.size());  // and its team state
  EXPECT_EQ(b.drop_pending(), 0u);  // nothing waits
  EXPECT_EQ(b.record(kState, kTeam, 0, 0xf, -1.f, 0, 2), 0u);
  EXPECT_EQ(b.drop_all(), 2u);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_FALSE(b.awaiting_feedback());
  EXPECT_TRUE(b.current().states().empty());
  EXPECT_TRUE(b.current().rewards().empty());
}

TEST(RolloutBuilder, FinishNumbersTheRolloutKeepsItAndStartsAfresh) {
  RolloutBuilder b;
  EXPECT_EQ(b.last_sent(), nullptr);
  for (std::uint64_t t = 0; t < 2; ++t) {
    EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, t), 0u);
    EXPECT_EQ(b.offer_feedback(feedback(0, t + 1, 0.5f, 1)), 0u);
  }
  const std::vector<float> next = {7.f, 8.f, 9.f};
  const auto& ro = b.finish(3, 1, 12, next, kNextTeam);
  EXPECT_EQ(ro.env_id(), 3);
  EXPECT_EQ(ro.robot_id(), 1);
  EXPECT_EQ(ro.seq(), 0u);
  EXPECT_EQ(ro.policy_version(), 12u);
  EXPECT_EQ(ro.state_size(), 3);
  EXPECT_EQ(ro.steps(), 2u);
  EXPECT_EQ(ro.next_state(), next);
  // The team's state of each transition's scan, and of the next state's, for a centralised critic.
  EXPECT_EQ(ro.team_states(), (std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.1f, 0.2f, 0.3f, 0.4f, 0.5f}));
  EXPECT_TRUE(std::equal(kNextTeam.begin(), kNextTeam.end(), ro.next_team_state().begin()));
  EXPECT_EQ(ro.actions().size(), 2u);
  ASSERT_NE(b.last_sent(), nullptr);
  EXPECT_EQ(b.last_sent()->steps(), 2u);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.rollouts_finished(), 1u);
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 2), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 3, 0.5f, 1)), 0u);
  EXPECT_EQ(b.finish(3, 1, 13, next, kNextTeam).seq(), 1u);
  EXPECT_EQ(b.last_sent()->steps(), 1u);
  b.forget_sent();
  EXPECT_EQ(b.last_sent(), nullptr);
}

TEST(RolloutBuilder, KeepsTheLastTwoRolloutsToSendAgainByRound) {
  // With policy lag the trainer may still wait for the rollout sent before the last.
  RolloutBuilder b;
  const std::vector<float> next = {7.f, 8.f, 9.f};
  for (std::uint32_t round = 4; round < 7; ++round) {
    EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, round), 0u);
    EXPECT_EQ(b.offer_feedback(feedback(0, round + 1, 0.5f, 1)), 0u);
    b.finish(3, 1, round, next, kNextTeam);
  }
  EXPECT_EQ(b.sent_for(4), nullptr) << "only two are kept";
  ASSERT_NE(b.sent_for(5), nullptr);
  EXPECT_EQ(b.sent_for(5)->policy_version(), 5u);
  EXPECT_EQ(b.sent_for(5)->seq(), 1u);
  ASSERT_NE(b.sent_for(6), nullptr);
  EXPECT_EQ(b.sent_for(6)->seq(), 2u);
  EXPECT_EQ(b.last_sent(), b.sent_for(6));
  b.forget_sent();
  EXPECT_EQ(b.sent_for(5), nullptr);
  EXPECT_EQ(b.sent_for(6), nullptr);
}

TEST(RolloutBuilder, ARecurrentRolloutKeepsItsFirstCoreStateAndItsStarts) {
  // Given a recurrent actor's transitions, the rollout's core_h0 is the state before its first
  // decision (a dropped first transition gives way to the next one's, and passes its zeroing on),
  // and starts has one flag per kept transition.
  RolloutBuilder b;
  const std::vector<float> h_first = {0.5f, -0.5f}, h_second = {0.25f, 0.75f}, h_third = {1.f, 1.f};
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 0, 1, h_first), 0u);
  EXPECT_EQ(b.drop_pending(), 1u);
  EXPECT_EQ(b.record(kState, kTeam, 1, 0xf, -1.f, 0, 1, 0, h_second), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 2, 0.5f, 1)), 0u);
  EXPECT_EQ(b.record(kState, kTeam, 2, 0xf, -1.f, 0, 2, 1, h_third), 0u);
  EXPECT_EQ(b.offer_feedback(feedback(0, 3, 0.5f, 2)), 0u);
  const std::vector<float> next = {7.f, 8.f, 9.f};
  const auto& ro = b.finish(0, 0, 0, next, kNextTeam);
  EXPECT_EQ(ro.core_h0(), h_second);
  EXPECT_EQ(ro.starts(), (std::vector<std::uint8_t>{1, 1}));
  EXPECT_TRUE(b.current().core_h0().empty());
  EXPECT_TRUE(b.current().starts().empty());
}

TEST(PolicyVersions, VersionsGrowWithinASessionAndANewSessionIsTakenWhateverItsNumber) {
  using V = PolicyVersions::Verdict;
  PolicyVersions p;
  EXPECT_EQ(p.version(), -1);
  EXPECT_EQ(p.offer(7, 0), V::kTake);  // the first update, version 0
  EXPECT_EQ(p.version(), 0);
  EXPECT_EQ(p.offer(7, 0), V::kRepeat);
  EXPECT_EQ(p.offer(7, 3), V::kTake);
  EXPECT_EQ(p.offer(7, 2), V::kStale);
  EXPECT_EQ(p.version(), 3);
  EXPECT_EQ(p.offer(9, 1), V::kNewSession);  // a restarted trainer resumed at version 1
  EXPECT_EQ(p.version(), 1);
  EXPECT_EQ(p.offer(9, 1), V::kRepeat);
  EXPECT_EQ(p.offer(7, 4), V::kNewSession);  // sessions are told apart by id, not by order
}

// A scan in a corridor along x, walls 0.5 m either side: openings along +x and -x.
LaserScan corridor_scan() {
  LaserScan s;
  for (int b = 0; b < kNumBeams; ++b) {
    const double sn = std::abs(std::sin(b * std::acos(-1.0) / 180.0));
    s[static_cast<size_t>(b)] = sn < 1e-9 ? 3.5f : static_cast<float>(std::min(3.5, 0.5 / sn));
  }
  return s;
}

TEST(MapWire, AFrontierRobotsMessageUnpacksToTheSameUpdatesAndKeyframe) {
  // Given a message of three updates and a keyframe of 4 x 3 + 1 cells (not a multiple of 4)
  MapMessage m;
  for (int k = 0; k < 3; ++k) {
    auto u = std::make_shared<MapUpdate>();
    u->tick = 10 + k;
    u->x_m = static_cast<float>(1.3 + k);
    u->y_m = static_cast<float>(-0.7 * k);
    for (int b = 0; b < kNumBeams; ++b) u->scan[static_cast<size_t>(b)] = 0.01f * static_cast<float>(b + k);
    m.updates.push_back(u);
  }
  auto states = std::make_shared<std::vector<std::uint8_t>>();
  for (int i = 0; i < 13; ++i) states->push_back(static_cast<std::uint8_t>((i * 7) % 3));
  m.keyframe = states;
  // When it is packed into a sample and read back
  mapless::msg::MapUpdates sample;
  sample.env_id(0);
  sample.robot_id(1);
  sample.tick(12);
  pack_map(m, sample);
  const MapMessage back = unpack_map(sample);
  // Then every tick, pose, range and cell is the same, the keyframe in 2 bits a cell
  EXPECT_EQ(sample.keyframe().size(), 4u);
  ASSERT_EQ(back.updates.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.updates[k]->tick, m.updates[k]->tick);
    EXPECT_EQ(back.updates[k]->x_m, m.updates[k]->x_m);
    EXPECT_EQ(back.updates[k]->y_m, m.updates[k]->y_m);
    EXPECT_EQ(back.updates[k]->scan, m.updates[k]->scan);
  }
  ASSERT_TRUE(back.keyframe);
  EXPECT_EQ(*back.keyframe, *states);
  // and a sample the robot could have sent passes the receiver's check, for its grid only
  SampleLimits l;
  l.robots = 2;
  l.max_tick = 100;
  EXPECT_EQ(check(sample, l, 3, 13), SampleFault::kNone);
  EXPECT_EQ(check(sample, l, 3, 14), SampleFault::kSize);   // another grid
  EXPECT_EQ(check(sample, l, 2, 13), SampleFault::kSize);   // more history than the experiment sends
  mapless::msg::MapUpdates bad = sample;
  bad.keyframe()[3] = 0xFF;  // a cell of state 3 (the padding is cells 13 to 15)
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kValue);
  bad = sample;
  bad.keyframe().pop_back();
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kInconsistent);
  bad = sample;
  bad.scans()[1].tick(10);  // not after the one before
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kInconsistent);
  bad = sample;
  bad.scans()[2].tick(13);  // after the sample's own tick
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kInconsistent);
  bad = sample;
  bad.scans()[0].ranges_m()[5] = std::nanf("");
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kNonFinite);
  bad = sample;
  bad.scans()[0].ranges_m()[5] = -1.0f;
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kValue);
  bad = sample;
  bad.scans()[0].y_m(std::numeric_limits<float>::infinity());
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kNonFinite);
  bad = sample;
  bad.robot_id(2);
  EXPECT_EQ(check(bad, l, 3, 13), SampleFault::kRobotId);
}

TEST(SeenWire, AMemoryPackedIntoATrajectoryUnpacksToTheSameMessage) {
  // Given a memory with viewpoints and openings at positions off the wire's 2.5 cm steps
  config::ExplorationConfig x;
  x.mutable_seen()->set_viewpoints(8);
  x.mutable_seen()->set_broadcast_viewpoints(3);
  SeenMemory memory(x.seen(), 2.0);
  const LaserScan scan = corridor_scan();
  for (int i = 0; i < 6; ++i) memory.observe(scan, {0.1234f + 1.7f * static_cast<float>(i), -0.0371f});
  ASSERT_GE(memory.viewpoint_count(), 4);
  ASSERT_GE(memory.openings().size(), 1u);
  std::vector<float> message(static_cast<size_t>(memory.message_size()));
  std::vector<float> back(message.size(), -1.0f);
  for (int turn = 0; turn < 3; ++turn) {
    memory.write_message(message);
    // When it is packed into a trajectory sample and unpacked
    msg::Trajectory t;
    t.values_m().assign(10, 0.0f);
    t.seen().resize(1);
    pack_seen(memory, message, t.seen()[0]);
    SampleLimits limits;
    limits.trajectory_values = 10;
    limit_seen(limits, x);
    ASSERT_EQ(check(t, limits), SampleFault::kNone);
    unpack_seen(memory, t.seen()[0], back);
    // Then the numbers are those of the message, one for one, and its size is what the memory
    // says it sends: 3 viewpoints of 4 + 24 bytes, the openings of 8
    EXPECT_EQ(back, message) << "turn " << turn;
    EXPECT_EQ(t.seen()[0].viewpoint_xy().size(), 6u);
    EXPECT_EQ(t.seen()[0].opening_xy().size(), 4 * static_cast<size_t>(message[1 + 3 * 26]));
  }
  EXPECT_EQ(memory.message_bytes(), 4 + 3 * (4 + 24) + 32 * 8);
}

TEST(SeenWire, TheHandMadeExplorersFullMessageFitsInTwoKilobytes) {
  // Given the hand-made explorer's default memory, all of a message's slots used (48 viewpoints of
  // 24 sectors, 32 openings), beside a trajectory of 50 points
  config::Experiment e;
  e.mutable_exploration()->set_trajectory_points(50);
  prepare_openings_experiment(e);
  SeenMemory memory(e.exploration().seen(), 2.0);
  const int b = memory.broadcast_capacity(), s = memory.sectors(), m = memory.opening_capacity();
  std::vector<float> message(static_cast<size_t>(memory.message_size()), 0.0f);
  message[0] = static_cast<float>(b);
  message[1 + static_cast<size_t>(b) * static_cast<size_t>(2 + s)] = static_cast<float>(m);
  msg::Trajectory t;
  t.values_m().assign(100, 1.0f);
  t.seen().resize(1);
  pack_seen(memory, message, t.seen()[0]);
  // Then the serialized sample is at most 2 KB
  const size_t bytes = msg::Trajectory::getCdrSerializedSize(t);
  EXPECT_EQ(t.seen()[0].viewpoint_ranges().size(), 48u * 24u);
  EXPECT_EQ(t.seen()[0].opening_xy().size(), 32u * 4u);
  EXPECT_LE(bytes, 2048u) << "a full message serializes to " << bytes << " bytes";
}

TEST(SeenWire, AnAgentRefusesAMemoryTheSampleCannotCarry) {
  config::ExplorationConfig x;
  x.mutable_seen()->set_viewpoints(128);
  EXPECT_THROW(check_seen_fits(x, "e.pbtxt"), BuildError);
  x.mutable_seen()->set_broadcast_viewpoints(64);
  EXPECT_NO_THROW(check_seen_fits(x, "e.pbtxt"));
  x.mutable_seen()->set_sectors(72);
  try {
    check_seen_fits(x, "e.pbtxt");
    FAIL() << "72 sectors fit no sample";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("e.pbtxt: exploration.seen.sectors = 72"), std::string::npos) << e.what();
  }
  x.mutable_seen()->set_sectors(24);
  x.mutable_seen()->set_openings(65);
  EXPECT_THROW(check_seen_fits(x, "e.pbtxt"), BuildError);
}

}  // namespace
}  // namespace mapless::dds
