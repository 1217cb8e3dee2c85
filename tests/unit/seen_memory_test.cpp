#include "mapless/agent/seen_memory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/common/status.hpp"

namespace mapless {
namespace {

constexpr double kRadiusM = 2.0;

config::SeenConfig memory_config(int viewpoints = 32) {
  config::SeenConfig c;
  c.set_viewpoints(viewpoints);
  return c;
}

// A scan whose every beam reads `range_m`.
LaserScan ring(float range_m) {
  LaserScan s;
  s.fill(range_m);
  return s;
}

// A scan in a corridor along x: walls 0.5 m either side, open along +x and -x (3.5 m: nothing).
LaserScan corridor() {
  LaserScan s;
  for (int b = 0; b < kNumBeams; ++b) {
    const double a = b * std::acos(-1.0) / 180.0;
    const double sn = std::abs(std::sin(a));
    s[static_cast<size_t>(b)] = sn < 1e-9 ? 3.5f : static_cast<float>(std::min(3.5, 0.5 / sn));
  }
  return s;
}

TEST(SeenMemory, APointIsSeenInsideAPolygonAndNotOutsideIt) {
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(ring(1.0f), {0.0f, 0.0f});  // a round room of 1 m radius
  EXPECT_TRUE(m.seen({0.5f, 0.0f}));
  EXPECT_TRUE(m.seen({0.0f, -0.9f}));
  EXPECT_FALSE(m.seen({1.5f, 0.0f})) << "behind the wall";
  SeenMemory open(memory_config(), kRadiusM);
  open.observe(ring(3.5f), {1.0f, 1.0f});  // open space: seen up to the radius
  EXPECT_TRUE(open.seen({2.9f, 1.0f}));
  EXPECT_FALSE(open.seen({3.3f, 1.0f})) << "past the 2 m radius";
}

TEST(SeenMemory, CompressionByMinimumHidesADoorAndAHigherQuantileShowsIt) {
  // Walls at 1 m, a door of 5 beams (0..4 degrees) through which the laser sees 3.5 m.
  LaserScan s = ring(1.0f);
  for (int b = 0; b <= 4; ++b) s[static_cast<size_t>(b)] = 3.5f;
  std::vector<std::uint8_t> out(24);
  SeenMemory by_min(memory_config(), kRadiusM);
  by_min.compress(s, out);
  EXPECT_EQ(out[0], 128) << "1 m of the 2 m radius: the door is hidden";
  EXPECT_EQ(out[1], 128);
  auto q = memory_config();
  q.set_sector_quantile(1.0);
  SeenMemory by_max(q, kRadiusM);
  by_max.compress(s, out);
  EXPECT_EQ(out[0], 255) << "the radius through the door";
  EXPECT_EQ(out[1], 128);
}

TEST(SeenMemory, KeepsAScanThatAddsAreaAndNotOneThatAddsNothing) {
  SeenMemory m(memory_config(), kRadiusM);
  EXPECT_TRUE(m.observe(ring(3.5f), {0.0f, 0.0f}));
  EXPECT_FALSE(m.observe(ring(3.5f), {0.0f, 0.0f})) << "the same place again";
  EXPECT_FALSE(m.observe(ring(3.5f), {0.2f, 0.0f})) << "one cell on: about 0.8 m^2 new, under min_gain_m2";
  EXPECT_TRUE(m.observe(ring(3.5f), {5.0f, 0.0f})) << "a new place";
  EXPECT_EQ(m.viewpoint_count(), 2);
}

TEST(SeenMemory, WhenFullTheViewpointTheOthersCoverMostIsDropped) {
  SeenMemory m(memory_config(2), kRadiusM);
  ASSERT_TRUE(m.observe(ring(0.5f), {0.0f, 0.0f}));  // A: a small room
  ASSERT_TRUE(m.observe(ring(3.5f), {0.3f, 0.0f}));  // B: open, covers all of A
  ASSERT_TRUE(m.observe(ring(3.5f), {6.0f, 0.0f}));  // C: a new place, memory full
  ASSERT_EQ(m.viewpoint_count(), 2);
  std::vector<Point2> kept = {m.viewpoint(0), m.viewpoint(1)};
  EXPECT_NE(kept[0], (Point2{0.0f, 0.0f}));
  EXPECT_NE(kept[1], (Point2{0.0f, 0.0f})) << "A, covered by B, went";
  EXPECT_TRUE(m.seen({0.0f, 0.4f})) << "what A saw is still seen, through B";
  EXPECT_FALSE(m.observe(ring(0.4f), {6.0f, 0.5f})) << "full, and it adds nothing: not kept";
}

TEST(SeenMemory, WhenFullTheFirstOfTheViewpointsCoveredWholeIsDroppedThenTheNext) {
  SeenMemory m(memory_config(3), kRadiusM);
  ASSERT_TRUE(m.observe(ring(0.5f), {0.0f, 0.0f}));  // A: a small room
  ASSERT_TRUE(m.observe(ring(0.5f), {1.0f, 0.0f}));  // B: another beside it
  ASSERT_TRUE(m.observe(ring(3.5f), {0.5f, 0.0f}));  // C: open, covers all of A and of B
  ASSERT_EQ(m.viewpoint_count(), 3);
  ASSERT_TRUE(m.observe(ring(3.5f), {10.0f, 0.0f}));  // D: full; A and B are covered whole
  EXPECT_EQ(m.viewpoint(0), (Point2{10.0f, 0.0f})) << "A, the first covered whole, went";
  EXPECT_EQ(m.viewpoint(1), (Point2{1.0f, 0.0f}));
  ASSERT_TRUE(m.observe(ring(3.5f), {20.0f, 0.0f}));  // E: B is the one covered whole now
  EXPECT_EQ(m.viewpoint(1), (Point2{20.0f, 0.0f})) << "B went";
  EXPECT_EQ(m.viewpoint(2), (Point2{0.5f, 0.0f})) << "C, which covers them, stays";
}

TEST(SeenMemory, WhenFullAndNoneIsCoveredWholeTheOneWithTheLeastOwnAreaIsDropped) {
  SeenMemory m(memory_config(3), kRadiusM);
  ASSERT_TRUE(m.observe(ring(3.5f), {0.0f, 0.0f}));   // A: open
  ASSERT_TRUE(m.observe(ring(1.5f), {1.0f, 0.0f}));   // B: a room mostly inside A's disc
  ASSERT_TRUE(m.observe(ring(3.5f), {10.0f, 0.0f}));  // C: far, all its own
  ASSERT_EQ(m.viewpoint_count(), 3);
  EXPECT_FALSE(m.seen({3.3f, 0.0f})) << "B reaches past A but not this far";
  ASSERT_TRUE(m.observe(ring(3.5f), {20.0f, 0.0f}));  // D: full, none covered whole
  EXPECT_EQ(m.viewpoint(0), (Point2{0.0f, 0.0f}));
  EXPECT_EQ(m.viewpoint(1), (Point2{20.0f, 0.0f})) << "B, with the least area of its own, went";
  EXPECT_EQ(m.viewpoint(2), (Point2{10.0f, 0.0f}));
  EXPECT_FALSE(m.seen({2.4f, 0.0f})) << "what only B saw is no longer seen";
}

TEST(SeenMemory, AnOpeningLiesWhereTheLaserSawFreeSpaceGoOnAndClosesWhenSeen) {
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(corridor(), {0.0f, 0.0f});
  ASSERT_EQ(m.openings().size(), 2u) << "one at each end of the corridor";
  bool east = false, west = false;
  for (const auto& o : m.openings()) {
    east = east || (o.position.x > 2.0f && std::abs(o.position.y) < 0.1f);
    west = west || (o.position.x < -2.0f && std::abs(o.position.y) < 0.1f);
    EXPECT_EQ(o.anchor, (Point2{0.0f, 0.0f}));
    EXPECT_GT(o.utility_m2, 0.5f);
    EXPECT_FALSE(m.seen(o.position));
  }
  EXPECT_TRUE(east && west);
  // Walking east: the scan from 2 m on covers the east opening, which closes; a new one lies further on.
  m.observe(corridor(), {2.0f, 0.0f});
  for (const auto& o : m.openings()) {
    EXPECT_FALSE(o.position.x > 2.0f && o.position.x < 2.6f) << "the east opening closed";
  }
  bool further = false;
  for (const auto& o : m.openings()) further = further || o.position.x > 4.0f;
  EXPECT_TRUE(further);
}

TEST(SeenMemory, ADoorIntoARoomShallowerThanTheRadiusGivesAnOpeningPastItsFrame) {
  // Walls at 1 m; a door of 10 beams (0..9 degrees) onto a room whose far wall is 1.8 m away:
  // no beam goes past the radius, but the door's frame hides the room's sides.
  LaserScan s = ring(1.0f);
  for (int b = 0; b <= 9; ++b) s[static_cast<size_t>(b)] = 1.8f;
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(s, {0.0f, 0.0f});
  bool past_frame = false;
  for (const auto& o : m.openings())
    past_frame = past_frame || (o.position.x > 1.0f && o.position.x < 1.8f && std::abs(o.position.y) < 0.4f);
  EXPECT_TRUE(past_frame);
  // A lone long beam (a diagonal gap between two wall cells) makes none.
  LaserScan leak = ring(1.0f);
  leak[40] = 3.5f;
  SeenMemory n(memory_config(), kRadiusM);
  n.observe(leak, {0.0f, 0.0f});
  EXPECT_TRUE(n.openings().empty());
}

TEST(SeenMemory, AnOpeningInsideTheSeenRegionIsSuppressed) {
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(ring(3.5f), {2.5f, 0.0f});  // the east end of the corridor already seen
  m.observe(corridor(), {0.0f, 0.0f});
  bool west = false;
  for (const auto& o : m.openings()) {
    EXPECT_GT(std::hypot(o.position.x - 2.3f, o.position.y), 0.5f)
        << "no opening at the corridor's east end: it was seen";
    west = west || (o.position.x < -2.0f && std::abs(o.position.y) < 0.1f);
  }
  EXPECT_TRUE(west) << "the west end was not seen";
}

TEST(SeenMemory, AnOpeningWithLittleUnseenAroundItIsSuppressed) {
  auto c = memory_config();
  c.set_min_unseen_share(0.9);  // demand an opening with almost nothing seen around it
  SeenMemory m(c, kRadiusM);
  m.observe(corridor(), {0.0f, 0.0f});
  EXPECT_TRUE(m.openings().empty()) << "the disc around each end overlaps the seen corridor";
}

TEST(SeenMemory, AMergedMessageGivesTheTeammatesSeenRegionAndOpenings) {
  SeenMemory a(memory_config(), kRadiusM), b(memory_config(), kRadiusM);
  a.observe(corridor(), {0.0f, 0.0f});
  a.observe(ring(1.0f), {-3.0f, 0.0f});
  std::vector<float> msg(static_cast<size_t>(a.message_size()));
  a.write_message(msg);
  ASSERT_TRUE(b.merge(msg));
  EXPECT_EQ(b.viewpoint_count(), a.viewpoint_count());
  EXPECT_EQ(b.openings().size(), a.openings().size());
  for (float x = -4.0f; x <= 4.0f; x += 0.3f) {
    for (float y = -1.0f; y <= 1.0f; y += 0.3f) EXPECT_EQ(b.seen({x, y}), a.seen({x, y})) << x << "," << y;
  }
  // The same message again (a teammate repeats itself every tick) adds nothing.
  ASSERT_TRUE(b.merge(msg));
  EXPECT_EQ(b.viewpoint_count(), a.viewpoint_count());
  EXPECT_EQ(b.openings().size(), a.openings().size());
}

TEST(SeenMemory, AMemoryLargerThanItsMessageSendsItsViewpointsInTurn) {
  auto c = memory_config(8);
  c.set_broadcast_viewpoints(4);
  SeenMemory a(c, kRadiusM), b(c, kRadiusM);
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(a.observe(ring(3.5f), {5.0f * static_cast<float>(i), 0.0f}));
  EXPECT_EQ(a.message_size(), 2 + 4 * 26 + 32 * 4) << "4 viewpoints a message, not 8";
  std::vector<float> msg(static_cast<size_t>(a.message_size()));
  a.write_message(msg);
  ASSERT_TRUE(b.merge(msg));
  EXPECT_EQ(b.viewpoint_count(), 4) << "the first message: 4 of the 6";
  a.write_message(msg);
  ASSERT_TRUE(b.merge(msg));
  EXPECT_EQ(b.viewpoint_count(), 6) << "the next one brings the other 2";
  auto bad = memory_config(8);
  bad.set_broadcast_viewpoints(9);
  EXPECT_THROW(SeenMemory(bad, kRadiusM), BuildError);
}

TEST(SeenMemory, AMalformedMessageIsRefusedAndChangesNothing) {
  SeenMemory a(memory_config(), kRadiusM), b(memory_config(), kRadiusM);
  a.observe(corridor(), {0.0f, 0.0f});
  std::vector<float> msg(static_cast<size_t>(a.message_size()));
  a.write_message(msg);
  auto bad = msg;
  bad.pop_back();
  EXPECT_FALSE(b.merge(bad)) << "short";
  bad = msg;
  bad[0] = 33;  // more viewpoints than the capacity
  EXPECT_FALSE(b.merge(bad));
  bad = msg;
  bad[3] = 256;  // a range over 255
  EXPECT_FALSE(b.merge(bad));
  bad = msg;
  bad[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(b.merge(bad));
  // Each check on its own, wherever in the message: a range below 0 or between two steps, an
  // infinity of either sign, a NaN among the openings.
  for (const auto& [at, v] :
       std::vector<std::pair<size_t, float>>{{4, -1.0f},
                                             {3 + 23, 12.5f},
                                             {2, std::numeric_limits<float>::infinity()},
                                             {msg.size() - 1, -std::numeric_limits<float>::infinity()},
                                             {msg.size() - 2, std::numeric_limits<float>::quiet_NaN()}}) {
    bad = msg;
    bad[at] = v;
    EXPECT_FALSE(b.merge(bad)) << "value " << v << " at " << at;
  }
  EXPECT_TRUE(SeenMemory(memory_config(), kRadiusM).merge(msg)) << "the message itself is well formed";
  EXPECT_EQ(b.viewpoint_count(), 0);
  EXPECT_TRUE(b.openings().empty());
}

TEST(SeenMemory, MessageSizeIsFixedByTheConfigAndStaysUnderTwoKilobytes) {
  SeenMemory m(memory_config(32), kRadiusM);
  EXPECT_EQ(m.message_size(), 2 + 32 * 26 + 32 * 4);
  EXPECT_EQ(m.message_bytes(), 4 + 32 * 28 + 32 * 8);
  EXPECT_LE(m.message_bytes() + 50 * 2 * 4, 2048) << "with a 50-point trajectory of floats";
}

TEST(SeenMemory, AConfigOutsideItsRangesIsRefusedByName) {
  const auto refused_naming = [](const config::SeenConfig& c, const std::string& field) {
    try {
      SeenMemory m(c, kRadiusM);
      ADD_FAILURE() << field << " out of range accepted";
    } catch (const BuildError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto c = memory_config();
  c.set_sectors(7);
  refused_naming(c, "exploration.seen.sectors");
  c = memory_config();
  c.set_sector_quantile(1.5);
  EXPECT_THROW(SeenMemory(c, kRadiusM), BuildError);
  c = memory_config();
  c.set_free_beyond_m(-0.5);
  refused_naming(c, "exploration.seen.free_beyond_m");
}

TEST(ExplorationModuleMemory, TheMessageCarriesTheMemoryAndTheStateDoesNotChange) {
  config::ExplorationConfig x;
  ExplorationModule plain(x, 2, 0), with(x, 2, 0), mate(x, 2, 1);
  with.enable_seen_memory(memory_config(), kRadiusM);
  mate.enable_seen_memory(memory_config(), kRadiusM);
  const LaserScan s = corridor();
  for (auto* m : {&plain, &with}) m->reset(s, Pose{}, 1);
  mate.reset(ring(3.5f), Pose{5.0, 0.0, 0.0}, 2);
  EXPECT_EQ(with.message().size(), plain.message().size() + static_cast<size_t>(with.seen_memory()->message_size()));
  EXPECT_EQ(plain.seen_memory(), nullptr);
  with.receive(1, mate.message());
  plain.receive(1, mate.message());
  EXPECT_TRUE(with.seen_memory()->seen({5.5f, 0.0f})) << "the teammate's viewpoint merged";
  const auto a = plain.state(), b = with.state();
  EXPECT_EQ(std::vector<float>(a.begin(), a.end()), std::vector<float>(b.begin(), b.end()));
  EXPECT_EQ(with.received(1)[0], 5.0f) << "the trajectory part as before";
  auto garbled = std::vector<float>(mate.message().begin(), mate.message().end());
  garbled[100 + 1] = std::numeric_limits<float>::infinity();
  with.receive(1, garbled);
  EXPECT_EQ(with.rejected_messages(), 1u);
}

TEST(ExplorationModuleMemory, GivenStateOpeningsAndViewpointsThenTheStateEndsWithTheNearestOfEachEgocentric) {
  // Given a robot that walked a corridor, remembering 3 viewpoints with openings at both ends,
  config::ExplorationConfig x;
  x.set_trajectory_frame(config::TRAJECTORY_FRAME_EGOCENTRIC);
  config::SeenConfig seen = memory_config();
  seen.set_min_gain_m2(0.5);
  seen.set_state_openings(3);
  seen.set_state_viewpoints(4);
  ExplorationModule plain(x, 1, 0), with(x, 1, 0);
  with.enable_seen_memory(seen, kRadiusM);
  const LaserScan s = corridor();
  plain.reset(s, Pose{}, 1);
  with.reset(s, Pose{}, 1);
  for (const double at : {1.5, 3.0}) {
    plain.step(s, Pose{at, 0.0, 0.0});
    with.step(s, Pose{at, 0.0, 0.0});
  }
  const SeenMemory& m = *with.seen_memory();
  ASSERT_EQ(m.viewpoint_count(), 3);
  ASSERT_EQ(m.openings().size(), 2u);
  // when the state is read,
  const auto a = plain.state();
  const auto b = with.state();
  // then it is the state without the memory, then 3 openings and 4 viewpoints (2 numbers each),
  ASSERT_EQ(b.size(), a.size() + 14);
  EXPECT_EQ(std::vector<float>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(a.size())),
            std::vector<float>(a.begin(), a.end()));
  config::Experiment e;
  *e.mutable_exploration() = x;
  *e.mutable_exploration()->mutable_seen() = seen;
  e.mutable_world()->set_num_robots(1);
  EXPECT_EQ(robot_state_size(e, 0, 1), static_cast<int>(b.size()));
  const auto tail = b.subspan(a.size());
  // the openings nearest the robot (at x = 3 m) first, relative to it, the third slot empty,
  const Point2 near_end =
      m.openings()[0].position.x > m.openings()[1].position.x ? m.openings()[0].position : m.openings()[1].position;
  const Point2 far_end = near_end == m.openings()[0].position ? m.openings()[1].position : m.openings()[0].position;
  EXPECT_FLOAT_EQ(tail[0], near_end.x - 3.0f);
  EXPECT_FLOAT_EQ(tail[1], near_end.y);
  EXPECT_FLOAT_EQ(tail[2], far_end.x - 3.0f);
  EXPECT_GT(tail[0], 0.0f) << "the east end lies ahead";
  EXPECT_LT(tail[2], -2.0f) << "the west end lies behind";
  EXPECT_EQ(tail[4], 0.0f);
  EXPECT_EQ(tail[5], 0.0f);
  // then the viewpoints, nearest first: where the robot stands, 1.5 m back, 3 m back, one empty.
  const std::vector<float> viewpoints(tail.begin() + 6, tail.end());
  EXPECT_EQ(viewpoints, (std::vector<float>{0.0f, 0.0f, -1.5f, 0.0f, -3.0f, 0.0f, 0.0f, 0.0f}));
  // The point sets a point encoder reads lie where those numbers are.
  const auto sets = robot_point_sets(e, 0, 1);
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[1], (PointSet{static_cast<int>(a.size()), 3}));
  EXPECT_EQ(sets[2], (PointSet{static_cast<int>(a.size()) + 6, 4}));
}

TEST(ExplorationModuleMemory, TheMemorysPointsInTheTeamFrameAndOutOfRangeCountsAreRefused) {
  config::ExplorationConfig x;  // team frame
  config::SeenConfig seen = memory_config(8);
  seen.set_state_viewpoints(2);
  ExplorationModule with(x, 2, 0);
  with.enable_seen_memory(seen, kRadiusM);
  with.reset(corridor(), Pose{4.0, 2.0, 0.0}, 1);
  const auto b = with.state();
  EXPECT_EQ(std::vector<float>(b.end() - 4, b.end()), (std::vector<float>{4.0f, 2.0f, 0.0f, 0.0f}));
  seen.set_state_viewpoints(9);
  ExplorationModule too_many(x, 2, 0);
  EXPECT_THROW(too_many.enable_seen_memory(seen, kRadiusM), BuildError);
  seen.set_state_viewpoints(0);
  seen.set_state_openings(33);
  EXPECT_THROW(too_many.enable_seen_memory(seen, kRadiusM), BuildError);
}

TEST(ViewpointRouter, ARouteGoesThroughViewpointsThatSeeEachOther) {
  // A: a corridor scan at the origin; B: open at 1.5 m east; the opening east of B.
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(corridor(), {0.0f, 0.0f});
  m.observe(ring(3.5f), {1.6f, 0.0f});
  int far = -1;
  for (size_t o = 0; o < m.openings().size(); ++o) {
    if (m.openings()[o].position.x > 3.0f) far = static_cast<int>(o);
  }
  ASSERT_GE(far, 0);
  ViewpointRouter router;
  // From the west end, with a scan that sees nothing (all beams 0.1 m): only the memory links.
  const Point2 here{-1.0f, 0.0f};
  router.plan(m, here, ring(0.1f));
  const Route r = router.route_to_opening(m, far);
  ASSERT_GE(r.points.size(), 2u);
  EXPECT_EQ(r.points.back(), m.openings()[static_cast<size_t>(far)].position);
  EXPECT_GT(r.length_m, 4.0f);
  EXPECT_LT(r.length_m, 5.5f);
}

TEST(ViewpointRouter, GivenHereOutsideEveryPolygonThenTheRouteStartsWhereTheRobotStoodBefore) {
  // The corridor's viewpoint at the origin; the robot 1.9 m west of it, not well inside its
  // polygon (2 m deep there, 0.2 m clearance), with a scan that sees nothing; a move ago it stood
  // 1.7 m west, inside.
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(corridor(), {0.0f, 0.0f});
  ASSERT_FALSE(m.openings().empty());
  const Point2 here{-1.9f, 0.0f};
  ViewpointRouter router;
  router.plan(m, here, ring(0.1f));
  EXPECT_FALSE(router.viewpoint_distance_m(0) < std::numeric_limits<float>::infinity()) << "no link from here";
  const Point2 before[] = {{-1.7f, 0.0f}};
  router.plan(m, here, ring(0.1f), before);
  EXPECT_NEAR(router.viewpoint_distance_m(0), 0.2f + 1.7f, 1e-4f) << "one move back, then to the viewpoint";
  const Route r = router.route_to_opening(m, 0);
  ASSERT_GE(r.points.size(), 3u);
  EXPECT_EQ(r.points.front(), before[0]);
  EXPECT_EQ(r.points[1], m.viewpoint(0));
}

// A room of 1 m radius whose sector east (beams -7..7 degrees) sees free space up to `far_m`
// (2.6 m: past the radius by more than seen.free_beyond_m), ramped down to the room's wall in steps
// under the depth-jump threshold so that no edge hides anything. Up to 2.2 m (the radius and
// kOpeningBeyondM) it gives no opening.
LaserScan room_open_east(float far_m = 2.6f) {
  LaserScan s = ring(1.0f);
  for (int k = -11; k <= 11; ++k) {
    const int a = std::abs(k);
    const float r = a <= 7 ? far_m : std::max(1.0f, std::min(far_m, 1.0f + 0.4f * static_cast<float>(11 - a)));
    s[static_cast<size_t>((k + kNumBeams) % kNumBeams)] = r;
  }
  return s;
}

// The moves the hand-made explorer makes from the origin with `memory` and the scan, one fresh
// explorer per random stream.
std::vector<Action> first_moves(const SeenMemory& memory, const LaserScan& scan, bool edge_fallback) {
  std::vector<Action> moves;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    OpeningsExplorerConfig c;
    c.edge_fallback = edge_fallback;
    OpeningsExplorer explorer(c);
    Rng rng(seed);
    moves.push_back(explorer.act(memory, {0.0f, 0.0f}, scan, 0xF, {}, rng));
    EXPECT_FALSE(explorer.has_goal()) << "no opening to go to";
  }
  return moves;
}

TEST(OpeningsExplorer, GivenNoOpeningWhenASectorSawFreeToTheRadiusThenItWalksToThatEdge) {
  // A memory that keeps no openings: the run of far beams east gives none.
  auto none = memory_config();
  none.set_openings(0);
  SeenMemory m(none, kRadiusM);
  const LaserScan scan = room_open_east();
  m.observe(scan, {0.0f, 0.0f});
  ASSERT_EQ(m.viewpoint_count(), 1);
  ASSERT_TRUE(m.openings().empty());
  ASSERT_FALSE(m.seen({2.3f, 0.0f})) << "past the edge: not seen";
  for (const Action a : first_moves(m, scan, true)) EXPECT_EQ(a, Action::kPlusX) << "east, to the edge";
  // Without the fallback, as before: a random allowed move.
  const auto random = first_moves(m, scan, false);
  EXPECT_NE(std::count(random.begin(), random.end(), Action::kPlusX), 20);
}

TEST(OpeningsExplorer, GivenAWallJustPastTheRadiusThenThatSectorIsNoEdge) {
  // The east sector sees free space to 2.1 m: the polygon reaches the 2 m radius, but a wall stands
  // 0.1 m past it, under seen.free_beyond_m (0.5 m).
  const LaserScan scan = room_open_east(2.1f);
  auto beyond = memory_config();
  beyond.set_free_beyond_m(0.5);
  SeenMemory m(beyond, kRadiusM);
  m.observe(scan, {0.0f, 0.0f});
  ASSERT_EQ(m.viewpoint_count(), 1);
  ASSERT_TRUE(m.openings().empty());
  EXPECT_NEAR(m.sector_range_m(0, 0), kRadiusM, 0.01) << "seen up to the radius";
  EXPECT_FALSE(m.free_beyond(0, 0));
  const auto moves = first_moves(m, scan, true);
  EXPECT_NE(std::count(moves.begin(), moves.end(), Action::kPlusX), 20) << "no edge: a random move";
  // With free_beyond_m 0 (the default), every sector that reaches the radius is an edge.
  SeenMemory m0(memory_config(), kRadiusM);
  m0.observe(scan, {0.0f, 0.0f});
  EXPECT_TRUE(m0.free_beyond(0, 0));
  for (const Action a : first_moves(m0, scan, true)) EXPECT_EQ(a, Action::kPlusX) << "east, to the edge";
}

TEST(SeenMemory, OnlyASectorThatSawFreeSpacePastTheRadiusReadsTheTopByte) {
  std::vector<std::uint8_t> out(24);
  auto beyond = memory_config();
  beyond.set_free_beyond_m(0.5);
  SeenMemory m(beyond, kRadiusM);
  m.compress(ring(2.4f), out);
  EXPECT_EQ(out[0], 254) << "0.4 m past the radius: one step short";
  m.compress(ring(2.5f), out);
  EXPECT_EQ(out[0], 255) << "0.5 m past it";
  m.compress(ring(std::numeric_limits<float>::infinity()), out);
  EXPECT_EQ(out[0], 255) << "no return";
  m.compress(ring(1.0f), out);
  EXPECT_EQ(out[0], 128) << "inside the radius, as before";
  SeenMemory m0(memory_config(), kRadiusM);
  m0.compress(ring(2.0f), out);
  EXPECT_EQ(out[0], 255) << "with 0 (the default), the radius itself";
}

TEST(OpeningsExplorer, GivenTheEdgeSeenFromBeyondThenNoEdgeIsLeftAndItWalksAtRandom) {
  auto none = memory_config();
  none.set_openings(0);
  SeenMemory m(none, kRadiusM);
  const LaserScan scan = room_open_east();
  m.observe(scan, {0.0f, 0.0f});
  m.observe(ring(1.0f), {2.3f, 0.0f});  // a closed room past the edge: its tip is seen now
  ASSERT_EQ(m.viewpoint_count(), 2);
  ASSERT_TRUE(m.openings().empty());
  ASSERT_TRUE(m.seen({2.3f, 0.0f}));
  const auto moves = first_moves(m, scan, true);
  EXPECT_NE(std::count(moves.begin(), moves.end(), Action::kPlusX), 20) << "nothing left to walk to";
}

TEST(OpeningsExplorer, GivenOpeningsNoRouteReachesThenItWalksTowardsTheNearestFromWhereItCan) {
  // A closed room at the origin (no opening, no edge) and, 5 m east, a corridor a teammate saw:
  // its openings lie along the corridor, and no chain of polygons links the room to it.
  SeenMemory m(memory_config(), kRadiusM);
  m.observe(ring(1.0f), {0.0f, 0.0f});
  m.observe(corridor(), {5.0f, 0.0f});
  ASSERT_EQ(m.viewpoint_count(), 2);
  ASSERT_FALSE(m.openings().empty());
  OpeningsExplorerConfig c;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    OpeningsExplorer explorer(c);
    Rng rng(seed);
    ASSERT_TRUE(explorer.candidates(m, {0.0f, 0.0f}, ring(1.0f), {}).empty()) << "none reachable";
    EXPECT_EQ(explorer.walk(m, {0.0f, 0.0f}, ring(1.0f), 0xF, -1, rng), Action::kPlusX) << "east, towards them";
  }
  // Without the fallback, as before: a random allowed move.
  c.bridge_fallback = false;
  int east = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    OpeningsExplorer explorer(c);
    Rng rng(seed);
    east += explorer.act(m, {0.0f, 0.0f}, ring(1.0f), 0xF, {}, rng) == Action::kPlusX ? 1 : 0;
  }
  EXPECT_LT(east, 20);
}

TEST(OpeningsExplorer, GivenTwoGoalsTakenInTurnWhileGoingBackAndForthThenBothAreGivenUp) {
  // A corridor with openings at both ends; the choice alternates between them as the robot goes
  // back and forth between two cells, so neither goal ever stalls on its own.
  SeenMemory m(memory_config(), kRadiusM);
  const LaserScan scan = corridor();
  m.observe(scan, {0.0f, 0.0f});
  for (const int window : {0, 20}) {
    OpeningsExplorerConfig c;
    c.stuck_decisions = window;
    OpeningsExplorer explorer(c);
    Rng rng(1);
    size_t last = 0;
    for (int d = 0; d < 40; ++d) {
      const Point2 here{d % 2 == 0 ? 0.0f : 0.2f, 0.0f};
      const auto cands = explorer.candidates(m, here, scan, {});
      last = cands.size();
      if (cands.size() < 2) break;
      explorer.walk(m, here, scan, 0xF, d % 2, rng);
    }
    if (window == 0) {
      EXPECT_GE(last, 2u) << "never given up without the rule";
    } else {
      EXPECT_EQ(last, 0u) << "both goals given up after " << window << " decisions on two cells";
    }
  }
}

TEST(LocalPlanner, GivenAWallBetweenThenItGoesRoundThroughTheFreeCells) {
  // A wall in the next cell east, from y = -0.1 m to +1 m, open below; the target 1 m east. No move
  // is masked, but the cell east is the wall and the cells past it are not seen free.
  LaserScan s = ring(3.5f);
  for (int b = 0; b < kNumBeams; ++b) {
    const double a = b * std::acos(-1.0) / 180.0;
    const double c = std::cos(a), sn = std::sin(a);
    if (c > 1e-6) {
      const double y_at = 0.2 * sn / c;  // where the beam crosses x = 0.2
      if (y_at >= -0.1 && y_at <= 1.0) s[static_cast<size_t>(b)] = static_cast<float>(0.2 / c);
    }
  }
  LocalPlanner planner;
  EXPECT_EQ(planner.toward(s, {0, 0}, {1.0f, 0.0f}, 0xF), Action::kMinusY) << "round the wall's lower end";
  EXPECT_EQ(planner.toward(ring(3.5f), {0, 0}, {1.0f, 0.0f}, 0xF), Action::kPlusX) << "nothing in the way";
  EXPECT_EQ(planner.toward(ring(3.5f), {0, 0}, {1.0f, 0.0f}, 0x2), Action::kMinusX) << "only -x allowed: round it";
  EXPECT_EQ(planner.toward(ring(0.1f), {0, 0}, {1.0f, 0.0f}, 0xF), Action::kStay) << "boxed in: nothing free";
  EXPECT_EQ(move_towards({0, 0}, {1.0f, 0.4f}, 0xE), Action::kPlusY);
}

}  // namespace
}  // namespace mapless
