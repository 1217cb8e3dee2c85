#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/frontier.hpp"
#include "mapless/trainer/openings_policy.hpp"
#include "mapless/view/mcap_writer.hpp"
#include "mapless/view/scene.hpp"

namespace mapless::cli {
namespace {

int fail(const std::string& command, const std::string& message, int code) {
  std::cerr << command << ": " << message << "\n";
  return code;
}

// Simulated time in a recording: one step every 100 ms, episodes one after the other.
constexpr std::uint64_t kStepNs = 100'000'000;

// Records an evaluation into an MCAP file: every step's frame (with each robot's own trajectory
// vector, what it broadcasts), each episode's summary and the links' figures after it.
struct EvalRecording {
  view::SceneEncoder encoder;
  view::McapWriter writer;
  std::uint64_t steps = 0;
  Status status;
  std::vector<view::EncodedMessage> messages;

  EvalRecording(int robots, const std::string& path) : encoder(robots, -1), writer(path) {
    view::add_channels(writer, encoder.channels());
  }

  void observe(const TeamEnv& env, int episode, const EpisodeSummary* finished) {
    if (!status.is_ok()) return;
    messages.clear();
    const auto e = static_cast<std::uint32_t>(episode);
    if (finished == nullptr) {
      view::Frame frame = view::world_frame(env.world(), 0, e, ++steps * kStepNs);
      for (int r = 0; r < env.num_robots(); ++r) {
        const auto& traj = env.module(r).trajectory();
        frame.robots[static_cast<size_t>(r)].trajectory_m = traj.values().first(2 * static_cast<size_t>(traj.size()));
        for (int j = 0; j < env.num_robots(); ++j) {
          if (const auto got = env.module(r).received(j); !got.empty())
            frame.robots[static_cast<size_t>(r)].received_m.emplace_back(j, got);
        }
      }
      encoder.encode(frame, messages);
    } else {
      encoder.encode_episode({{"env", 0},
                              {"episode", episode},
                              {"steps", finished->steps},
                              {"exploration_rate", finished->exploration_rate},
                              {"success", finished->success},
                              {"collided", finished->collided},
                              {"path_length_m", finished->path_length_m}},
                             steps * kStepNs, messages);
      nlohmann::json links = nlohmann::json::array();
      for (int to = 0; to < env.num_robots(); ++to) {
        for (int from = 0; from < env.num_robots(); ++from) {
          if (from == to) continue;
          const auto& loss = env.comm(to).loss();
          // In one process every trajectory sent arrives; the loss model decides the rest.
          links.push_back({{"from", from},
                           {"to", to},
                           {"sent", loss.decided(from, to)},
                           {"arrived", loss.decided(from, to)},
                           {"decided", loss.decided(from, to)},
                           {"let_through", loss.delivered_count(from, to)}});
        }
      }
      encoder.encode_links({{"episode", episode}, {"links", links}}, steps * kStepNs, messages);
    }
    status = view::write_messages(writer, messages);
  }
};

}  // namespace

int eval_command(const std::vector<std::string>& argv, bool random_walk) {
  const std::string command = random_walk ? "mapless random-walk" : "mapless eval";
  CLI::App cli(
      random_walk
          ? "Runs random-walk episodes in one process and prints each episode's exploration rate and path length."
          : "Evaluates the experiment's policies (or a baseline) over N episodes in one process and prints "
            "the table: exploration rate, path length per robot, success and collision rates.",
      command);
  std::string config, map, seed_arg, json, baseline, row, note, records, png, mcap, openings_policy_path;
  int episodes = random_walk ? 1 : 50;
  int robots = 0;
  bool greedy = false, verbose = false, split_collisions = false;
  std::map<int, std::string> policies;
  cli.add_option("--config", config, "experiment file (Protobuf text format)")->required()->type_name("FILE");
  cli.add_option("--map", map, "map file or folder of maps instead of the experiment's")->type_name("PATH");
  cli.add_option("--episodes", episodes, "episodes to run")->check(integer_in(1, 1000000))->capture_default_str();
  cli.add_option("--seed", seed_arg, "random seed (default: the experiment's)")
      ->check(unsigned_integer())
      ->type_name("S");
  cli.add_option("--records", records, "write every episode's record (Protobuf text) into this folder")
      ->type_name("DIR");
  cli.add_option("--png", png, "write a picture of the first episode")->type_name("OUT.png");
  cli.add_option("--mcap", mcap, "record every episode, step by step, into an MCAP file (docs/watching.md)")
      ->type_name("OUT.mcap");
  cli.add_option(
         "--robots", robots,
         "team size instead of world.num_robots: for baselines, or a policy for any team size (team.share_policy)")
      ->check(integer_in(1, 16));
  cli.add_option("--row", row, "print one markdown row labelled LABEL instead of the table (deploy/results.sh)")
      ->type_name("LABEL");
  cli.add_option("--note", note, "with --row: the row's note column")->type_name("TEXT");
  std::string avoidance = "on";
  cli.add_option("--teammate-avoidance", avoidance,
                 "baselines: on, a robot never moves into or next to a teammate's last heard position (the rule of "
                 "exploration.mask_teammate_moves, from what its module received); off, the random walk as before, "
                 "and frontier too with --frontier-assignment nearest (the openings explorer always avoids)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  std::string assignment = "utility";
  cli.add_option("--frontier-assignment", assignment,
                 "--baseline frontier: how the team shares its frontiers: nearest (each robot the nearest one no robot "
                 "before it claimed, as the tables before 2026-12-24 ran it), minpos (the frontier where it ranks best "
                 "among the robots by "
                 "distance, Bautin et al. 2012) or utility (utility discounted near assigned targets, Burgard et al. "
                 "2005)")
      ->check(CLI::IsMember({"nearest", "minpos", "utility"}))
      ->capture_default_str();
  std::string frontier_maps = "shared";
  MapSharingOptions sharing;
  cli.add_option("--frontier-maps", frontier_maps,
                 "--baseline frontier: shared (one grid the whole team writes, free and never lost), sent (each robot "
                 "its own grid, from its scans and the map updates its teammates send through the communication "
                 "module, with the experiment's loss and delay) or own (each its own grid, nothing sent)")
      ->check(CLI::IsMember({"shared", "sent", "own"}))
      ->capture_default_str();
  cli.add_option(
         "--map-history", sharing.history_ticks,
         "--frontier-maps sent: a message also carries the sender's scans of this many ticks before (more bytes, "
         "fewer updates lost)")
      ->check(integer_in(0, 16))
      ->capture_default_str();
  cli.add_option("--map-keyframe-ticks", sharing.keyframe_ticks,
                 "--frontier-maps sent: every this many ticks a message also carries the sender's whole grid, 2 bits a "
                 "cell, healing what was lost; 0 = never")
      ->check(integer_in(0, 100000))
      ->capture_default_str();
  cli.add_flag(
      "--split-collisions", split_collisions,
      "with --row: two collision columns, episodes with a robot moving into an obstacle and into another robot");
  if (!random_walk) {
    cli.add_option("--json", json, "also write the summary as JSON (schema: docs/json.md)")->type_name("OUT");
    cli.add_option("--baseline", baseline, "a baseline instead of the policies")
        ->check(CLI::IsMember({"random", "frontier", "openings"}));
    cli.add_option("--openings-policy", openings_policy_path,
                   "--baseline openings: each robot's opening chosen by this learned policy (mapless train-openings), "
                   "its most likely choice with --greedy, else drawn")
        ->type_name("FILE");
    cli.add_flag("--greedy", greedy, "take the most likely move instead of sampling");
    add_robot_paths(cli, "--policy", policies, "policy of robot ROBOT instead of the experiment's (repeatable)");
    cli.add_flag("--verbose", verbose, "one line per episode too");
  }
  if (auto code = parse_command_line(cli, argv)) return *code;
  if (random_walk) baseline = "random";
  auto experiment = load_experiment(config);
  if (!experiment.ok()) return fail(command, experiment.status().message(), 1);
  if (robots > 0) {
    if (baseline.empty() && !experiment->config.team().share_policy()) {
      return fail(
          command,
          "--robots " + std::to_string(robots) + ": " + config +
              " gives each robot a network of its own; a policy for any team size needs team { share_policy: true } "
              "(baselines take --robots with any experiment)",
          2);
    }
    experiment->config.mutable_world()->set_num_robots(robots);
  }
  // The baselines decide every cell: macro moves are the learned policy's.
  if (!baseline.empty()) experiment->config.mutable_exploration()->set_move_cells(1);
  if (baseline == "openings") prepare_openings_experiment(experiment->config);
  std::optional<OpeningScorer> opening_scorer;
  if (!openings_policy_path.empty()) {
    if (baseline != "openings") {
      std::cerr << "mapless eval: --openings-policy goes with --baseline openings\n";
      return 2;
    }
    auto p = load_opening_policy(openings_policy_path);
    if (!p.ok()) {
      std::cerr << "mapless eval: " << p.status().message() << "\n";
      return 1;
    }
    auto s = OpeningScorer::from_proto(p.value(), openings_policy_path);
    if (!s.ok()) {
      std::cerr << "mapless eval: " << s.status().message() << "\n";
      return 1;
    }
    opening_scorer = std::move(s).value();
  }
  const std::uint64_t seed = seed_arg.empty() ? experiment->config.seed() : std::stoull(seed_arg);
  std::vector<std::string> maps = experiment->map_files;
  if (!map.empty()) {
    auto resolved = resolve_map_paths({map}, "", "--map");
    if (!resolved.ok()) return fail(command, resolved.status().message(), 1);
    maps = std::move(resolved).value();
  }
  const auto& world = experiment->config.world();
  std::vector<std::string> map_notes;
  auto models = load_world_maps(maps, world, false, &map_notes);
  if (!models.ok()) return fail(command, models.status().message(), 1);
  for (const auto& line : map_notes) std::cerr << command << ": " << line << "\n";
  try {
    TeamEnv env(std::move(models).value(), experiment->config);
    const int n = env.num_robots();
    TeamPolicy policy;
    std::string method;
    std::unique_ptr<FrontierMapSharing> map_sharing;    // outlives `policy`, which refers to it
    std::shared_ptr<OpeningActionTally> opening_tally;  // with the opening action: what it moved
    const bool avoid = avoidance == "on";
    if (baseline == "random") {
      policy = random_walk_policy(seed, n, avoid);
      method = avoid ? "random walk, teammate avoidance" : "random walk";
    } else if (baseline == "frontier") {
      const FrontierAssignment a = assignment == "minpos"    ? FrontierAssignment::kMinPos
                                   : assignment == "utility" ? FrontierAssignment::kUtilityDiscount
                                                             : FrontierAssignment::kNearest;
      method = std::string("frontier baseline") + (a == FrontierAssignment::kNearest ? "" : ", " + assignment) +
               (avoid ? ", teammate avoidance" : "");
      if (frontier_maps == "shared") {
        policy = frontier_policy(experiment->config.world(), seed, avoid, a);
      } else {
        sharing.share = frontier_maps == "sent";
        map_sharing = std::make_unique<FrontierMapSharing>(experiment->config.world(), seed, avoid, a, sharing);
        policy = map_sharing->policy();
        method += sharing.share ? ", maps sent (history " + std::to_string(sharing.history_ticks) +
                                      ", keyframe every " + std::to_string(sharing.keyframe_ticks) + " ticks)"
                                : ", maps not shared";
      }
    } else if (baseline == "openings" && !openings_policy_path.empty()) {
      policy = learned_openings_policy(seed, *opening_scorer, greedy);
      method = std::string("openings explorer (map-free, learned choice of opening") +
               (greedy ? ", greedy)" : ", sampling)");
    } else if (baseline == "openings") {
      policy = openings_policy(seed);
      method = "openings explorer (map-free, hand-made)";
    } else {
      std::vector<Actor> actors;
      for (int r = 0; r < n; ++r) {
        std::string path;
        // One network for the team: --policy 0=... is every robot's.
        const int key = experiment->config.team().share_policy() ? 0 : r;
        if (const auto it = policies.find(key); it != policies.end()) {
          path = it->second;
        } else if (!robot_config(experiment->config, r).policy().empty()) {
          path = resolve_experiment_path(experiment.value(), robot_config(experiment->config, r).policy());
        } else {
          return fail(command,
                      "robot " + std::to_string(r) + " has no policy: set robot[" + std::to_string(r) +
                          "].policy in the experiment or pass --policy " + std::to_string(r) + "=CHECKPOINT",
                      1);
        }
        auto actor = load_policy(path, env.state_size(r));
        if (!actor.ok()) return fail(command, "robot " + std::to_string(r) + ": " + actor.status().message(), 1);
        if (actor->head.sizes().back() > policy_actions(experiment->config)) {
          return fail(
              command,
              "robot " + std::to_string(r) + ": " + path + ": a policy with the opening action (" +
                  std::to_string(actor->head.sizes().back()) +
                  " outputs): run it with an experiment that sets exploration.seen.opening_action (and its memory)",
              1);
        }
        actors.push_back(std::move(actor).value());
      }
      auto choice = load_opening_choice(experiment.value());
      if (!choice.ok()) return fail(command, choice.status().message(), 1);
      if (policy_actions(experiment->config) > kNumActions) opening_tally = std::make_shared<OpeningActionTally>();
      policy = network_policy(std::move(actors), greedy, seed, choice->has_value() ? &**choice : nullptr,
                              experiment->config.exploration().seen().opening_action_steps(), opening_tally);
      method = greedy ? "policy, greedy" : "policy, sampling";
    }
    // A picture needs the first episode's record: keep records in a temporary folder if none was asked.
    std::filesystem::path tmp_records;
    if (records.empty() && !png.empty()) {
      tmp_records = std::filesystem::temp_directory_path() / ("mapless_eval_" + std::to_string(::getpid()));
      records = tmp_records.string();
    }
    std::unique_ptr<EvalRecording> recording;
    EvalObserver observer;
    if (!mcap.empty()) {
      recording = std::make_unique<EvalRecording>(n, mcap);
      observer = [&recording](const TeamEnv& watched, int e, const EpisodeSummary* finished) {
        recording->observe(watched, e, finished);
      };
    }
    auto summary = evaluate(env, policy, episodes, seed, records, observer);
    if (recording) {
      Status closed = recording->status.is_ok() ? recording->writer.close() : recording->status;
      if (!closed.is_ok()) return fail(command, "--mcap: " + closed.message(), 1);
      if (summary.ok())
        std::fprintf(stderr, "%s: recorded %llu messages of %d episode(s) into %s\n", command.c_str(),
                     static_cast<unsigned long long>(recording->writer.message_count()), episodes, mcap.c_str());
    }
    if (summary.ok() && !png.empty()) {
      const auto s = render_record_file(experiment->config,
                                        (std::filesystem::path(records) / "episode_0.pbtxt").string(), png, 16);
      if (!tmp_records.empty()) std::filesystem::remove_all(tmp_records);
      if (!s.is_ok()) return fail(command, s.message(), 1);
    }
    if (!summary.ok()) return fail(command, summary.status().message(), 1);
    const auto& s = summary.value();
    // What a frontier robot's map updates cost, beside the trajectory every robot sends.
    const double map_bytes =
        map_sharing && map_sharing->robot_ticks() > 0
            ? static_cast<double>(map_sharing->bytes_sent()) / static_cast<double>(map_sharing->robot_ticks())
            : 0.0;
    if (random_walk || verbose) {
      for (size_t e = 0; e < s.per_episode.size(); ++e) {
        const auto& ep = s.per_episode[e];
        double path = 0;
        for (double p : ep.path_length_m) path += p / n;
        std::printf("episode %zu: exploration rate %.3f, path length per robot %.2f m, %d steps%s\n", e + 1,
                    ep.exploration_rate, path, ep.steps, ep.success ? ", success" : (ep.collided ? ", collision" : ""));
      }
    }
    if (!row.empty() && split_collisions) {
      // label | rate | path | success | walls | robots | note (deploy/sweeps/general.sh).
      std::printf("| %s | %.3f ± %.3f | %.2f ± %.2f | %.2f | %.2f | %.2f | %s |\n", row.c_str(),
                  s.exploration_rate.mean, s.exploration_rate.std, s.path_length_m.mean, s.path_length_m.std,
                  s.success_rate, s.wall_collision_rate, s.robot_collision_rate, note.c_str());
    } else if (!row.empty()) {
      // One markdown row for deploy/results.sh: label | rate | path | success | collisions | note.
      std::printf("| %s | %.3f ± %.3f | %.2f ± %.2f | %.2f | %.2f | %s |\n", row.c_str(), s.exploration_rate.mean,
                  s.exploration_rate.std, s.path_length_m.mean, s.path_length_m.std, s.success_rate, s.collision_rate,
                  note.c_str());
    } else if (random_walk) {
      std::printf(
          "random walk over %d episode(s): exploration rate %.3f (std %.3f), path length per robot %.2f m (std %.2f)\n",
          s.episodes, s.exploration_rate.mean, s.exploration_rate.std, s.path_length_m.mean, s.path_length_m.std);
    } else {
      std::printf("%s: %d robot(s), %d episodes, %s, seed %llu\n", experiment->config.name().c_str(), n, s.episodes,
                  method.c_str(), static_cast<unsigned long long>(seed));
      std::printf("| exploration rate mean | std | path length per robot (m) mean | std | success | collisions |\n");
      std::printf("|---|---|---|---|---|---|\n");
      std::printf("| %.3f | %.3f | %.2f | %.2f | %.2f | %.2f |\n", s.exploration_rate.mean, s.exploration_rate.std,
                  s.path_length_m.mean, s.path_length_m.std, s.success_rate, s.collision_rate);
      std::printf("steps per episode %.1f (std %.1f); to finish, over the successful episodes (the makespan): ",
                  s.steps.mean, s.steps.std);
      if (s.success_rate > 0) {
        std::printf("%.1f (std %.1f)\n", s.makespan_steps.mean, s.makespan_steps.std);
      } else {
        std::printf("none succeeded\n");
      }
    }
    if (opening_tally && row.empty()) {
      std::printf("the opening action (the map-free explorer's move) made %.1f %% of the robots' steps\n",
                  100.0 * opening_tally->share());
    }
    if (map_sharing && row.empty()) {
      std::printf("bytes a robot sent a tick: %d of trajectory, %.0f of map updates (mean; the largest message %d)\n",
                  s.message_bytes, map_bytes, map_sharing->most_bytes());
    }
    if (!json.empty()) {
      nlohmann::json j = to_json(s);
      if (opening_tally) j["opening_action_share"] = opening_tally->share();
      if (map_sharing) {
        j["map_bytes_per_robot_per_tick"] = map_bytes;
        j["map_message_most_bytes"] = map_sharing->most_bytes();
      }
      if (auto w = write_json_file(json, j); !w.is_ok()) return fail(command, w.message(), 1);
    }
  } catch (const BuildError& e) {
    return fail(command, e.what(), 1);
  }
  return 0;
}

}  // namespace mapless::cli
