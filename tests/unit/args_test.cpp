#include "mapless/common/args.hpp"

#include <gtest/gtest.h>

namespace mapless {
namespace {

TEST(Args, ParsesValuesAndFlags) {
  auto a = Args::parse({"--config", "x.pbtxt", "--greedy", "--episodes", "5"},
                       {{"config", true}, {"greedy", false}, {"episodes", true}});
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(*a->get("config"), "x.pbtxt");
  EXPECT_TRUE(a->has("greedy"));
  EXPECT_EQ(a->get_int("episodes", 1, 1, 10).value(), 5);
  EXPECT_EQ(a->get_int("missing", 3, 1, 10).value(), 3);
}

TEST(Args, RefusesUnknownMissingValueAndPositional) {
  EXPECT_NE(Args::parse({"--nope"}, {{"config", true}}).status().message().find("unknown option '--nope'"),
            std::string::npos);
  EXPECT_NE(Args::parse({"--config"}, {{"config", true}}).status().message().find("needs a value"), std::string::npos);
  EXPECT_NE(Args::parse({"stray"}, {{"config", true}}).status().message().find("unexpected argument 'stray'"),
            std::string::npos);
}

TEST(Args, IntegerOutOfRangeOrMalformedNamesTheOption) {
  auto a = Args::parse({"--episodes", "0", "--seed", "-4"}, {{"episodes", true}, {"seed", true}});
  ASSERT_TRUE(a.ok());
  const auto e = a->get_int("episodes", 1, 1, 10);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("--episodes"), std::string::npos);
  EXPECT_NE(e.status().message().find("[1, 10]"), std::string::npos);
  EXPECT_FALSE(a->get_u64("seed", 0).ok());
  auto b = Args::parse({"--episodes", "3x"}, {{"episodes", true}});
  EXPECT_FALSE(b->get_int("episodes", 1, 1, 10).ok());
}

}  // namespace
}  // namespace mapless
