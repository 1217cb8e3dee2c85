// mapless-trainer: parse, load the experiment, build the trainer, update until done or a signal,
// exit non-zero on failure.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "mapless/common/file.hpp"
#include "mapless/dds/process.hpp"
#include "mapless/dds/trainer_app.hpp"
#include "mapless/trainer/ppo.hpp"

int main(int argc, char** argv) {
  using namespace mapless;
  keep_freed_memory();  // best effort: updates then reuse warm pages (see ppo.hpp)
  CLI::App cli(
      "The trainer process: collects the agents' rollouts over DDS, updates the learning robots' "
      "networks with PPO and publishes the new weights.",
      "mapless-trainer");
  mapless::dds::ProcessArgs process;
  mapless::dds::add_process_options(cli, process);
  mapless::dds::TrainerOptions o;
  std::int64_t steps = 0;
  bool quiet = false;
  cli.add_option("--envs", o.envs, "environments the simulator hosts")
      ->check(integer_in(1, 1024))
      ->capture_default_str();
  auto* steps_opt = cli.add_option("--steps", steps, "environment steps to train for (default: train.total_steps)")
                        ->check(integer_in(1, 1000000000000LL))
                        ->type_name("N");
  cli.add_option("--out", o.out_dir, "folder of the checkpoints and metrics")->type_name("DIR");
  cli.add_flag("--resume", o.resume, "resume from the checkpoints in --out (weights, optimiser state, step)");
  cli.add_flag("--quiet", quiet, "no progress lines");
  std::string json;
  cli.add_option("--json", json, "also write a summary of the run as JSON (schema: docs/json.md)")->type_name("OUT");
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
  auto common = mapless::dds::read_process_options(process);
  if (!common.ok()) {
    std::cerr << "mapless-trainer: " << common.status().message() << "\n";
    return 2;
  }
  if (auto s = mapless::check_trains_over_dds(common->experiment.config, common->experiment.path); !s.is_ok()) {
    std::cerr << "mapless-trainer: " << s.message() << "\n";
    return 2;
  }
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  if (steps_opt->count() > 0) o.total_steps = steps;
  o.progress = !quiet;
  try {
    mapless::dds::TrainerApp app(common->experiment, o);
    const auto& stop = mapless::dds::install_stop_handler();
    if (auto s = app.run(stop); !s.is_ok()) {
      std::cerr << s.message() << "\n";
      return 1;
    }
    std::printf("mapless-trainer: %llu rollouts received, %llu used, %llu stale\n",
                static_cast<unsigned long long>(app.rollouts_received()),
                static_cast<unsigned long long>(app.rollouts_used()),
                static_cast<unsigned long long>(app.stale_rollouts()));
    if (const auto gap = app.max_logprob_gap())
      std::printf("mapless-trainer: the agents' log-probabilities and the learner's differ by at most %.2g\n", *gap);
    const auto updates = static_cast<double>(app.rollouts_used()) /
                         static_cast<double>(std::max<size_t>(1, app.learning_robots().size())) / std::max(1, o.envs);
    if (updates > 0)
      std::printf(
          "mapless-trainer: per update cycle, %.1f ms collecting the rollouts (the agents acting, the rollouts "
          "coming) and %.1f ms updating\n",
          1e3 * app.collecting_s() / updates, 1e3 * app.updating_s() / updates);
    std::printf("mapless-trainer: %lld env steps; %llu stale rollouts; %llu rejected samples%s%s\n",
                static_cast<long long>(app.env_steps()), static_cast<unsigned long long>(app.stale_rollouts()),
                static_cast<unsigned long long>(app.rejected_samples()), app.rejected_samples() ? ": " : "",
                app.rejected_summary().c_str());
    for (int r : app.learning_robots()) {
      std::printf("mapless-trainer: robot %d: mean return of the first 50 episodes %.2f, of the last 50 %.2f\n", r,
                  app.first_return(r, 50), app.recent_return(r, 50));
    }
    if (!json.empty()) {
      // The training loop's wall time: from the first weights published to the last update.
      const double wall_s = app.collecting_s() + app.updating_s();
      nlohmann::json j = {{"experiment", common->experiment.config.name()},
                                {"env_steps", app.env_steps()},
                                {"envs", o.envs},
                                {"wall_s", wall_s},
                                {"env_steps_per_s", wall_s > 0 ? static_cast<double>(app.env_steps()) / wall_s : 0.0},
                                {"collecting_s", app.collecting_s()},
                                {"updating_s", app.updating_s()},
                                {"stale_rollouts", app.stale_rollouts()}};
      if (const auto gap = app.max_logprob_gap()) j["max_logprob_gap"] = *gap;
      if (auto w = mapless::write_file_whole(json, j.dump(2) + "\n"); !w.is_ok()) {
        std::cerr << "mapless-trainer: " << w.message() << "\n";
        return 1;
      }
    }
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless-trainer: " << e.what() << "\n";
    return 1;
  }
}
