#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "mapless/common/args.hpp"
#include "commands.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/trainer.hpp"

namespace mapless::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void request_stop(int) { g_stop.store(true); }

constexpr const char* kUsage =
    "usage: mapless train --config FILE [--out DIR] [--steps N] [--seed S] [--init ROBOT=CHECKPOINT]...\n";

}  // namespace

int train_command(const std::vector<std::string>& argv) {
  // --init may repeat: collect its values before the generic parser sees the rest.
  std::vector<std::string> rest;
  auto init = take_robot_paths(argv, "--init", rest);
  if (!init.ok()) {
    std::cerr << "mapless train: " << init.status().message() << "\n" << kUsage;
    return 2;
  }
  auto args = Args::parse(rest, {{"config", true}, {"out", true}, {"steps", true}, {"seed", true}});
  if (!args.ok()) {
    std::cerr << "mapless train: " << args.status().message() << "\n" << kUsage;
    return 2;
  }
  if (!args->has("config")) {
    std::cerr << "mapless train: --config FILE is required\n" << kUsage;
    return 2;
  }
  auto experiment = load_experiment(*args->get("config"));
  if (!experiment.ok()) {
    std::cerr << "mapless train: " << experiment.status().message() << "\n";
    return 1;
  }
  TrainOptions options;
  options.init = init.value();
  options.out_dir = args->get("out").value_or("runs/" + (experiment->config.name().empty() ? std::string("train") : experiment->config.name()));
  if (args->has("steps")) {
    const auto steps = args->get_int("steps", 0, 1, 1000000000000LL);
    if (!steps.ok()) {
      std::cerr << "mapless train: " << steps.status().message() << "\n";
      return 2;
    }
    options.total_steps = *steps;
  }
  if (args->has("seed")) {
    const auto seed = args->get_u64("seed", 0);
    if (!seed.ok()) {
      std::cerr << "mapless train: " << seed.status().message() << "\n";
      return 2;
    }
    options.seed = *seed;
  }
  const auto& world = experiment->config.world();
  auto maps = load_world_maps(experiment->map_files, world);
  if (!maps.ok()) {
    std::cerr << "mapless train: " << maps.status().message() << "\n";
    return 1;
  }
  try {
    Trainer trainer(experiment.value(), std::move(maps).value(), options);
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    std::fprintf(stderr, "mapless train: %s, %d robot(s), writing to %s\n", experiment->config.name().c_str(),
                 trainer.num_robots(), options.out_dir.c_str());
    const Status s = trainer.run(&g_stop);
    if (!s.is_ok()) {
      std::cerr << "mapless train: " << s.message() << "\n";
      return 1;
    }
    std::printf("trained %lld env steps, %zu episodes; last 100 episodes: exploration rate %.3f, success %.2f; checkpoints in %s\n",
                static_cast<long long>(trainer.env_steps()), trainer.episodes().size(), trainer.recent_exploration_rate(100),
                trainer.recent_success_rate(100), options.out_dir.c_str());
    return g_stop.load() ? 130 : 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless train: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mapless::cli
