#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "mapless/common/args.hpp"
#include "commands.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/frontier.hpp"

namespace mapless::cli {
namespace {

constexpr const char* kUsage =
    "usage: mapless eval --config FILE [--map PATH] [--episodes N] [--seed S] [--json OUT]\n"
    "                    [--baseline random|frontier] [--greedy] [--policy ROBOT=CHECKPOINT]... [--verbose]\n"
    "                    [--row LABEL [--note TEXT]] [--records DIR] [--png OUT]\n";

int fail(const std::string& message, int code) {
  std::cerr << "mapless eval: " << message << "\n";
  if (code == 2) std::cerr << kUsage;
  return code;
}

}  // namespace

int eval_command(const std::vector<std::string>& argv, bool random_walk) {
  std::vector<std::string> rest;
  auto taken = take_robot_paths(argv, "--policy", rest);
  if (!taken.ok()) return fail(taken.status().message(), 2);
  const std::map<int, std::string> policies = taken.value();
  auto args = Args::parse(rest, {{"config", true}, {"map", true}, {"episodes", true}, {"seed", true}, {"json", true},
                                 {"baseline", true}, {"greedy", false}, {"verbose", false},
                                 {"row", true}, {"note", true}, {"records", true}, {"png", true}});
  if (!args.ok()) return fail(args.status().message(), 2);
  if (!args->has("config")) return fail("--config FILE is required", 2);
  const auto episodes = args->get_int("episodes", random_walk ? 1 : 50, 1, 1000000);
  if (!episodes.ok()) return fail(episodes.status().message(), 2);
  const std::string baseline = random_walk ? "random" : args->get("baseline").value_or("");
  if (!baseline.empty() && baseline != "random" && baseline != "frontier") {
    return fail("--baseline '" + baseline + "': expected random or frontier", 2);
  }
  auto experiment = load_experiment(*args->get("config"));
  if (!experiment.ok()) return fail(experiment.status().message(), 1);
  const auto seed = args->get_u64("seed", experiment->config.seed());
  if (!seed.ok()) return fail(seed.status().message(), 2);
  std::vector<std::string> maps = experiment->map_files;
  if (const auto m = args->get("map")) {
    auto resolved = resolve_map_paths({*m}, "", "--map");
    if (!resolved.ok()) return fail(resolved.status().message(), 1);
    maps = std::move(resolved).value();
  }
  const auto& world = experiment->config.world();
  auto models = load_map_models(maps, world.laser_range_m(), world.exploration_radius_m());
  if (!models.ok()) return fail(models.status().message(), 1);
  try {
    TeamEnv env(std::move(models).value(), experiment->config);
    const int n = env.num_robots();
    TeamPolicy policy;
    std::string method;
    if (baseline == "random") {
      policy = random_walk_policy(*seed, n);
      method = "random walk";
    } else if (baseline == "frontier") {
      policy = frontier_policy(experiment->config.world(), *seed);
      method = "frontier baseline";
    } else {
      std::vector<Mlp<float>> actors;
      for (int r = 0; r < n; ++r) {
        std::string path;
        if (const auto it = policies.find(r); it != policies.end()) {
          path = it->second;
        } else if (!robot_config(experiment->config, r).policy().empty()) {
          path = resolve_experiment_path(experiment.value(), robot_config(experiment->config, r).policy());
        } else {
          return fail("robot " + std::to_string(r) + " has no policy: set robot[" + std::to_string(r) +
                          "].policy in the experiment or pass --policy " + std::to_string(r) + "=CHECKPOINT",
                      1);
        }
        auto actor = load_actor(path, env.state_size(r));
        if (!actor.ok()) return fail("robot " + std::to_string(r) + ": " + actor.status().message(), 1);
        actors.push_back(std::move(actor).value());
      }
      policy = network_policy(std::move(actors), args->has("greedy"), *seed);
      method = args->has("greedy") ? "policy, greedy" : "policy, sampling";
    }
    // A picture needs the first episode's record: keep records in a temporary folder if none was asked.
    std::string records = args->get("records").value_or("");
    std::filesystem::path tmp_records;
    if (records.empty() && args->has("png")) {
      tmp_records = std::filesystem::temp_directory_path() / ("mapless_eval_" + std::to_string(::getpid()));
      records = tmp_records.string();
    }
    auto summary = evaluate(env, policy, static_cast<int>(*episodes), *seed, records);
    if (summary.ok() && args->has("png")) {
      const auto s = render_record_file(experiment->config, (std::filesystem::path(records) / "episode_0.pbtxt").string(),
                                        *args->get("png"), 16);
      if (!tmp_records.empty()) std::filesystem::remove_all(tmp_records);
      if (!s.is_ok()) return fail(s.message(), 1);
    }
    if (!summary.ok()) return fail(summary.status().message(), 1);
    const auto& s = summary.value();
    if (random_walk || args->has("verbose")) {
      for (size_t e = 0; e < s.per_episode.size(); ++e) {
        const auto& ep = s.per_episode[e];
        double path = 0;
        for (double p : ep.path_length_m) path += p / n;
        std::printf("episode %zu: exploration rate %.3f, path length per robot %.2f m, %d steps%s\n", e + 1,
                    ep.exploration_rate, path, ep.steps, ep.success ? ", success" : (ep.collided ? ", collision" : ""));
      }
    }
    if (const auto row = args->get("row")) {
      // One markdown row for deploy/results.sh: label | rate | path | success | collisions | note.
      std::printf("| %s | %.3f ± %.3f | %.2f ± %.2f | %.2f | %.2f | %s |\n", row->c_str(), s.exploration_rate.mean,
                  s.exploration_rate.std, s.path_length_m.mean, s.path_length_m.std, s.success_rate, s.collision_rate,
                  args->get("note").value_or("").c_str());
    } else if (random_walk) {
      std::printf("random walk over %d episode(s): exploration rate %.3f (std %.3f), path length per robot %.2f m (std %.2f)\n",
                  s.episodes, s.exploration_rate.mean, s.exploration_rate.std, s.path_length_m.mean, s.path_length_m.std);
    } else {
      std::printf("%s: %d robot(s), %d episodes, %s, seed %llu\n", experiment->config.name().c_str(), n, s.episodes,
                  method.c_str(), static_cast<unsigned long long>(*seed));
      std::printf("| exploration rate mean | std | path length per robot (m) mean | std | success | collisions |\n");
      std::printf("|---|---|---|---|---|---|\n");
      std::printf("| %.3f | %.3f | %.2f | %.2f | %.2f | %.2f |\n", s.exploration_rate.mean, s.exploration_rate.std,
                  s.path_length_m.mean, s.path_length_m.std, s.success_rate, s.collision_rate);
    }
    if (const auto json = args->get("json")) {
      std::ofstream out(*json);
      out << to_json(s);
      if (!out) return fail("cannot write " + *json, 1);
    }
  } catch (const BuildError& e) {
    return fail(e.what(), 1);
  }
  return 0;
}

}  // namespace mapless::cli
