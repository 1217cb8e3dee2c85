#include "mapless/agent/trajectory.hpp"
#include "mapless/common/status.hpp"

#include <gtest/gtest.h>

#include <set>

namespace mapless {
namespace {

Point2 p(int i) { return {static_cast<float>(i), 1.0f}; }

Trajectory grown(int k, config::TrajectoryMethod m, int pushes, Rng& rng) {
  Trajectory t(k, m);
  t.reset(p(0));
  for (int i = 1; i <= pushes; ++i) t.push(p(i), rng);
  return t;
}

TEST(Trajectory, StartsWithTheStartPointAndZeros) {
  Trajectory t(5, config::DROP_RANDOM);
  t.reset({0.4f, -0.2f});
  ASSERT_EQ(t.values().size(), 10u);
  EXPECT_FLOAT_EQ(t.values()[0], 0.4f);
  EXPECT_FLOAT_EQ(t.values()[1], -0.2f);
  for (size_t i = 2; i < 10; ++i) EXPECT_EQ(t.values()[i], 0.0f);
  EXPECT_EQ(t.size(), 1);
}

TEST(Trajectory, BelowCapacityEveryMethodShiftsNewestFirst) {
  for (auto m : {config::DROP_RANDOM, config::FIFO, config::MERGE_LAST}) {
    Rng rng(1);
    const auto t = grown(4, m, 3, rng);
    ASSERT_EQ(t.size(), 4);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(t.point(i), p(3 - i)) << m;
  }
}

TEST(Trajectory, FifoDropsTheOldestIncludingTheStart) {
  Rng rng(1);
  const auto t = grown(4, config::FIFO, 6, rng);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(t.point(i), p(6 - i));
}

TEST(Trajectory, DropRandomKeepsCurrentAndStartAndDropsEachOtherPointSometimes) {
  std::set<int> dropped_ever;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    Rng rng(seed);
    const auto t = grown(4, config::DROP_RANDOM, 4, rng);  // one push past capacity
    EXPECT_EQ(t.point(0), p(4));
    EXPECT_EQ(t.point(3), p(0));
    // The middle holds two of p1..p3 in order; the missing one was dropped.
    const int a = static_cast<int>(t.point(1).x), b = static_cast<int>(t.point(2).x);
    EXPECT_GT(a, b);
    EXPECT_GE(b, 1);
    EXPECT_LE(a, 3);
    dropped_ever.insert(6 - a - b);
  }
  EXPECT_EQ(dropped_ever, (std::set<int>{1, 2, 3}));
}

TEST(Trajectory, DropRandomStaysFixedLongPastCapacity) {
  Rng rng(3);
  const auto t = grown(50, config::DROP_RANDOM, 500, rng);
  EXPECT_EQ(t.size(), 50);
  EXPECT_EQ(t.values().size(), 100u);
  EXPECT_EQ(t.point(0), p(500));
  EXPECT_EQ(t.point(49), p(0));
  for (int i = 1; i < 50; ++i) EXPECT_GT(t.point(i - 1).x, t.point(i).x);  // still newest first
}

TEST(Trajectory, MergeLastKeepsFreshPointsAndStartAndAveragesPairs) {
  Rng rng(1);
  // k = 10: 2 fresh slots, 7 middle slots, the start last.
  auto t = grown(10, config::MERGE_LAST, 9, rng);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(t.point(i), p(9 - i));
  t.push(p(10), rng);
  // The middle p7..p1 merged into (p7+p6)/2, (p5+p4)/2, (p3+p2)/2, p1; then p8 entered it.
  EXPECT_EQ(t.point(0), p(10));
  EXPECT_EQ(t.point(1), p(9));
  EXPECT_EQ(t.point(2), p(8));
  EXPECT_FLOAT_EQ(t.point(3).x, 6.5f);
  EXPECT_FLOAT_EQ(t.point(4).x, 4.5f);
  EXPECT_FLOAT_EQ(t.point(5).x, 2.5f);
  EXPECT_FLOAT_EQ(t.point(6).x, 1.0f);
  EXPECT_EQ(t.point(7), (Point2{0.0f, 0.0f}));
  EXPECT_EQ(t.point(8), (Point2{0.0f, 0.0f}));
  EXPECT_EQ(t.point(9), p(0));
  // Two more pushes fill the middle again; the third merges again, the start stays last.
  for (int i = 11; i <= 13; ++i) t.push(p(i), rng);
  EXPECT_EQ(t.point(0), p(13));
  EXPECT_EQ(t.point(1), p(12));
  EXPECT_EQ(t.point(9), p(0));
}

TEST(Trajectory, MergeLastNeverLosesTheStartOverALongRun) {
  Rng rng(1);
  const auto t = grown(50, config::MERGE_LAST, 2000, rng);
  EXPECT_EQ(t.point(0), p(2000));
  EXPECT_EQ(t.point(49), p(0));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(t.point(i), p(2000 - i));
}

TEST(Trajectory, TooFewPointsThrows) { EXPECT_THROW(Trajectory(1, config::FIFO), BuildError); }

TEST(MergeOthers, WithOneOtherRobotItsVectorGoesInAsIs) {
  const std::vector<float> other = {1, 2, 3, 4, 0, 0};
  const std::span<const float> views[] = {other};
  std::vector<float> out(6, -1.0f);
  std::vector<Point2> scratch;
  Rng rng(1);
  merge_others(views, 3, rng, out, scratch);
  EXPECT_EQ(out, other);
}

TEST(MergeOthers, NothingHeardGivesZeros) {
  std::vector<float> out(6, -1.0f);
  std::vector<Point2> scratch;
  Rng rng(1);
  merge_others({}, 3, rng, out, scratch);
  EXPECT_EQ(out, std::vector<float>(6, 0.0f));
}

TEST(MergeOthers, ManyRobotsDeduplicateAndDropRandomPointsDownToSize) {
  const std::vector<float> a = {1, 1, 2, 2}, b = {2, 2, 3, 3}, c = {0, 0, 4, 4};
  const std::span<const float> views[] = {a, b, c};
  std::vector<Point2> scratch;
  {
    std::vector<float> out(10, -1.0f);
    Rng rng(1);
    merge_others(views, 5, rng, out, scratch);
    EXPECT_EQ(out, (std::vector<float>{1, 1, 2, 2, 3, 3, 4, 4, 0, 0}));
  }
  std::set<float> dropped_ever;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    std::vector<float> out(6, -1.0f);
    Rng rng(seed);
    merge_others(views, 3, rng, out, scratch);
    std::set<float> xs;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(out[2 * static_cast<size_t>(i)], out[2 * static_cast<size_t>(i) + 1]);
      xs.insert(out[2 * static_cast<size_t>(i)]);
      if (i > 0) {
        EXPECT_LT(out[2 * static_cast<size_t>(i) - 2], out[2 * static_cast<size_t>(i)]);  // order kept
      }
    }
    ASSERT_EQ(xs.size(), 3u);
    for (float v : {1.0f, 2.0f, 3.0f, 4.0f}) {
      if (!xs.count(v)) {
        dropped_ever.insert(v);
      }
    }
  }
  EXPECT_EQ(dropped_ever, (std::set<float>{1, 2, 3, 4}));
}

}  // namespace
}  // namespace mapless
