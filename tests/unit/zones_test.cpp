#include "mapless/agent/zones.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>

namespace mapless {
namespace {

LaserScan all(float v) {
  LaserScan s;
  s.fill(v);
  return s;
}

config::ZoneConfig defaults() { return config::ZoneConfig{}; }

TEST(Zones, BeamToZoneCentresZonesOnTheMoves) {
  EXPECT_EQ(zone_of_beam(0), 0);
  EXPECT_EQ(zone_of_beam(22), 0);
  EXPECT_EQ(zone_of_beam(23), 1);
  EXPECT_EQ(zone_of_beam(338), 0);  // -22 degrees
  EXPECT_EQ(zone_of_beam(337), 7);
  EXPECT_EQ(zone_of_beam(90), 2);
  EXPECT_EQ(zone_of_beam(180), 4);
  EXPECT_EQ(zone_of_beam(270), 6);
  int counts[kNumZones] = {};
  for (int b = 0; b < kNumBeams; ++b) ++counts[zone_of_beam(b)];
  for (int c : counts) EXPECT_EQ(c, kBeamsPerZone);
  for (int a = 0; a < kNumActions; ++a) EXPECT_EQ(zone_of_beam(a == 0 ? 0 : a == 1 ? 180 : a == 2 ? 90 : 270), kActionZone[a]);
}

TEST(Zones, FarReadingsAreSafe) {
  const auto z = ZoneEncoder(defaults()).encode(all(3.5f));
  for (auto s : z) EXPECT_EQ(s, ZoneStatus::kSafe);
}

TEST(Zones, BoundaryDistancesAreStrict) {
  const ZoneEncoder enc(defaults());  // d1 0.25, d2 0.45, d3 0.85, k_l 3
  auto at = [&](float d) {
    auto s = all(3.5f);
    for (int b = 0; b < 3; ++b) s[static_cast<size_t>(b)] = d;
    return enc.encode(s)[0];
  };
  EXPECT_EQ(at(0.2499f), ZoneStatus::kCollision);
  EXPECT_EQ(at(0.25f), ZoneStatus::kRisk);  // exactly d1 is not under d1
  EXPECT_EQ(at(0.4499f), ZoneStatus::kRisk);
  EXPECT_EQ(at(0.45f), ZoneStatus::kCaution);
  EXPECT_EQ(at(0.8499f), ZoneStatus::kCaution);
  EXPECT_EQ(at(0.85f), ZoneStatus::kSafe);
  EXPECT_EQ(at(0.0f), ZoneStatus::kCollision);
}

TEST(Zones, FewerThanKlBeamsDoNotCount) {
  const ZoneEncoder enc(defaults());
  auto s = all(3.5f);
  s[0] = s[1] = 0.1f;  // two beams under d1, k_l = 3
  EXPECT_EQ(enc.encode(s)[0], ZoneStatus::kSafe);
  s[2] = 0.3f;  // third beam under d2: three beams under d2 -> risk
  EXPECT_EQ(enc.encode(s)[0], ZoneStatus::kRisk);
}

TEST(Zones, BeamsAcrossZeroDegreesBelongToZoneZero) {
  const ZoneEncoder enc(defaults());
  auto s = all(3.5f);
  s[359] = s[358] = s[338] = 0.1f;
  const auto z = enc.encode(s);
  EXPECT_EQ(z[0], ZoneStatus::kCollision);
  EXPECT_EQ(z[7], ZoneStatus::kSafe);
}

TEST(Zones, EachZoneIsIndependent) {
  const ZoneEncoder enc(defaults());
  auto s = all(3.5f);
  for (int b = 80; b <= 100; ++b) s[static_cast<size_t>(b)] = 0.2f;  // wall to the north
  const auto z = enc.encode(s);
  EXPECT_EQ(z[2], ZoneStatus::kCollision);
  for (int i : {0, 3, 4, 5, 6, 7}) EXPECT_EQ(z[static_cast<size_t>(i)], ZoneStatus::kSafe) << i;
}

TEST(Sectors, EachSectorReadsItsNearestReturnOverTheRange) {
  LaserScan scan;
  scan.fill(10.0f);  // beyond the range: reads 1
  scan[0] = 1.75f;     // sector 0 of 4 holds beams 315..44
  scan[44] = 0.7f;
  scan[45] = 0.35f;    // sector 1 holds 45..134
  scan[270] = std::numeric_limits<float>::quiet_NaN();  // no return
  scan[300] = std::numeric_limits<float>::infinity();
  float out[4];
  encode_sectors(scan, 3.5f, out);
  EXPECT_FLOAT_EQ(out[0], 0.2f);
  EXPECT_FLOAT_EQ(out[1], 0.1f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 1.0f);
}

TEST(Sectors, EightSectorsAreCentredLikeTheZones) {
  for (int beam : {0, 22, 23, 89, 180, 337, 338, 359}) {
    LaserScan scan;
    scan.fill(3.5f);
    scan[static_cast<size_t>(beam)] = 0.0f;
    float out[8];
    encode_sectors(scan, 3.5f, out);
    for (int s = 0; s < 8; ++s) EXPECT_FLOAT_EQ(out[s], s == zone_of_beam(beam) ? 0.0f : 1.0f) << beam << " " << s;
  }
}

TEST(Sectors, NegativeRangesReadZeroAndOneSectorPerBeamIsTheScan) {
  LaserScan scan;
  for (int b = 0; b < kNumBeams; ++b) scan[static_cast<size_t>(b)] = 0.01f * static_cast<float>(b);
  scan[7] = -1.0f;
  std::array<float, kNumBeams> out{};
  encode_sectors(scan, 3.5f, out);
  EXPECT_FLOAT_EQ(out[7], 0.0f);
  EXPECT_FLOAT_EQ(out[100], 1.0f / 3.5f);
  EXPECT_FLOAT_EQ(out[359], 1.0f);  // 3.59 m, then clamped
}

}  // namespace
}  // namespace mapless
