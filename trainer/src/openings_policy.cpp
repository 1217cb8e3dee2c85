#include "mapless/trainer/openings_policy.hpp"

#include <memory>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless {

TeamPolicy openings_policy(std::uint64_t seed, OpeningsExplorerConfig config) {
  auto robots = std::make_shared<std::vector<OpeningsRobot>>();
  return [robots, seed, config](const TeamEnv& env, std::span<Action> actions) {
    const int n = env.num_robots();
    if (env.last().step == 0 || static_cast<int>(robots->size()) != n) {
      robots->clear();
      for (int r = 0; r < n; ++r) robots->emplace_back(seed, r, config);
    }
    for (int r = 0; r < n; ++r) {
      actions[static_cast<size_t>(r)] =
          (*robots)[static_cast<size_t>(r)].act(env.module(r), env.last().robots[static_cast<size_t>(r)].scan);
    }
  };
}

TeamPolicy learned_openings_policy(std::uint64_t seed, const OpeningScorer& scorer, bool greedy,
                                   OpeningsExplorerConfig config) {
  struct Team {
    std::vector<OpeningsRobot> robots;
    std::vector<Rng> choice_rngs;
    std::vector<ChoicePacing> pacing;
    OpeningScorer scorer;
  };
  auto team = std::make_shared<Team>();
  team->scorer = scorer;
  return [team, seed, greedy, config](const TeamEnv& env, std::span<Action> actions) {
    const int n = env.num_robots();
    if (env.last().step == 0 || static_cast<int>(team->robots.size()) != n) {
      team->robots.clear();
      team->choice_rngs.clear();
      team->pacing.assign(static_cast<size_t>(n), ChoicePacing(team->scorer.decision_steps()));
      for (int r = 0; r < n; ++r) {
        team->robots.emplace_back(seed, r, config);
        team->choice_rngs.emplace_back(hash_seed(seed, 0x43484f53ULL, static_cast<std::uint64_t>(r)));
      }
    }
    for (int r = 0; r < n; ++r) {
      const auto& scan = env.last().robots[static_cast<size_t>(r)].scan;
      OpeningsRobot& robot = team->robots[static_cast<size_t>(r)];
      const auto cands = robot.candidates(env.module(r), scan);
      const int choice = team->pacing[static_cast<size_t>(r)].pick(
          cands, [&] { return team->scorer.choose(cands, greedy, team->choice_rngs[static_cast<size_t>(r)]); });
      actions[static_cast<size_t>(r)] = robot.walk(env.module(r), scan, choice);
    }
  };
}

}  // namespace mapless
