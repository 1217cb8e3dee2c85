// `mapless bench targets`: the benchmark suite's targets beside what one run measured, from the
// JSON files of that run (Google Benchmark's --benchmark_out of mapless_core_bench, and
// `mapless bench dds --json`). A target whose benchmark is not in the files says so.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"

namespace mapless::cli {
namespace {

// One benchmark's numeric fields (real_time, counters) and its time unit.
struct CoreRun {
  std::map<std::string, double> numbers;
  std::string time_unit = "ns";
};

// Each benchmark by run name: its median when it has repetitions, else its only run. Throws
// nlohmann::json::exception on a layout that is not Google Benchmark's.
std::map<std::string, CoreRun> core_runs(const nlohmann::json& core) {
  std::map<std::string, CoreRun> runs;
  if (!core.contains("benchmarks") || !core["benchmarks"].is_array()) return runs;
  for (const auto& b : core["benchmarks"]) {
    const std::string name = b.value("run_name", b.value("name", ""));
    const bool aggregate = b.value("run_type", "iteration") == "aggregate";
    if (aggregate && b.value("aggregate_name", "") != "median") continue;
    if (!aggregate && runs.count(name) > 0) continue;
    CoreRun run;
    for (const auto& [key, value] : b.items()) {
      if (value.is_number()) run.numbers[key] = value.get<double>();
    }
    run.time_unit = b.value("time_unit", "ns");
    runs[name] = std::move(run);
  }
  return runs;
}

// A `mapless bench world --json` run: wall time and peak memory by map side (0: the reference
// map); nullopt figures for a run that failed. Throws nlohmann::json::exception on another layout.
struct WorldFigures {
  bool ok = false;
  double wall_s = 0, peak_rss_mb = 0;
  int width = 0, height = 0;
};
std::map<int, WorldFigures> world_runs(const nlohmann::json& world) {
  std::map<int, WorldFigures> runs;
  if (!world.is_array()) throw nlohmann::json::type_error::create(302, "expected an array of runs", &world);
  for (const auto& r : world) {
    WorldFigures f;
    f.ok = r.at("ok").get<bool>();
    f.width = r.at("width").get<int>();
    f.height = r.at("height").get<int>();
    if (f.ok) {
      f.wall_s = r.at("wall_s").get<double>();
      f.peak_rss_mb = r.at("peak_rss_mb").get<double>();
    }
    const bool open = r.at("map").get<std::string>().find("open_") != std::string::npos && f.width == f.height;
    runs[open ? f.width : 0] = f;
  }
  return runs;
}

// One DDS run's figures by (agents, profile) for runs of one environment, and env-steps/s by
// (agents, envs, profile) for all; nullopt for a run that failed. Files written before runs had
// environments count as one each. Throws nlohmann::json::exception on a layout that is not
// `mapless bench dds --json`'s.
struct DdsTables {
  std::map<std::pair<int, std::string>, std::optional<double>> ticks;
  std::map<std::tuple<int, int, std::string>, std::optional<double>> env_steps;
  std::map<std::pair<int, std::string>, double> raw;  // `--raw`: Fast DDS alone, one environment
  // By (agents, envs, profile), where the run measured them (0 where not): Fast DDS alone's
  // ticks/s, the cores the processes kept busy, their CPU per tick, the median tick.
  struct Load {
    double raw_ticks_per_s = 0, busy_cores = 0, cpu_per_tick_us = 0, tick_p50_us = 0;
  };
  std::map<std::tuple<int, int, std::string>, Load> load;
};
DdsTables dds_runs(const nlohmann::json& dds) {
  DdsTables t;
  if (!dds.is_array()) throw nlohmann::json::type_error::create(302, "expected an array of runs", &dds);
  for (const auto& r : dds) {
    const int agents = r.at("agents").get<int>(), envs = r.value("envs", 1);
    const std::string profile = r.at("profile").get<std::string>();
    const bool ok = r.value("ok", false);
    const double tps = r.value("ticks_per_s", 0.0);
    t.env_steps[{agents, envs, profile}] = ok ? std::optional<double>(tps * envs) : std::nullopt;
    t.load[{agents, envs, profile}] = {r.value("raw_ticks_per_s", 0.0), r.value("busy_cores", 0.0),
                                       r.value("cpu_per_tick_us", 0.0), r.value("tick_p50_us", 0.0)};
    if (envs != 1) continue;
    t.ticks[{agents, profile}] = ok ? std::optional<double>(tps) : std::nullopt;
    if (r.contains("raw_ticks_per_s")) t.raw[{agents, profile}] = r.at("raw_ticks_per_s").get<double>();
  }
  return t;
}

// A training run's figures (`mapless train --json`); nullopt when the file was not there. Throws
// nlohmann::json::exception on another layout.
struct TrainRun {
  std::string experiment;
  std::int64_t env_steps = 0;
  double wall_s = 0;
  int threads = 0;
  // Loading the maps, collecting and updating, seconds; absent (0) in files written before them.
  double load_s = 0, collecting_s = 0, updating_s = 0;
};
std::optional<TrainRun> train_of(const nlohmann::json& train) {
  if (train.is_object() && train.empty()) return std::nullopt;
  TrainRun t;
  t.experiment = train.at("experiment").get<std::string>();
  t.env_steps = train.at("env_steps").get<std::int64_t>();
  t.wall_s = train.at("wall_s").get<double>();
  t.threads = train.at("threads").get<int>();
  t.load_s = train.value("load_s", 0.0);
  t.collecting_s = train.value("collecting_s", 0.0);
  t.updating_s = train.value("updating_s", 0.0);
  return t;
}

// The bytes a robot sent a tick over the runs of a `mapless bench dds --json` file: the mean of
// the runs' means and the largest sample; nullopt when no run has them. Throws
// nlohmann::json::exception on another layout.
struct TrajectoryBytes {
  double mean = 0, most = 0;
};
std::optional<TrajectoryBytes> trajectory_bytes(const nlohmann::json& dds) {
  if (!dds.is_array()) throw nlohmann::json::type_error::create(302, "expected an array of runs", &dds);
  TrajectoryBytes b;
  int n = 0;
  for (const auto& r : dds) {
    if (!r.value("ok", false) || !r.contains("bytes_per_robot_tick")) continue;
    b.mean += r.at("bytes_per_robot_tick").get<double>();
    b.most = std::max(b.most, r.at("most_bytes_per_robot_tick").get<double>());
    ++n;
  }
  if (n == 0) return std::nullopt;
  b.mean /= n;
  return b;
}

std::optional<double> number(const std::map<std::string, CoreRun>& runs, const std::string& name,
                             const std::string& key) {
  const auto it = runs.find(name);
  if (it == runs.end()) return std::nullopt;
  const auto n = it->second.numbers.find(key);
  if (n == it->second.numbers.end()) return std::nullopt;
  return n->second;
}

// Nanoseconds per unit of Google Benchmark's time_unit.
double ns_per(const std::string& unit) { return unit == "us" ? 1e3 : unit == "ms" ? 1e6 : unit == "s" ? 1e9 : 1.0; }

void row(const std::string& what, const std::string& measured, const std::string& target, const std::string& met) {
  std::printf("| %s | %s | %s | %s |\n", what.c_str(), measured.c_str(), target.c_str(), met.c_str());
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

int bench_targets_command(const std::vector<std::string>& argv) {
  CLI::App cli("Prints the benchmark suite's targets beside what one run measured (deploy/bench.sh calls it).",
               "mapless bench targets");
  std::string core_path = "build/bench/core.json", dds_path = "build/bench/dds.json",
              train_path = "build/bench/train.json", world_path = "build/bench/world.json",
              python_path = "build/bench/python.json", dds_envs_path = "build/bench/dds_envs.json",
              pair_inproc_path = "build/bench/train_pair_inproc.json",
              pair_dds_path = "build/bench/train_pair_dds.json", lag_inproc_path = "build/bench/train_lag_inproc.json",
              lag_dds_path = "build/bench/train_lag_dds.json", wide_inproc_path = "build/bench/train_wide_inproc.json",
              wide_dds_path = "build/bench/train_wide_dds.json", dds_memory_path = "build/bench/dds_memory.json",
              general_path = "build/bench/train_general.json",
              general_memory_path = "build/bench/train_general_memory.json",
              general_opening_path = "build/bench/train_general_opening.json";
  cli.add_option("--core", core_path, "Google Benchmark JSON of mapless_core_bench (--benchmark_out)")
      ->capture_default_str();
  cli.add_option("--dds", dds_path, "JSON of mapless bench dds --json")->capture_default_str();
  cli.add_option("--train", train_path, "JSON of mapless train --json (a run of at least 10 M env steps)")
      ->capture_default_str();
  cli.add_option("--world", world_path, "JSON of mapless bench world --json")->capture_default_str();
  cli.add_option("--train-general", general_path,
                 "JSON of mapless train --json of deploy/experiments/general.pbtxt (a run of at least 4 M env steps)")
      ->capture_default_str();
  cli.add_option(
         "--train-general-memory", general_memory_path,
         "JSON of mapless train --json of deploy/experiments/general_memory.pbtxt (a run of at least 0.5 M env steps)")
      ->capture_default_str();
  cli.add_option("--train-general-opening", general_opening_path,
                 "JSON of mapless train --json of deploy/experiments/general_opening.pbtxt, the fine-tuning of the "
                 "shipped network with the opening action (a run of at least 0.5 M env steps)")
      ->capture_default_str();
  cli.add_option("--train-inproc", pair_inproc_path,
                 "JSON of mapless train --json of the experiment trained over DDS beside it (--train-dds)")
      ->capture_default_str();
  cli.add_option("--train-dds", pair_dds_path, "JSON of mapless launch --train --json of the same experiment")
      ->capture_default_str();
  cli.add_option(
         "--train-lag-inproc", lag_inproc_path,
         "JSON of mapless train --json of the experiment trained over DDS with policy lag beside it (--train-lag-dds)")
      ->capture_default_str();
  cli.add_option("--train-lag-dds", lag_dds_path,
                 "JSON of mapless launch --train --json of the same experiment with train.policy_lag 1")
      ->capture_default_str();
  cli.add_option("--train-wide-inproc", wide_inproc_path,
                 "JSON of mapless train --json of the policy-lag experiment with 64 environments (--train-wide-dds)")
      ->capture_default_str();
  cli.add_option("--train-wide-dds", wide_dds_path,
                 "JSON of mapless launch --train --profile shm --json of the same experiment with 64 environments")
      ->capture_default_str();
  cli.add_option("--dds-envs", dds_envs_path,
                 "JSON of mapless bench dds --envs ... --json (many environments per sample)")
      ->capture_default_str();
  cli.add_option("--python", python_path, "JSON of deploy/bench-python.py (VectorEnv from Python and in C++)")
      ->capture_default_str();
  cli.add_option("--dds-memory", dds_memory_path,
                 "JSON of mapless bench dds --baseline openings --json (trajectories with the memory of what was seen)")
      ->capture_default_str();
  if (auto code = parse_command_line(cli, argv)) return *code;
  // A missing file leaves its rows "not measured"; a file that is there but unreadable is an error.
  nlohmann::json core = nlohmann::json::object(), dds = nlohmann::json::array(), train = nlohmann::json::object(),
                 world = nlohmann::json::array(), dds_envs = nlohmann::json::array(),
                 pair_inproc = nlohmann::json::object(), pair_dds = nlohmann::json::object(),
                 lag_inproc = nlohmann::json::object(), lag_dds = nlohmann::json::object(),
                 wide_inproc = nlohmann::json::object(), wide_dds = nlohmann::json::object(),
                 dds_memory = nlohmann::json::array(), python = nlohmann::json::object(),
                 general = nlohmann::json::object(), general_memory = nlohmann::json::object(),
                 general_opening = nlohmann::json::object();
  for (auto [path, into] :
       {std::pair{&core_path, &core}, std::pair{&dds_path, &dds}, std::pair{&train_path, &train},
        std::pair{&world_path, &world}, std::pair{&dds_envs_path, &dds_envs},
        std::pair{&pair_inproc_path, &pair_inproc}, std::pair{&pair_dds_path, &pair_dds},
        std::pair{&lag_inproc_path, &lag_inproc}, std::pair{&lag_dds_path, &lag_dds},
        std::pair{&wide_inproc_path, &wide_inproc}, std::pair{&wide_dds_path, &wide_dds},
        std::pair{&dds_memory_path, &dds_memory}, std::pair{&python_path, &python}, std::pair{&general_path, &general},
        std::pair{&general_memory_path, &general_memory}, std::pair{&general_opening_path, &general_opening}}) {
    if (!std::filesystem::exists(*path)) {
      std::cerr << "mapless bench targets: " << *path << " does not exist (its rows say not measured)\n";
      continue;
    }
    auto j = read_json_file(*path);
    if (!j.ok()) {
      std::cerr << "mapless bench targets: " << j.status().message() << "\n";
      return 1;
    }
    *into = std::move(j).value();
  }
  // Both files are read into plain tables before anything is printed: a layout error names its file.
  std::map<std::string, CoreRun> runs;
  DdsTables dds_tables;
  std::optional<TrainRun> train_run, general_run, general_memory_run, general_opening_run;
  std::map<int, WorldFigures> world_table;
  std::optional<TrajectoryBytes> bytes_without, bytes_with;
  const std::string* reading = &core_path;
  try {
    runs = core_runs(core);
    reading = &dds_path;
    dds_tables = dds_runs(dds);
    reading = &dds_envs_path;
    const DdsTables with_envs = dds_runs(dds_envs);
    for (auto& [key, v] : with_envs.env_steps) dds_tables.env_steps[key] = v;
    for (auto& [key, v] : with_envs.load) dds_tables.load[key] = v;
    reading = &train_path;
    train_run = train_of(train);
    reading = &general_path;
    general_run = train_of(general);
    reading = &general_memory_path;
    general_memory_run = train_of(general_memory);
    reading = &general_opening_path;
    general_opening_run = train_of(general_opening);
    reading = &world_path;
    world_table = world_runs(world);
    reading = &dds_memory_path;
    bytes_without = trajectory_bytes(dds);
    bytes_with = trajectory_bytes(dds_memory);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "mapless bench targets: " << *reading << ": unexpected layout: " << e.what() << "\n";
    return 1;
  }
  std::printf("| what | measured | target | met |\n|---|---|---|---|\n");
  // For each target missed, what this run measured that explains it: printed after the table.
  std::vector<std::string> why;
  auto at_least = [&](const std::string& what, const std::string& name, const std::string& key, double scale,
                      const std::string& unit, double target) {
    const auto v = number(runs, name, key);
    const std::string t = ">= " + fmt("%g", target) + " " + unit;
    if (!v) return row(what, "not measured", t, "");
    row(what, fmt("%.2f", *v / scale) + " " + unit, t, *v / scale >= target ? "yes" : "**no**");
  };
  {
    // VectorEnv stepped from Python against the same loop in C++, measured in one run.
    const std::string what = "Python VectorEnv, 64 environments, random legal moves, against the same loop in C++";
    if (!python.contains("ratio") || !python["ratio"].is_number()) {
      row(what, "not measured", ">= 70 %", "");
    } else {
      const double r = python["ratio"].get<double>();
      row(what,
          fmt("%.0f %%", 100 * r) + fmt(" (%.0f", python.value("python_env_steps_per_s", 0.0) / 1e3) +
              fmt(" against %.0f k env-steps/s)", python.value("cpp_env_steps_per_s", 0.0) / 1e3),
          ">= 70 %", r >= 0.7 ? "yes" : "**no**");
    }
    const std::string ppo = "PyTorch PPO example on VectorEnv, against the same PPO on a numpy world (simple room)";
    if (!python.contains("ppo_speedup") || !python["ppo_speedup"].is_number()) {
      row(ppo, "not measured", ">= 10 x", "");
    } else {
      const double x = python["ppo_speedup"].get<double>();
      row(ppo,
          fmt("%.1f x", x) + fmt(" (%.0f", python.value("ppo_env_steps_per_s", 0.0)) +
              fmt(" against %.0f env-steps/s)", python.value("ppo_anchor_env_steps_per_s", 0.0)),
          ">= 10 x", x >= 10 ? "yes" : "**no**");
    }
  }
  at_least("world step, 1 robot, 360 beams (reference map)", "BM_WorldStep/reference/1", "robot_steps_per_s", 1e6,
           "M robot-steps/s", 1.5);
  // 3.87 M robot-steps/s (median of 5) was this benchmark on the 2-core development machine before
  // the scan cache became lazy (docs/performance.md); within 10 % of it.
  at_least("world step, 1 robot, reference map, against the whole-map cache before (3.87 M)",
           "BM_WorldStep/reference/1", "robot_steps_per_s", 1e6, "M robot-steps/s", 3.48);
  {
    const std::string name = "BM_PolicyForward/208/1";
    const auto t = number(runs, name, "real_time");
    if (!t) {
      row("policy forward, 208 inputs, batch 1", "not measured", "<= 2 us", "");
    } else {
      const double us = *t * ns_per(runs.at(name).time_unit) / 1e3;
      row("policy forward, 208 inputs, batch 1", fmt("%.2f us", us), "<= 2 us", us <= 2 ? "yes" : "**no**");
    }
  }
  for (const auto& [name, what] :
       {std::pair{"BM_LoadWarehouseMap/cleaned:0", "load Nav2's warehouse map (0.03 m, 1006 x 1674 pixels)"},
        std::pair{"BM_LoadWarehouseMap/cleaned:1", "load Nav2's warehouse map, specks and gaps cleaned"}}) {
    const auto t = number(runs, name, "real_time");
    if (!t) {
      row(what, "not measured", "< 1 s", "");
      continue;
    }
    const double ms = *t * ns_per(runs.at(name).time_unit) / 1e6;
    row(what, fmt("%.1f ms", ms), "< 1 s", ms < 1000 ? "yes" : "**no**");
  }
  at_least("in-process PPO training, end to end (4 envs, 1 thread)", "BM_TrainReference/envs:4/threads:1/iterations:3",
           "env_steps_per_s", 1e3, "k env-steps/s", 100);
  // 2 threads against 1, measured in the same run: the ratio says more than either figure on a
  // machine of its own. A target of 0 prints a scaling row, with no target of its own.
  auto thread_ratio = [&](const std::string& what, const std::string& bench, double target,
                          const std::string& suffix = "") {
    const std::string t = target > 0 ? ">= " + fmt("%g", target) + " x" : "(scaling row)";
    const auto one = number(runs, bench + "/threads:1" + suffix + "/iterations:3", "env_steps_per_s");
    const auto two = number(runs, bench + "/threads:2" + suffix + "/iterations:3", "env_steps_per_s");
    if (!one || !two || *one <= 0) return row(what, "not measured", t, "");
    const double ratio = *two / *one;
    row(what,
        fmt("%.2f x", ratio) + " (" + fmt("%.0f", *one / 1e3) + " k -> " + fmt("%.0f", *two / 1e3) + " k env-steps/s)",
        t,
        target <= 0       ? "-"
        : ratio >= target ? "yes"
                          : "**no**");
    if (target <= 0 || ratio >= target) return;
    const auto loop1 = number(runs, "BM_IndependentLoops/threads:1/real_time", "loops_per_s");
    const auto loop2 = number(runs, "BM_IndependentLoops/threads:2/real_time", "loops_per_s");
    why.push_back(
        what + ": " +
        (loop1 && loop2 && *loop1 > 0
             ? "two threads of a loop that shares nothing (BM_IndependentLoops) ran at " +
                   fmt("%.2f x", *loop2 / *loop1) + " one in this run, the most two threads get here"
             : std::string("BM_IndependentLoops, the machine's own two-thread ceiling, was not in this run")));
  };
  thread_ratio("in-process training, reference experiment (4 envs), 2 threads against 1", "BM_TrainReference/envs:4",
               1.8);
  thread_ratio("in-process training, general explorer (16 envs, teams of 1-8), 2 threads against 1", "BM_TrainGeneral",
               0, "/core:0");
  thread_ratio("in-process training, general explorer, GRU core of 32, 2 threads against 1", "BM_TrainGeneral", 0,
               "/core:32");
  {
    // A recurrent actor's and a point encoder's cost: their training speed against the feedforward
    // actor's, and one decision's time and the actor's size (what a board runs).
    const auto ff = number(runs, "BM_TrainGeneral/threads:2/core:0/iterations:3", "env_steps_per_s");
    auto cost_row = [&](const std::string& name, const std::string& what) {
      const auto other = number(runs, name, "env_steps_per_s");
      if (!ff || !other || *ff <= 0) {
        row(what, "not measured", "(cost row)", "");
      } else {
        row(what, fmt("%.2f x", *other / *ff) + " (" + fmt("%.1f", *other / 1e3) + " k env-steps/s)", "(cost row)",
            "-");
      }
    };
    cost_row("BM_TrainGeneral/threads:2/core:32/iterations:3",
             "in-process training, general explorer, GRU core of 32 against feedforward, 2 threads");
    cost_row("BM_TrainGeneralPoints/threads:2/points:16/iterations:3",
             "in-process training, general explorer, point encoder of 16 against feedforward, 2 threads");
    // One decision's time and the actor's size: what a board runs.
    auto decision_row = [&](const std::string& name, const std::string& label) {
      const auto t = number(runs, name, "real_time");
      const auto params = number(runs, name, "params");
      if (!t || !params) {
        row(label, "not measured", "(cost row)", "");
        return;
      }
      const double us = *t * ns_per(runs.at(name).time_unit) / 1e3;
      row(label,
          fmt("%.2f us", us) + ", " + fmt("%.0f", *params) + " parameters (" + fmt("%.0f", *params * 4 / 1024) +
              " KiB)",
          "(cost row)", "-");
    };
    for (const int gru : {0, 32, 64}) {
      decision_row("BM_ActorDecide/core:" + std::to_string(gru),
                   gru == 0 ? "actor decision, 208 inputs, feedforward"
                            : "actor decision, 208 inputs, GRU core of " + std::to_string(gru));
    }
    decision_row("BM_ActorDecidePoints/points:16", "actor decision, 208 inputs, point encoder of 16");
  }
  {
    const std::string what = "100 M env steps of in-process training (projected)";
    if (!train_run || train_run->env_steps < 10'000'000) {
      row(what, train_run ? "not measured (the run had fewer than 10 M steps)" : "not measured", "<= 10 min", "");
    } else {
      const double minutes = train_run->wall_s * (1e8 / static_cast<double>(train_run->env_steps)) / 60.0;
      row(what,
          fmt("%.1f min", minutes) + " (from " + fmt("%.0f", static_cast<double>(train_run->env_steps) / 1e6) +
              " M steps in " + fmt("%.0f s", train_run->wall_s) + ", " + std::to_string(train_run->threads) +
              " threads, " + train_run->experiment + ")",
          "<= 10 min", minutes <= 10.0 ? "yes" : "**no**");
    }
  }
  // A general explorer's whole run: loading once, then collecting and updating scaled to the
  // general recipe's 90 M env steps (total_steps of deploy/experiments/general.pbtxt).
  // A run of `experiment` of at least `least_steps` steps, to project from.
  const auto usable = [](const std::optional<TrainRun>& run, const std::string& experiment, std::int64_t least_steps) {
    return run && run->experiment == experiment && run->env_steps >= least_steps;
  };
  // Minutes of a whole run of `steps` env steps: loading once, the loop scaled from the run's.
  const auto projected_min = [](const TrainRun& run, double steps) {
    return (run.load_s + run.wall_s * (steps / static_cast<double>(run.env_steps))) / 60.0;
  };
  const auto general_row = [&](const std::string& what, const std::optional<TrainRun>& run,
                               const std::string& experiment, std::int64_t least_steps) {
    const std::string least = fmt("%g", static_cast<double>(least_steps) / 1e6) + " M";
    if (!usable(run, experiment, least_steps)) {
      row(what,
          !run                            ? "not measured"
          : run->experiment != experiment ? "not measured (the run was of " + run->experiment + ")"
                                          : "not measured (the run had fewer than " + least + " steps)",
          "<= 25 min", "");
      return;
    }
    const double scale = 9e7 / static_cast<double>(run->env_steps);
    const double minutes = projected_min(*run, 9e7);
    row(what,
        fmt("%.1f min", minutes) + " (loading " + fmt("%.1f", run->load_s / 60.0) + ", collecting " +
            fmt("%.1f", run->collecting_s * scale / 60.0) + ", updating " +
            fmt("%.1f", run->updating_s * scale / 60.0) + " min; from " +
            fmt("%g", std::round(static_cast<double>(run->env_steps) / 1e5) / 10.0) + " M steps, " +
            std::to_string(run->threads) + " threads)",
        "<= 25 min", minutes <= 25.0 ? "yes" : "**no**");
    if (minutes <= 25.0) return;
    if (run->updating_s >= run->collecting_s) {
      why.push_back(what + ": " + fmt("%.0f %%", 100.0 * run->updating_s / std::max(run->wall_s, 1e-9)) +
                    " of the loop is PPO's update, bound by its matrix products (docs/performance.md)");
    } else {
      why.push_back(what + ": " + fmt("%.0f %%", 100.0 * run->collecting_s / std::max(run->wall_s, 1e-9)) +
                    " of the loop is collecting the rollouts" +
                    (experiment == "general_memory"
                         ? " (the memory's keep, opening and merge rules, docs/performance.md)"
                         : std::string()));
    }
  };
  general_row("training the general explorer (deploy/experiments/general.pbtxt), 90 M env steps (projected)",
              general_run, "general", 4'000'000);
  general_row(
      "training the general explorer with the memory of what was seen (deploy/experiments/general_memory.pbtxt), "
      "90 M env steps (projected)",
      general_memory_run, "general_memory", 500'000);
  {
    // The shipped network with the opening action, its whole recipe: the general explorer's 90 M
    // steps (projected as above), then general_opening.pbtxt's fine-tuning of it, 1 M steps.
    const std::string what =
        "training the shipped network with the opening action, its whole recipe: general.pbtxt's 90 M env steps "
        "(projected), then general_opening.pbtxt's 1 M";
    if (!usable(general_run, "general", 4'000'000) || !usable(general_opening_run, "general_opening", 500'000)) {
      row(what,
          !usable(general_run, "general", 4'000'000) ? "not measured (no usable run of general.pbtxt)"
                                                     : "not measured (no run of general_opening.pbtxt of 0.5 M steps)",
          "<= 25 min", "");
    } else {
      const double general_min = projected_min(*general_run, 9e7);
      const double opening_min = projected_min(*general_opening_run, 1e6);
      const double minutes = general_min + opening_min;
      row(what,
          fmt("%.1f min", minutes) + " (the general explorer " + fmt("%.1f", general_min) +
              ", the opening action's fine-tuning " + fmt("%.1f", opening_min) + " min)",
          "<= 25 min", minutes <= 25.0 ? "yes" : "**no**");
      if (minutes > 25.0) {
        why.push_back(what + ": the general explorer's run alone is " + fmt("%.1f", general_min) + " of its " +
                      fmt("%.1f", minutes) + " min");
      }
    }
  }
  const auto& dds_table = dds_tables.ticks;
  const auto& raw_table = dds_tables.raw;
  for (const auto& [agents, target] : {std::pair{2, 5000.0}, std::pair{8, 1500.0}}) {
    const std::string what = "DDS lockstep, " + std::to_string(agents) + " agents, shared memory";
    const std::string t = ">= " + fmt("%.0f", target) + " ticks/s";
    const auto found = dds_table.find({agents, "shm"});
    if (found == dds_table.end()) {
      row(what, "not measured", t, "");
    } else if (!found->second) {
      row(what, "failed (see the DDS table)", t, "**no**");
    } else {
      const double tps = *found->second;
      row(what, fmt("%.0f ticks/s", tps), t, tps >= target ? "yes" : "**no**");
      const auto raw = raw_table.find({agents, "shm"});
      if (tps < target) {
        why.push_back(what + ": " +
                      (raw != raw_table.end()
                           ? "Fast DDS alone, the same exchange right after, ran at " + fmt("%.0f ticks/s", raw->second)
                           : std::string("Fast DDS alone was not run (--raw)")));
      }
    }
  }
  // Side by side on one machine: the same experiment trained in one process and over DDS.
  auto side_by_side = [&](const std::string& what, const nlohmann::json& inproc, const nlohmann::json& over,
                          const std::string& paths) {
    try {
      if (inproc.empty() || over.empty()) return row(what, "not measured", ">= 50 %", ""), true;
      const double in = inproc.at("env_steps_per_s").get<double>(), over_dds = over.at("env_steps_per_s").get<double>();
      const std::string name = over.at("experiment").get<std::string>();
      if (inproc.at("experiment").get<std::string>() != name)
        return row(what, "not comparable (two experiments)", ">= 50 %", "**no**"), true;
      row(what,
          fmt("%.0f %%", in > 0 ? 100.0 * over_dds / in : 0.0) + " (" + fmt("%.1f", over_dds / 1e3) + " k against " +
              fmt("%.1f", in / 1e3) + " k env-steps/s, " + name + ", " + std::to_string(over.at("envs").get<int>()) +
              " environments)",
          ">= 50 %", in > 0 && over_dds / in >= 0.5 ? "yes" : "**no**");
      if (in > 0 && over_dds / in < 0.5 && over.contains("collecting_s") && over.contains("updating_s")) {
        why.push_back(what + ": of the trainer's " + fmt("%.1f s", over.at("wall_s").get<double>()) + ", " +
                      fmt("%.1f s", over.at("collecting_s").get<double>()) + " waiting for rollouts and " +
                      fmt("%.1f s", over.at("updating_s").get<double>()) +
                      " updating; one process trained the same steps in " +
                      fmt("%.1f s", inproc.at("wall_s").get<double>()));
      }
      return true;
    } catch (const nlohmann::json::exception& e) {
      std::cerr << "mapless bench targets: " << paths << ": unexpected layout: " << e.what() << "\n";
      return false;
    }
  };
  if (!side_by_side("distributed training against in-process training, same experiment, side by side", pair_inproc,
                    pair_dds, pair_dds_path + " or " + pair_inproc_path) ||
      !side_by_side("the same with train.policy_lag 1 (collecting and updating overlap)", lag_inproc, lag_dds,
                    lag_dds_path + " or " + lag_inproc_path) ||
      !side_by_side("the same with 64 environments per sample, over shared memory", wide_inproc, wide_dds,
                    wide_dds_path + " or " + wide_inproc_path)) {
    return 1;
  }
  // Many environments per sample: an env step is one tick of one environment.
  for (const auto& [agents, envs, target] : {std::tuple{2, 32, 80000.0}, std::tuple{8, 16, 12000.0}}) {
    const std::string what = "DDS lockstep, " + std::to_string(agents) + " agents, " + std::to_string(envs) +
                             " environments per sample, shared memory";
    const std::string t = ">= " + fmt("%.0f", target / 1000) + " k env-steps/s";
    const auto found = dds_tables.env_steps.find({agents, envs, "shm"});
    if (found == dds_tables.env_steps.end()) {
      row(what, "not measured", t, "");
    } else if (!found->second) {
      row(what, "failed (see the DDS table)", t, "**no**");
    } else {
      row(what, fmt("%.1f k env-steps/s", *found->second / 1000), t, *found->second >= target ? "yes" : "**no**");
      const auto& l = dds_tables.load[{agents, envs, "shm"}];
      if (*found->second < target && l.raw_ticks_per_s > 0 && l.busy_cores > 0) {
        why.push_back(what + ": Fast DDS alone, the same batches right after, ran at " +
                      fmt("%.1f k env-steps/s", l.raw_ticks_per_s * envs / 1000) + "; mapless kept " +
                      fmt("%.2f", l.busy_cores) + " cores busy at " + fmt("%.0f us", l.cpu_per_tick_us) +
                      " of CPU per tick, " + fmt("%.1f us", l.cpu_per_tick_us / (agents * envs)) +
                      " per robot and environment");
      }
    }
  }
  // Against Fast DDS alone in the same pattern, measured right after each mapless run.
  std::vector<double> shares;
  for (const char* profile : {"shm", "udp_loopback"}) {
    for (const int agents : {1, 2, 4, 8}) {
      const std::string what = std::string("DDS lockstep against Fast DDS alone (same pattern), ") +
                               std::to_string(agents) + " agent(s), " +
                               (std::string(profile) == "shm" ? "shared memory" : "loopback UDP");
      const auto m = dds_table.find({agents, profile});
      const auto r = raw_table.find({agents, profile});
      if (m == dds_table.end() || r == raw_table.end()) {
        row(what, "not measured", ">= 85 %", "");
      } else if (!m->second || r->second <= 0) {
        row(what, "failed (see the DDS table)", ">= 85 %", "**no**");
      } else {
        const double ratio = *m->second / r->second;
        row(what,
            fmt("%.0f %%", 100.0 * ratio) + " (" + fmt("%.0f", *m->second) + " / " + fmt("%.0f", r->second) +
                " ticks/s)",
            ">= 85 %", ratio >= 0.85 ? "yes" : "**no**");
        shares.push_back(ratio);
        const auto& l = dds_tables.load[{agents, 1, profile}];
        if (ratio < 0.85 && l.busy_cores > 0) {
          why.push_back(what + ": a tick took " + fmt("%.0f us", 1e6 / *m->second) + " on average (median " +
                        fmt("%.0f us", l.tick_p50_us) + ") against the pattern's " + fmt("%.0f us", 1e6 / r->second) +
                        "; mapless kept " + fmt("%.2f", l.busy_cores) + " cores busy at " +
                        fmt("%.0f us", l.cpu_per_tick_us) +
                        " of CPU per tick (the pattern steps no world and runs no policy)");
        }
      }
    }
  }
  if (shares.size() > 1 && *std::min_element(shares.begin(), shares.end()) < 0.85) {
    const auto [lo, hi] = std::minmax_element(shares.begin(), shares.end());
    why.push_back("DDS lockstep against Fast DDS alone: this run's shares go from " + fmt("%.0f %%", 100 * *lo) +
                  " to " + fmt("%.0f %%", 100 * *hi) + " over agent counts and profiles");
  }
  for (const auto& [side, wall_target, mb_target] : {std::tuple{1000, 1.0, 300.0}, std::tuple{4000, -1.0, 1024.0}}) {
    const std::string what =
        "mapless eval, one episode, open " + std::to_string(side) + " x " + std::to_string(side) + " map";
    const std::string t =
        (wall_target > 0 ? "< " + fmt("%.0f s", wall_target) + ", " : std::string()) + "< " + fmt("%.0f MB", mb_target);
    const auto found = world_table.find(side);
    if (found == world_table.end()) {
      row(what, "not measured", t, "");
    } else if (!found->second.ok) {
      row(what, "failed (see the world table)", t, "**no**");
    } else {
      const auto& f = found->second;
      const bool met = (wall_target <= 0 || f.wall_s < wall_target) && f.peak_rss_mb < mb_target;
      row(what, fmt("%.2f s", f.wall_s) + ", " + fmt("%.0f MB", f.peak_rss_mb), t, met ? "yes" : "**no**");
    }
  }
  // What a robot sends a tick on its trajectory topic, serialized: the trajectory alone (the
  // lockstep runs), and with the hand-made explorer's memory of what was seen.
  for (const auto& [what, bytes] :
       {std::pair{std::string("bytes a robot sends a tick, trajectory alone (most)"), bytes_without},
        std::pair{std::string("bytes a robot sends a tick, with the memory of what was seen (most)"), bytes_with}}) {
    if (!bytes) {
      row(what, "not measured", "<= 2048 B", "");
    } else {
      row(what, fmt("%.0f B", bytes->most) + " (mean " + fmt("%.0f B", bytes->mean) + ")", "<= 2048 B",
          bytes->most <= 2048 ? "yes" : "**no**");
      if (bytes->most > 2048)
        why.push_back(what + ": the largest trajectory sample held " + fmt("%.0f B", bytes->most));
    }
  }
  if (!why.empty()) {
    std::printf("\nWhere a target is missed, what this run measured:\n");
    for (const auto& w : why) std::printf("- %s\n", w.c_str());
  }
  return 0;
}

}  // namespace mapless::cli
