#include "mapless/dds/sample_inbox.hpp"

#include <gtest/gtest.h>

namespace mapless::dds {
namespace {

// A sample as the generated types have it: accessors for episode and tick, and a payload.
struct Fake {
  std::uint32_t episode_ = 0;
  std::uint64_t tick_ = 0;
  int payload = 0;
  std::uint32_t episode() const { return episode_; }
  std::uint64_t tick() const { return tick_; }
};

Fake at(std::uint32_t e, std::uint64_t t, int payload) { return {e, t, payload}; }

TEST(RecentSamples, GivenFreeSlotsWhenSamplesArriveThenEachIsFoundByItsTick) {
  RecentSamples<Fake, 4> inbox;
  inbox.put(at(0, 1, 10));
  inbox.put(at(0, 2, 20));
  ASSERT_NE(inbox.at({0, 1}), nullptr);
  EXPECT_EQ(inbox.at({0, 1})->payload, 10);
  EXPECT_EQ(inbox.at({0, 2})->payload, 20);
  EXPECT_EQ(inbox.at({0, 3}), nullptr);
  EXPECT_EQ(inbox.at({1, 1}), nullptr);
}

TEST(RecentSamples, TicksOfTheSameResidueAreEachFoundAndForgottenAlone) {
  // With 4 slots, ticks 1, 5 and 9 share a residue, and (1, 1) of the next episode too.
  RecentSamples<Fake, 4> inbox;
  inbox.put(at(0, 1, 1));
  inbox.put(at(0, 5, 5));
  inbox.put(at(0, 9, 9));
  inbox.put(at(1, 1, 11));
  for (const auto& [key, payload] : {std::pair{TickKey{0, 1}, 1}, {TickKey{0, 5}, 5}, {TickKey{0, 9}, 9}, {TickKey{1, 1}, 11}}) {
    ASSERT_NE(inbox.at(key), nullptr);
    EXPECT_EQ(inbox.at(key)->payload, payload);
  }
  EXPECT_EQ(inbox.at({0, 13}), nullptr);  // same residue, not in
  EXPECT_EQ(inbox.at({0, 2}), nullptr);   // a residue with nothing in
  inbox.put(at(1, 5, 15));                // full: (0, 1), the oldest, goes
  EXPECT_EQ(inbox.at({0, 1}), nullptr);
  EXPECT_EQ(inbox.at({1, 5})->payload, 15);
  inbox.forget_up_to({0, 9});
  EXPECT_EQ(inbox.at({0, 5}), nullptr);
  EXPECT_EQ(inbox.at({0, 9}), nullptr);
  EXPECT_EQ(inbox.at({1, 1})->payload, 11);
  EXPECT_EQ(inbox.at({1, 5})->payload, 15);
  inbox.forget_if([](const Fake& f, const TickKey&) { return f.payload == 11; });
  EXPECT_EQ(inbox.at({1, 1}), nullptr);
  EXPECT_EQ(inbox.at({1, 5})->payload, 15);
  inbox.clear();
  EXPECT_EQ(inbox.at({1, 5}), nullptr);
}

TEST(RecentSamples, ASecondSampleOfTheSameTickReplacesTheFirst) {
  RecentSamples<Fake, 4> inbox;
  inbox.put(at(2, 5, 1));
  inbox.put(at(2, 5, 2));
  EXPECT_EQ(inbox.at({2, 5})->payload, 2);
  // It took the same slot: three more ticks still fit beside it.
  inbox.put(at(2, 6, 3));
  inbox.put(at(2, 7, 4));
  inbox.put(at(2, 8, 5));
  EXPECT_EQ(inbox.at({2, 5})->payload, 2);
  EXPECT_EQ(inbox.at({2, 8})->payload, 5);
}

TEST(RecentSamples, WhenFullTheOldestGoesNotAFarFutureOne) {
  RecentSamples<Fake, 3> inbox;
  inbox.put(at(0, 1'000'000'000'000ull, 99));  // a stray far-future tick
  inbox.put(at(0, 1, 1));
  inbox.put(at(0, 2, 2));
  inbox.put(at(0, 3, 3));  // full: tick 1, the oldest, goes
  EXPECT_EQ(inbox.at({0, 1}), nullptr);
  EXPECT_EQ(inbox.at({0, 2})->payload, 2);
  EXPECT_EQ(inbox.at({0, 3})->payload, 3);
  // The stray one stays until forgotten; it never displaces a tick still waited for that is
  // newer than the oldest.
  EXPECT_NE(inbox.at({0, 1'000'000'000'000ull}), nullptr);
}

TEST(RecentSamples, ForgettingUpToATickOrBeforeAnEpisode) {
  RecentSamples<Fake, 8> inbox;
  for (std::uint64_t t = 1; t <= 4; ++t) inbox.put(at(0, t, static_cast<int>(t)));
  inbox.put(at(1, 1, 11));
  inbox.forget_up_to({0, 2});
  EXPECT_EQ(inbox.at({0, 1}), nullptr);
  EXPECT_EQ(inbox.at({0, 2}), nullptr);
  EXPECT_EQ(inbox.at({0, 3})->payload, 3);
  inbox.forget_before_episode(1);
  EXPECT_EQ(inbox.at({0, 3}), nullptr);
  EXPECT_EQ(inbox.at({0, 4}), nullptr);
  EXPECT_EQ(inbox.at({1, 1})->payload, 11);
  inbox.clear();
  EXPECT_EQ(inbox.at({1, 1}), nullptr);
}

TEST(RecentSamples, EpisodesOrderBeforeTicks) {
  RecentSamples<Fake, 2> inbox;
  inbox.put(at(1, 0, 1));   // a later episode at tick 0
  inbox.put(at(0, 50, 2));  // an earlier episode at a later tick: older
  inbox.put(at(1, 1, 3));   // full: (0, 50) goes
  EXPECT_EQ(inbox.at({0, 50}), nullptr);
  EXPECT_EQ(inbox.at({1, 0})->payload, 1);
}

TEST(RecentSamples, NewestAfterATickSkipsWhatWasServed) {
  RecentSamples<Fake, 4> inbox;
  EXPECT_EQ(inbox.newest_after(nullptr), inbox.kSlots);
  inbox.put(at(0, 3, 3));
  inbox.put(at(0, 5, 5));
  inbox.put(at(0, 4, 4));
  const auto newest = inbox.newest_after(nullptr);
  ASSERT_NE(newest, inbox.kSlots);
  EXPECT_EQ(inbox.samples[newest].payload, 5);
  const TickKey served{0, 4};
  EXPECT_EQ(inbox.samples[inbox.newest_after(&served)].payload, 5);
  EXPECT_TRUE(inbox.any_after(served));
  const TickKey last{0, 5};
  EXPECT_EQ(inbox.newest_after(&last), inbox.kSlots);
  EXPECT_FALSE(inbox.any_after(last));
  EXPECT_TRUE(inbox.any_after({0, 2}));
}

}  // namespace
}  // namespace mapless::dds
