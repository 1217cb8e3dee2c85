#include "mapless/common/command_line.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace mapless {
namespace {

// Runs parse_command_line with std::cerr / std::cout captured.
struct Parsed {
  std::optional<int> code;
  std::string out, err;
};

Parsed parse(CLI::App& app, const std::vector<std::string>& words) {
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  Parsed p;
  p.code = parse_command_line(app, words);
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  p.out = out.str();
  p.err = err.str();
  return p;
}

TEST(CommandLine, ParsesValuesFlagsAndRepeatedRobotPaths) {
  CLI::App app("test", "mapless test");
  std::string config;
  int episodes = 50;
  bool greedy = false;
  std::map<int, std::string> policies;
  app.add_option("--config", config)->required();
  app.add_option("--episodes", episodes)->check(integer_in(1, 100));
  app.add_flag("--greedy", greedy);
  add_robot_paths(app, "--policy", policies, "policy of a robot");
  const auto p = parse(app, {"--config", "x.pbtxt", "--greedy", "--policy", "0=a.ckpt", "--episodes", "5", "--policy", "3=b=c"});
  EXPECT_FALSE(p.code.has_value()) << p.err;
  EXPECT_EQ(config, "x.pbtxt");
  EXPECT_EQ(episodes, 5);
  EXPECT_TRUE(greedy);
  EXPECT_EQ(policies, (std::map<int, std::string>{{0, "a.ckpt"}, {3, "b=c"}}));
}

TEST(CommandLine, HelpListsOptionsWithDefaultsAndExitsZero) {
  CLI::App app("evaluate", "mapless eval");
  int episodes = 50;
  app.add_option("--episodes", episodes, "episodes to run")->check(integer_in(1, 100))->capture_default_str();
  const auto p = parse(app, {"--help"});
  ASSERT_TRUE(p.code.has_value());
  EXPECT_EQ(*p.code, 0);
  EXPECT_NE(p.out.find("--episodes"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("episodes to run"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("50"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("[1, 100]"), std::string::npos) << p.out;
  EXPECT_TRUE(p.err.empty());
}

TEST(CommandLine, UsageErrorsNameTheProgramTheOptionAndTheValue) {
  CLI::App app("test", "mapless eval");
  std::string config;
  int episodes = 1;
  std::map<int, std::string> policies;
  app.add_option("--config", config)->required();
  app.add_option("--episodes", episodes)->check(integer_in(1, 100));
  add_robot_paths(app, "--policy", policies, "");
  struct Case {
    std::vector<std::string> words;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"--nope", "--config", "c"}, "--nope"},
      {{"--config"}, "--config"},
      {{}, "--config is required"},
      {{"--config", "c", "stray"}, "stray"},
      {{"--config", "c", "--episodes", "0"}, "--episodes: '0': expected an integer in [1, 100]"},
      {{"--config", "c", "--episodes", "3x"}, "'3x': expected an integer in [1, 100]"},
      {{"--config", "c", "--episodes", "99999999999999999999"}, "expected an integer"},
      {{"--config", "c", "--policy", "x=a"}, "--policy: 'x=a': expected ROBOT=CHECKPOINT"},
      {{"--config", "c", "--policy", "0="}, "'0=': expected ROBOT=CHECKPOINT"},
      {{"--config", "c", "--policy", "2000=a"}, "'2000=a': expected ROBOT=CHECKPOINT"},
  };
  for (const auto& c : cases) {
    policies.clear();
    const auto p = parse(app, c.words);
    ASSERT_TRUE(p.code.has_value()) << c.expected;
    EXPECT_EQ(*p.code, 2);
    EXPECT_EQ(p.err.rfind("mapless eval: ", 0), 0u) << p.err;
    EXPECT_NE(p.err.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << p.err;
    EXPECT_NE(p.err.find("run 'mapless eval --help'"), std::string::npos) << p.err;
    EXPECT_TRUE(p.out.empty());
  }
}

TEST(CommandLine, UnsignedIntegerRefusesSignsAndOverflow) {
  for (const std::string bad : {"-4", "+4", "", "1.5", "18446744073709551616"}) {
    CLI::App app("t", "t");
    std::string seed;
    app.add_option("--seed", seed)->check(unsigned_integer());
    const auto p = parse(app, {"--seed", bad});
    ASSERT_TRUE(p.code.has_value()) << bad;
    EXPECT_NE(p.err.find("expected an unsigned 64-bit integer"), std::string::npos) << p.err;
  }
  CLI::App app("t", "t");
  std::string seed;
  app.add_option("--seed", seed)->check(unsigned_integer());
  EXPECT_FALSE(parse(app, {"--seed", "18446744073709551615"}).code.has_value());
  EXPECT_EQ(seed, "18446744073709551615");
}

TEST(CommandLine, RobotPathParsing) {
  EXPECT_EQ(parse_robot_path("0=a"), std::make_pair(0, std::string("a")));
  EXPECT_EQ(parse_robot_path("1023=/x/y.ckpt"), std::make_pair(1023, std::string("/x/y.ckpt")));
  for (const std::string bad : {"", "=", "a", "0", "=a", "0=", "-1=a", "1024=a", "1x=a", " 1=a"}) {
    EXPECT_FALSE(parse_robot_path(bad).has_value()) << bad;
  }
}

}  // namespace
}  // namespace mapless
