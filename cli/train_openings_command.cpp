#include <google/protobuf/text_format.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/file.hpp"
#include "mapless/common/stop_signal.hpp"
#include "mapless/simulator/map_model.hpp"
#include "mapless/trainer/opening_trainer.hpp"

namespace mapless::cli {

int train_openings_command(const std::vector<std::string>& argv) {
  CLI::App cli("Trains the map-free explorer's choice of opening (a pointer over its openings, walked by its router) "
               "with PPO, starting from the hand rule; writes the policy as text (docs/training.md).",
               "mapless train-openings");
  std::string config, out, json, seed;
  OpeningTrainConfig t;
  cli.add_option("--config", config, "experiment file: maps, world, team sizes, communication")->required()->type_name("FILE");
  cli.add_option("--out", out, "the opening policy to write (text format)")->required()->type_name("FILE");
  cli.add_option("--steps", t.env_steps, "team steps to train for, all environments together (rounded up to whole updates of --envs x 256)")
      ->check(integer_in(1, 1000000000000LL))
      ->type_name("N")
      ->capture_default_str();
  cli.add_option("--envs", t.envs, "environments stepped side by side")->check(integer_in(1, 256))->capture_default_str();
  cli.add_option("--threads", t.threads, "threads stepping them")->check(integer_in(1, 64))->capture_default_str();
  cli.add_option("--learning-rate", t.learning_rate, "Adam's, annealed to 0")->check(CLI::Range(1e-7, 0.5))->capture_default_str();
  cli.add_option("--cell-reward", t.cell_reward, "reward per newly seen cell")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  cli.add_flag("--team-cells", t.team_cells,
               "reward the cells the whole team saw first, shared out over its robots, instead of each robot's own");
  cli.add_option("--metre-cost", t.metre_cost, "cost per metre walked")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  cli.add_option("--temperature-m", t.temperature_m, "the teacher's: logits = -cost / temperature")
      ->check(CLI::Range(1e-3, 100.0))
      ->capture_default_str();
  cli.add_option("--decision-steps", t.decision_steps,
                 "a choice at most every this many steps: in between the robot keeps its opening while it is there")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cli.add_option("--entropy-coef", t.entropy_coef, "entropy bonus of the choice")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cli.add_option("--seed", seed, "random seed (default: the experiment's)")->check(unsigned_integer())->type_name("S");
  cli.add_option("--json", json, "also write a summary of the run as JSON (schema: docs/json.md)")->type_name("OUT");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless train-openings: " << experiment.status().message() << "\n";
    return 1;
  }
  t.seed = seed.empty() ? experiment->config.seed() : std::stoull(seed);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> notes;
  auto maps = load_world_maps(experiment->map_files, experiment->config.world(), true, &notes);
  if (!maps.ok()) {
    std::cerr << "mapless train-openings: " << maps.status().message() << "\n";
    return 1;
  }
  for (const auto& note : notes) std::cerr << "mapless train-openings: " << note << "\n";
  const auto& stop = install_stop_handler();
  OpeningTrainProgress last;
  // As mapless train does: one line rewritten twice a second on a terminal, else a line every 10 s
  // (and the last update's) for a log.
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto train_t0 = std::chrono::steady_clock::now();
  auto last_print = train_t0 - std::chrono::hours(1);
  auto policy = train_opening_scorer(
      std::move(maps).value(), experiment->config, t,
      [&](const OpeningTrainProgress& p) {
        last = p;
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_print).count() < (tty ? 0.5 : 10.0) && p.update < p.updates) return;
        last_print = now;
        const double sps = static_cast<double>(p.env_steps) / std::max(1e-9, std::chrono::duration<double>(now - train_t0).count());
        const double eta_s = static_cast<double>(p.updates - p.update) * static_cast<double>(p.env_steps) / std::max(1, p.update) / std::max(sps, 1e-9);
        std::fprintf(stderr,
                     "%supdate %d/%d  %lld steps  %.0f steps/s  ETA %.0f s  last update's %d episodes: explored %.3f, "
                     "path %.1f m, success %.2f; reward %.3f a decision, entropy %.2f%s",
                     tty ? "\r" : "", p.update, p.updates, p.env_steps, sps, eta_s, p.episodes, p.exploration_rate,
                     p.path_length_m, p.success_rate, p.mean_reward, p.entropy, tty ? "   " : "\n");
        std::fflush(stderr);
      },
      &stop);
  if (tty) std::fputs("\n", stderr);
  if (!policy.ok()) {
    std::cerr << "mapless train-openings: " << policy.status().message() << "\n";
    return 1;
  }
  std::string text;
  google::protobuf::TextFormat::PrintToString(policy.value(), &text);
  if (auto w = write_file_whole(out, text); !w.is_ok()) {
    std::cerr << "mapless train-openings: " << w.message() << "\n";
    return 1;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("trained %lld team steps in %.1f s; last update: explored %.3f, path %.1f m, success %.2f; policy in %s\n",
              static_cast<long long>(policy->env_steps()), wall_s, last.exploration_rate, last.path_length_m,
              last.success_rate, out.c_str());
  if (!json.empty()) {
    const nlohmann::json j = {{"experiment", experiment->config.name()}, {"env_steps", policy->env_steps()},
                              {"wall_s", wall_s},
                              {"exploration_rate_last_update", last.exploration_rate},
                              {"success_rate_last_update", last.success_rate},
                              {"stopped", stop.load()}};
    if (auto w = write_json_file(json, j); !w.is_ok()) {
      std::cerr << "mapless train-openings: " << w.message() << "\n";
      return 1;
    }
  }
  return stop.load() ? 130 : 0;
}

}  // namespace mapless::cli
