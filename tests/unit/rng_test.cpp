#include "mapless/common/rng.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace mapless {
namespace {

TEST(Rng, SameSeedGivesSameStream) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs = differs || x != c.next_u64();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, ReseedRestartsTheStream) {
  Rng a(7);
  const auto first = a.next_u64();
  a.next_u64();
  a.reseed(7);
  EXPECT_EQ(a.next_u64(), first);
}

TEST(Rng, UniformIntStaysInRangeAndCoversIt) {
  Rng r(1);
  std::array<int, 7> counts{};
  for (int i = 0; i < 70000; ++i) {
    const auto v = r.uniform_int(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
  EXPECT_EQ(r.uniform_int(1), 0u);
}

TEST(Rng, Uniform01AndNormalMoments) {
  Rng r(3);
  double sum = 0, sum_n = 0, sum_n2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    const double z = r.normal();
    sum_n += z;
    sum_n2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.01);
  EXPECT_NEAR(sum_n / n, 0.0, 0.02);
  EXPECT_NEAR(sum_n2 / n, 1.0, 0.02);
}

TEST(Rng, HashSeedDependsOnEveryArgument) {
  EXPECT_EQ(hash_seed(1, 2, 3, 4), hash_seed(1, 2, 3, 4));
  EXPECT_NE(hash_seed(1, 2, 3, 4), hash_seed(2, 2, 3, 4));
  EXPECT_NE(hash_seed(1, 2, 3, 4), hash_seed(1, 3, 3, 4));
  EXPECT_NE(hash_seed(1, 2, 3, 4), hash_seed(1, 2, 4, 4));
  EXPECT_NE(hash_seed(1, 2, 3, 4), hash_seed(1, 2, 3, 5));
  EXPECT_NE(hash_seed(1, 2, 3), hash_seed(1, 3, 2));
}

}  // namespace
}  // namespace mapless
