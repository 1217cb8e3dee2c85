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

}  // namespace mapless
