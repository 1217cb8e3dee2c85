#include "mapless/trainer/openings_policy.hpp"

#include <memory>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless {

void prepare_openings_experiment(config::Experiment& experiment) {
  auto* x = experiment.mutable_exploration();
  if (x->seen().viewpoints() == 0) {
    x->mutable_seen()->set_viewpoints(kOpeningsDefaultViewpoints);
    x->mutable_seen()->set_broadcast_viewpoints(kOpeningsDefaultBroadcast);
  }
  x->set_mask_collision_moves(true);
  x->set_mask_teammate_moves(true);
}

TeamPolicy openings_policy(std::uint64_t seed, OpeningsExplorerConfig config) {
  struct Robot {
    OpeningsExplorer explorer;
    Rng rng;
  };
  auto robots = std::make_shared<std::vector<Robot>>();
  auto mates = std::make_shared<std::vector<Point2>>();
  return [robots, mates, seed, config](const TeamEnv& env, std::span<Action> actions) {
    const int n = env.num_robots();
    if (env.last().step == 0 || static_cast<int>(robots->size()) != n) {
      robots->clear();
      for (int r = 0; r < n; ++r) {
        robots->push_back(
            {OpeningsExplorer(config), Rng(hash_seed(seed, 0x4f50454eULL, static_cast<std::uint64_t>(r)))});
      }
    }
    for (int r = 0; r < n; ++r) {
      const ExplorationModule& m = env.module(r);
      const SeenMemory* memory = m.seen_memory();
      if (memory == nullptr) throw BuildError("the openings explorer needs exploration.seen.viewpoints > 0");
      mates->clear();
      for (int j = 0; j < n; ++j) {
        if (const auto got = m.received(j); got.size() >= 2) mates->push_back({got[0], got[1]});
      }
      const RobotStep& rs = env.last().robots[static_cast<size_t>(r)];
      const std::uint8_t allowed = m.action_mask();
      auto& robot = (*robots)[static_cast<size_t>(r)];
      actions[static_cast<size_t>(r)] =
          robot.explorer.act(*memory, m.trajectory().point(0), rs.scan, allowed, *mates, robot.rng);
    }
  };
}

}  // namespace mapless
