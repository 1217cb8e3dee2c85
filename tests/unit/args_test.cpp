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

namespace mapless {
namespace {

TEST(Args, RobotPathsAreTakenOutAndMalformedOnesNamed) {
  std::vector<std::string> rest;
  auto p = take_robot_paths({"--config", "x", "--init", "1=a.ckpt", "--init", "0=b.ckpt"}, "--init", rest);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->at(0), "b.ckpt");
  EXPECT_EQ(p->at(1), "a.ckpt");
  EXPECT_EQ(rest, (std::vector<std::string>{"--config", "x"}));
  for (const char* bad : {"x=a", "=a", "1=", "1", "-1=a"}) {
    auto q = take_robot_paths({"--init", bad}, "--init", rest);
    ASSERT_FALSE(q.ok()) << bad;
    EXPECT_NE(q.status().message().find("expected ROBOT=CHECKPOINT"), std::string::npos) << q.status().message();
  }
  EXPECT_FALSE(take_robot_paths({"--init"}, "--init", rest).ok());
}

}  // namespace
}  // namespace mapless
