#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/stop_signal.hpp"
#include "mapless/trainer/ppo.hpp"
#include "mapless/trainer/trainer.hpp"

namespace mapless::cli {

int train_command(const std::vector<std::string>& argv) {
  keep_freed_memory();  // best effort: updates then reuse warm pages (see ppo.hpp)
  CLI::App cli(
      "Trains every learning robot's policy with PPO in one process; writes checkpoints, CSV metrics "
      "and TensorBoard files into --out.",
      "mapless train");
  std::string config, seed;
  TrainOptions options;
  std::int64_t steps = 0;
  cli.add_option("--config", config, "experiment file (Protobuf text format)")->required()->type_name("FILE");
  cli.add_option("--out", options.out_dir, "folder of the checkpoints and metrics (default: runs/NAME)")
      ->type_name("DIR");
  auto* steps_opt = cli.add_option("--steps", steps, "environment steps to train for (default: train.total_steps)")
                        ->check(integer_in(1, 1000000000000LL))
                        ->type_name("N");
  cli.add_option("--seed", seed, "random seed (default: the experiment's)")->check(unsigned_integer())->type_name("S");
  add_robot_paths(cli, "--init", options.init, "start robot ROBOT from this checkpoint (fine-tuning; repeatable)");
  std::string json;
  cli.add_option("--json", json, "also write a summary of the run as JSON (schema: docs/json.md)")->type_name("OUT");
  int threads = 0;
  auto* threads_opt =
      cli.add_option("--threads", threads, "threads collecting the rollouts; 0: every core (default: train.threads)")
          ->check(integer_in(0, 64))
          ->type_name("N");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless train: " << experiment.status().message() << "\n";
    return 1;
  }
  if (options.out_dir.empty()) {
    options.out_dir = "runs/" + (experiment->config.name().empty() ? std::string("train") : experiment->config.name());
  }
  if (steps_opt->count() > 0) options.total_steps = steps;
  if (!seed.empty()) options.seed = std::stoull(seed);
  if (threads_opt->count() > 0) options.threads = threads;
  const auto& world = experiment->config.world();
  std::vector<std::string> map_notes;
  const auto load_t0 = std::chrono::steady_clock::now();
  auto maps = load_world_maps(experiment->map_files, world, true, &map_notes);
  if (!maps.ok()) {
    std::cerr << "mapless train: " << maps.status().message() << "\n";
    return 1;
  }
  for (const auto& note : map_notes) std::cerr << "mapless train: " << note << "\n";
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_t0).count();
  try {
    Trainer trainer(experiment.value(), std::move(maps).value(), options);
    const auto& stop = install_stop_handler();
    std::string robots = std::to_string(trainer.num_robots()) + " robot(s)";
    const int lo = team_sizes(experiment->config).first;
    if (lo != trainer.num_robots()) robots = "teams of " + std::to_string(lo) + " to " + robots;
    if (experiment->config.team().share_policy()) robots += ", one shared network";
    std::fprintf(stderr, "mapless train: %s, %s, %d thread(s), writing to %s\n", experiment->config.name().c_str(),
                 robots.c_str(), trainer.threads(), options.out_dir.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = trainer.run(&stop);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s.is_ok()) {
      std::cerr << "mapless train: " << s.message() << "\n";
      return 1;
    }
    std::printf(
        "trained %lld env steps, %zu episodes; last 100 episodes: exploration rate %.3f, success %.2f; checkpoints in "
        "%s\n",
        static_cast<long long>(trainer.env_steps()), trainer.episodes().size(), trainer.recent_exploration_rate(100),
        trainer.recent_success_rate(100), options.out_dir.c_str());
    std::printf(
        "time: %.1f s loading the maps, %.1f s collecting rollouts, %.1f s updating the networks, %.1f s in all\n",
        load_s, trainer.collect_seconds(), trainer.update_seconds(), load_s + wall_s);
    if (!json.empty()) {
      const nlohmann::json j = {{"experiment", experiment->config.name()},
                                {"env_steps", trainer.env_steps()},
                                {"episodes", trainer.episodes().size()},
                                {"threads", trainer.threads()},
                                {"wall_s", wall_s},
                                {"load_s", load_s},
                                {"collecting_s", trainer.collect_seconds()},
                                {"updating_s", trainer.update_seconds()},
                                {"env_steps_per_s", static_cast<double>(trainer.env_steps()) / std::max(wall_s, 1e-9)},
                                {"exploration_rate_last_100", trainer.recent_exploration_rate(100)},
                                {"success_rate_last_100", trainer.recent_success_rate(100)},
                                {"opening_action_share", trainer.opening_action_share()},
                                {"opening_action_share_last_rollout", trainer.last_opening_action_share()},
                                {"stopped", stop.load()}};
      if (auto w = write_json_file(json, j); !w.is_ok()) {
        std::cerr << "mapless train: " << w.message() << "\n";
        return 1;
      }
    }
    return stop.load() ? 130 : 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless train: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mapless::cli
