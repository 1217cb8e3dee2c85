#include "mapless/agent/trajectory.hpp"
#include "mapless/common/status.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  MergeScratch scratch;
  Rng rng(1);
  merge_others(views, 3, rng, out, scratch);
  EXPECT_EQ(out, other);
}

TEST(MergeOthers, NothingHeardGivesZeros) {
  std::vector<float> out(6, -1.0f);
  MergeScratch scratch;
  Rng rng(1);
  merge_others({}, 3, rng, out, scratch);
  EXPECT_EQ(out, std::vector<float>(6, 0.0f));
}

TEST(MergeOthers, ManyRobotsDeduplicateAndDropRandomPointsDownToSize) {
  const std::vector<float> a = {1, 1, 2, 2}, b = {2, 2, 3, 3}, c = {0, 0, 4, 4};
  const std::span<const float> views[] = {a, b, c};
  MergeScratch scratch;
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

// The definition merge_others() implements, written the plain way: keep each non-zero point not
// equal (==) to one kept before, then draw as merge_others does.
std::vector<float> merged_by_definition(std::span<const std::span<const float>> others, int k_out, Rng& rng) {
  std::vector<float> out(2 * static_cast<size_t>(k_out), 0.0f);
  std::vector<Point2> kept;
  for (const auto& v : others) {
    for (size_t i = 0; i + 1 < v.size(); i += 2) {
      const Point2 q{v[i], v[i + 1]};
      if (q.x == 0.0f && q.y == 0.0f) continue;
      if (std::find(kept.begin(), kept.end(), q) == kept.end()) kept.push_back(q);
    }
  }
  size_t needed = std::min(kept.size(), static_cast<size_t>(k_out)), written = 0;
  for (size_t i = 0; i < kept.size() && needed > 0; ++i) {
    if (rng.uniform_int(static_cast<std::uint32_t>(kept.size() - i)) < needed) {
      out[2 * written] = kept[i].x;
      out[2 * written + 1] = kept[i].y;
      ++written;
      --needed;
    }
  }
  return out;
}

TEST(MergeOthers, SameResultAndDrawsAsTheDefinitionOnCrowdedGrids) {
  // Given 8 robots whose 50-point trajectories overlap heavily on a 0.2 m grid (with -0 and +0,
  // which are equal, and empty slots), when merged again and again with one scratch, then every
  // result and every draw of the generator are the definition's.
  MergeScratch scratch;
  Rng gen(7);
  for (int round = 0; round < 200; ++round) {
    std::vector<std::vector<float>> vectors(8, std::vector<float>(100, 0.0f));
    for (auto& v : vectors) {
      const int used = static_cast<int>(gen.uniform_int(51));
      for (int i = 0; i < used; ++i) {
        const float x = 0.2f * static_cast<float>(static_cast<int>(gen.uniform_int(9)) - 4);
        const float y = 0.2f * static_cast<float>(static_cast<int>(gen.uniform_int(9)) - 4);
        v[2 * static_cast<size_t>(i)] = (x == 0.0f && gen.uniform_int(2) == 0) ? -0.0f : x;
        v[2 * static_cast<size_t>(i) + 1] = y;
      }
    }
    std::vector<std::span<const float>> views(vectors.begin(), vectors.end());
    const int k_out = 1 + static_cast<int>(gen.uniform_int(60));
    Rng a(static_cast<std::uint64_t>(round)), b(static_cast<std::uint64_t>(round));
    std::vector<float> out(2 * static_cast<size_t>(k_out), -1.0f);
    merge_others(views, k_out, a, out, scratch);
    ASSERT_EQ(out, merged_by_definition(views, k_out, b)) << "round " << round;
    ASSERT_EQ(a.uniform_int(1000000), b.uniform_int(1000000)) << "round " << round;
  }
}

TEST(MergeOthers, TheTableStaysRightWhenItsCallCounterWraps) {
  // Given a scratch with stamps of call 1 in its table and a call counter about to wrap, when the
  // call after the wrap merges what call 1 merged, right after a call that left the same points
  // in `points` through a smaller table (other slots), then its result is still the definition's:
  // a stale stamp taken as current would find its old point there and drop it as a duplicate.
  const std::vector<float> a = {0.2f, 0.2f, 0.4f, 0.2f, 0.6f, 0.2f}, b = {0.4f, 0.2f, 0.8f, 0.2f, 1.0f, 0.2f};
  const std::vector<float> c = {1.2f, 0.4f, 1.4f, 0.4f}, d = {1.6f, 0.4f, 1.2f, 0.4f};
  const std::vector<float> empty(40, 0.0f);  // 20 empty slots: a table of 64 slots, no points
  const std::span<const float> first[] = {a, b}, second[] = {c, d}, padded[] = {c, d, empty};
  MergeScratch scratch;
  Rng warm(1);
  std::vector<float> out(8, -1.0f);
  merge_others(padded, 4, warm, out, scratch);  // call 1: stamps in 64 slots
  merge_others(first, 4, warm, out, scratch);   // call 2
  scratch.call = 0xFFFFFFFDu;
  const std::span<const std::span<const float>> order[] = {first, second, padded, first, second};
  for (size_t k = 0; k < std::size(order); ++k) {  // calls 0xFFFFFFFE, 0xFFFFFFFF, then 1 to 3
    Rng x(k), y(k);
    std::fill(out.begin(), out.end(), -1.0f);
    merge_others(order[k], 4, x, out, scratch);
    ASSERT_EQ(out, merged_by_definition(order[k], 4, y)) << "call " << scratch.call << ", merge " << k;
  }
}

TEST(MergeOthers, NotANumberEqualsNothingAsInTheDefinition) {
  const float nan = std::nanf("");
  const std::vector<float> a = {nan, 1, 2, 2}, b = {nan, 1, 2, 2};
  const std::span<const float> views[] = {a, b};
  MergeScratch scratch;
  Rng rng(3);
  std::vector<float> out(6, -1.0f);
  merge_others(views, 3, rng, out, scratch);
  // (nan, 1) twice, (2, 2) once: three distinct points, in order.
  EXPECT_TRUE(std::isnan(out[0]));
  EXPECT_EQ(out[1], 1.0f);
  EXPECT_EQ(out[2], 2.0f);
  EXPECT_EQ(out[3], 2.0f);
  EXPECT_TRUE(std::isnan(out[4]));
  EXPECT_EQ(out[5], 1.0f);
}

}  // namespace
}  // namespace mapless
