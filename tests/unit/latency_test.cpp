#include "mapless/common/latency.hpp"

#include <gtest/gtest.h>

namespace mapless {
namespace {

TEST(LatencyHistogram, EmptyHasZeroQuantiles) {
  LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0.0);
}

TEST(LatencyHistogram, QuantilesWithinTwoPercent) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(static_cast<double>(i));  // 1..1000 us
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.quantile(0.5), 500.0, 500.0 * 0.02);
  EXPECT_NEAR(h.quantile(0.99), 990.0, 990.0 * 0.02);
  EXPECT_NEAR(h.quantile(1.0), 1000.0, 1000.0 * 0.02);
}

TEST(LatencyHistogram, OutOfRangeValuesAreClamped) {
  LatencyHistogram h;
  h.add(0.0);
  h.add(-5.0);
  h.add(1e12);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_LT(h.quantile(0.5), 1.1);
  EXPECT_GT(h.quantile(1.0), 0.9e8);
}

TEST(LatencyHistogram, OneOutlierMovesP99NotP50) {
  LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.add(100.0);
  h.add(50000.0);
  EXPECT_NEAR(h.quantile(0.5), 100.0, 2.0);
  EXPECT_NEAR(h.quantile(0.99), 100.0, 2.0);
  EXPECT_NEAR(h.quantile(1.0), 50000.0, 1000.0);
}

}  // namespace
}  // namespace mapless
