#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/team_env.hpp"

namespace mapless::cli {
namespace {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
};

MeanStd mean_std(const std::vector<double>& v) {
  MeanStd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.std += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(v.size()));
  return m;
}

}  // namespace

int random_walk_command(const std::vector<std::string>& argv) {
  auto args = Args::parse(argv, {{"config", true}, {"episodes", true}, {"seed", true}, {"map", true}, {"record", true}});
  if (!args.ok()) {
    std::cerr << "mapless random-walk: " << args.status().message()
              << "\nusage: mapless random-walk --config FILE [--episodes N] [--seed S] [--map PATH] [--record OUT]\n";
    return 2;
  }
  const auto config_path = args->get("config");
  if (!config_path) {
    std::cerr << "mapless random-walk: --config FILE is required\n";
    return 2;
  }
  const auto episodes = args->get_int("episodes", 1, 1, 1000000);
  if (!episodes.ok()) {
    std::cerr << "mapless random-walk: " << episodes.status().message() << "\n";
    return 2;
  }
  auto experiment = load_experiment(*config_path);
  if (!experiment.ok()) {
    std::cerr << "mapless random-walk: " << experiment.status().message() << "\n";
    return 1;
  }
  const auto seed = args->get_u64("seed", experiment->config.seed());
  if (!seed.ok()) {
    std::cerr << "mapless random-walk: " << seed.status().message() << "\n";
    return 2;
  }
  std::vector<std::string> maps = experiment->map_files;
  if (const auto m = args->get("map")) {
    auto resolved = resolve_map_paths({*m}, "", "--map");
    if (!resolved.ok()) {
      std::cerr << "mapless random-walk: " << resolved.status().message() << "\n";
      return 1;
    }
    maps = std::move(resolved).value();
  }
  const auto& world = experiment->config.world();
  auto models = load_map_models(maps, world.laser_range_m(), world.exploration_radius_m());
  if (!models.ok()) {
    std::cerr << "mapless random-walk: " << models.status().message() << "\n";
    return 1;
  }
  try {
    TeamEnv env(std::move(models).value(), experiment->config);
    const int n = env.num_robots();
    std::printf("mapless random-walk: %s, %d robot(s), %zu map(s), laser %.1f m, radius %.1f m, budget %s\n",
                experiment->config.name().c_str(), n, maps.size(), world.laser_range_m(), world.exploration_radius_m(),
                world.max_path_m() > 0 ? (std::to_string(world.max_path_m()) + " m of path").c_str()
                                       : (std::to_string(world.max_episode_steps()) + " steps").c_str());
    std::vector<double> rates, paths;
    record::Episode record;
    for (int e = 0; e < *episodes; ++e) {
      const std::uint64_t episode_seed = hash_seed(*seed, static_cast<std::uint64_t>(e));
      auto summary = run_episode(env, episode_seed, random_walk_policy(episode_seed, n), args->has("record") ? &record : nullptr);
      if (!summary.ok()) {
        std::cerr << "mapless random-walk: episode " << e + 1 << ": " << summary.status().message() << "\n";
        return 1;
      }
      rates.push_back(summary->exploration_rate);
      double mean_path = 0.0;
      for (double p : summary->path_length_m) mean_path += p / n;
      paths.push_back(mean_path);
      std::printf("episode %d: map %s, exploration rate %.3f, path length per robot %.2f m, %d steps%s\n", e + 1,
                  env.world().map().grid().source.c_str(), summary->exploration_rate, mean_path, summary->steps,
                  summary->success ? ", success" : (summary->collided ? ", collision" : ""));
      if (e == 0 && args->has("record")) {
        std::string text;
        google::protobuf::TextFormat::PrintToString(record, &text);
        std::ofstream out(*args->get("record"));
        out << text;
        if (!out) {
          std::cerr << "mapless random-walk: cannot write record " << *args->get("record") << "\n";
          return 1;
        }
      }
    }
    const auto r = mean_std(rates), p = mean_std(paths);
    std::printf("random walk over %lld episode(s): exploration rate %.3f (std %.3f), path length per robot %.2f m (std %.2f)\n",
                static_cast<long long>(*episodes), r.mean, r.std, p.mean, p.std);
  } catch (const BuildError& e) {
    std::cerr << "mapless random-walk: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace mapless::cli
