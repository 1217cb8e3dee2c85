// `mapless bench dds`: the DDS lockstep benchmark. For each agent count and profile it writes the
// experiment with that many robots, starts a simulator and the agents as processes over DDS for a
// number of ticks, and reports the ticks per second and the tick latency the simulator measured
// (publish observations, wait for every action, step), and the CPU they all used while it ticked:
// cores busy on average and CPU time per tick (which tells a CPU-bound run from a latency-bound one).
#include <google/protobuf/text_format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/stop_signal.hpp"
#include "process_util.hpp"

namespace mapless::cli {
namespace {

namespace fs = std::filesystem;

struct Run {
  int agents = 0;
  int envs = 1;  // environments the simulator hosts: an env step is one tick of one of them
  std::string profile;
  long ticks = 0;
  double ticks_per_s = 0, p50_us = 0, p99_us = 0;
  // When the simulator ticked (steady clock, s); the CPU of the simulator and the agents together
  // over that time: cores kept busy on average, and CPU time per tick (negative when not measured).
  double ticking_from_s = 0, ticking_to_s = 0;
  double busy_cores = -1, cpu_per_tick_us = -1;
  std::string error;
  // --raw: Fast DDS alone in the same pattern (tests/bench/dds_pattern.cpp); negative when not run.
  double raw_ticks_per_s = -1;
  std::string raw_error;
  // What each robot sent a tick, serialized: its trajectory, and its memory of what was seen when
  // the experiment keeps one (from the agents' logs; negative when none said).
  double bytes_per_robot_tick = -1;
  long most_bytes = -1;  // the largest trajectory one sent
};

// The agents' "sent N trajectories in B bytes, ... at most M" lines: bytes per trajectory over all
// of them, and the largest.
void read_trajectory_bytes(const std::vector<std::string>& agent_logs, Run& run) {
  unsigned long long sent = 0, bytes = 0;
  for (const auto& path : agent_logs) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      unsigned long long n = 0, b = 0, most = 0;
      if (std::sscanf(line.c_str(), "mapless-agent %*d: sent %llu trajectories in %llu bytes, %*f bytes a tick, at most %llu", &n,
                      &b, &most) == 3) {
        sent += n;
        bytes += b;
        run.most_bytes = std::max(run.most_bytes, static_cast<long>(most));
      }
    }
  }
  if (sent > 0) run.bytes_per_robot_tick = static_cast<double>(bytes) / static_cast<double>(sent);
}

// Comma-separated positive integers in [1, max].
Result<std::vector<int>> int_list(const std::string& text, const std::string& what, int max = 16) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1 || v > max)
      return Status::invalid_argument("--" + what + " " + text + ": '" + item + "' is not a count in [1, " +
                                      std::to_string(max) + "]");
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) return Status::invalid_argument("--" + what + " is empty");
  return out;
}

// The experiment with `n` robots, every path in it absolute, as text.
std::string experiment_with(const ExperimentFile& e, int n, const std::string& one_robot_policy, long episode_steps) {
  config::Experiment c = e.config;
  c.mutable_world()->set_num_robots(n);
  if (episode_steps > 0) c.mutable_world()->set_max_episode_steps(static_cast<int>(episode_steps));
  c.clear_map();
  for (const auto& m : e.map_files) c.add_map(fs::absolute(m).string());
  if (!c.security_dir().empty())
    c.set_security_dir(fs::absolute(resolve_experiment_path(e, c.security_dir())).string());
  c.clear_robot();
  const int r = e.config.robot_size();
  for (int k = 0; k < n; ++k) {
    config::RobotConfig robot = r > 0 ? e.config.robot(k % r) : config::RobotConfig{};
    robot.clear_init();
    robot.set_learn(false);
    if (!robot.policy().empty()) robot.set_policy(fs::absolute(resolve_experiment_path(e, robot.policy())).string());
    if (n == 1 && !one_robot_policy.empty()) robot.set_policy(fs::absolute(one_robot_policy).string());
    *c.add_robot() = robot;
  }
  std::string text;
  google::protobuf::TextFormat::PrintToString(c, &text);
  return text;
}

// The simulator's last line: "mapless-sim: N ticks, X ticks/s, tick latency p50 Y us, p99 Z us"
// (and the same from the raw pattern's "pattern-sim:").
bool parse_sim_log(const std::string& path, Run& run) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find("ticks/s, tick latency") != std::string::npos) last = line;
    std::sscanf(line.c_str(), "%*s ticking from %lf s to %lf s", &run.ticking_from_s, &run.ticking_to_s);
  }
  return !last.empty() && std::sscanf(last.c_str(), "%*s %ld ticks, %lf ticks/s, tick latency p50 %lf us, p99 %lf us",
                                      &run.ticks, &run.ticks_per_s, &run.p50_us, &run.p99_us) == 4;
}

// The first line of a log that says what failed, for the table.
std::string first_error(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("error") != std::string::npos || line.find("refused") != std::string::npos ||
        line.find("inputs") != std::string::npos || line.find("cannot") != std::string::npos)
      return line;
  }
  return "see " + path;
}

}  // namespace

int bench_command(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "targets") return bench_targets_command({argv.begin() + 1, argv.end()});
  if (!argv.empty() && argv[0] == "world") return bench_world_command({argv.begin() + 1, argv.end()});
  if (argv.empty() || argv[0] != "dds") {
    const bool help = !argv.empty() && (argv[0] == "--help" || argv[0] == "-h");
    (help ? std::cout : std::cerr)
        << (help ? "" : "mapless bench: the benchmark to run is missing or unknown\n")
        << "usage: mapless bench dds|world|targets [OPTIONS]   (mapless bench dds --help for its options)\n"
           "  dds      the DDS lockstep benchmark: a simulator and N agent processes for T ticks\n"
           "  world    what a large map costs: mapless eval on open N x N maps, wall time and peak memory\n"
           "  targets  the benchmark suite's targets beside what a run measured (its JSON files)\n"
           "The in-process benchmarks are build/bin/mapless_core_bench, run by deploy/bench.sh.\n";
    return help ? 0 : 2;
  }
  CLI::App cli(
      "The DDS lockstep benchmark. For each agent count and profile: a simulator and N agent processes for "
      "T ticks; ticks/s, tick latency and the CPU they used. Every robot k of an N-robot run takes robot "
      "k mod R of FILE's R robots (policy paths resolved); with one robot the state has 108 inputs, so "
      "--one-robot-policy names a policy for it.",
      "mapless bench dds");
  std::string config, agents_arg = "1,2,4,8", profiles_arg = "shm,udp_loopback", one_robot_policy,
                      out_arg = "runs/bench-dds", json, envs_arg = "1";
  int ticks = 3000, episode_steps = 0;
  cli.add_option("--config", config, "experiment file (Protobuf text format)")->required()->type_name("FILE");
  cli.add_option("--agents", agents_arg, "agent counts to run, comma-separated, each in [1, 16]")
      ->capture_default_str();
  cli.add_option("--envs", envs_arg,
                 "environments the simulator hosts, comma-separated, each in [1, 1024]: each sample carries a robot's "
                 "scans (actions, trajectories) of all of them; an env step is one tick of one environment")
      ->capture_default_str();
  cli.add_option("--ticks", ticks, "ticks per run")->check(integer_in(10, 100000000))->capture_default_str();
  cli.add_option("--profiles", profiles_arg, "transport profiles to run, comma-separated")->capture_default_str();
  cli.add_option("--one-robot-policy", one_robot_policy, "policy for the 1-agent run (108 inputs)")
      ->check(CLI::ExistingFile)
      ->type_name("CHECKPOINT");
  cli.add_option("--episode-steps", episode_steps,
                 "overrides world.max_episode_steps (episodes roll over during the run)")
      ->check(integer_in(1, 1000000))
      ->type_name("N");
  cli.add_option("--out", out_arg, "folder of the runs' experiment files and logs")
      ->capture_default_str()
      ->type_name("DIR");
  cli.add_option("--json", json, "also write the runs as JSON (schema: docs/json.md)")->type_name("OUT");
  std::string baseline;
  cli.add_option("--baseline", baseline,
                 "the agents drive by a baseline instead of the policies: openings (the hand-made explorer, whose "
                 "trajectories carry its memory of what was seen)")
      ->check(CLI::IsMember({"openings"}));
  bool raw = false;
  cli.add_flag(
      "--raw", raw,
      "after each run, the same pattern with Fast DDS alone (mapless_dds_pattern: no mapless code on the path), "
      "and mapless's share of its ticks/s");
  if (auto code = parse_command_line(cli, {argv.begin() + 1, argv.end()})) return *code;
  // One domain per run, counted up from the first: MAPLESS_DOMAIN, else one drawn from the pid.
  const auto first_domain = default_domain(100 + static_cast<int>(::getpid() % 100));
  if (!first_domain.ok()) {
    std::cerr << "mapless bench dds: " << first_domain.status().message() << "\n";
    return 2;
  }
  int domain = *first_domain;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless bench dds: " << experiment.status().message() << "\n";
    return 1;
  }
  auto agents = int_list(agents_arg, "agents");
  auto env_counts = int_list(envs_arg, "envs", 1024);
  if (!env_counts.ok()) {
    std::cerr << "mapless bench dds: " << env_counts.status().message() << "\n";
    return 2;
  }
  if (!agents.ok()) {
    std::cerr << "mapless bench dds: " << agents.status().message() << "\n";
    return 2;
  }
  std::vector<std::string> profiles;
  {
    std::stringstream ss(profiles_arg);
    for (std::string p; std::getline(ss, p, ',');) {
      if (!p.empty()) profiles.push_back(p);
    }
  }
  if (profiles.empty()) {
    std::cerr << "mapless bench dds: --profiles is empty\n";
    return 2;
  }
  const auto domains_needed = static_cast<long long>(agents->size() * env_counts->size() * profiles.size() * (raw ? 2 : 1));
  if (domain + domains_needed - 1 > kLastDdsDomain) {
    std::cerr << "mapless bench dds: " << domains_needed << " runs from DDS domain " << domain
              << " go past the last domain, " << kLastDdsDomain << ": set MAPLESS_DOMAIN lower\n";
    return 2;
  }
  const fs::path out = out_arg;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "mapless bench dds: --out " << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  const fs::path bin = bin_dir();
  // A signal stops the run in progress, its processes with it, and the benchmark.
  const auto& stop = install_stop_handler();
  auto failed_or_stopped = [&stop] {
    if (!stop.load()) return 1;
    std::cerr << "mapless bench dds: stopped by a signal\n";
    return 130;
  };
  std::vector<Run> runs;
  bool failed = false;
  // Runs agent processes and a simulator until the simulator ends; its log gives the figures.
  // Meanwhile the CPU time of them all, every 20 ms, on the clock the simulator stamps its ticking
  // span with; a process that has ended keeps its last reading. An agent that ends first has failed.
  auto run_processes = [&](Run& run, const std::vector<std::vector<std::string>>& agent_cmds,
                           const std::vector<std::string>& sim_cmd, const std::string& tag) -> bool {
    const int n = static_cast<int>(agent_cmds.size());
    std::vector<Child> children;
    for (int r = 0; r < n; ++r) {
      const std::string log = (out / ("agent" + std::to_string(r) + "_" + tag + ".log")).string();
      auto pid = spawn(agent_cmds[static_cast<size_t>(r)], log);
      if (!pid.ok()) {
        std::cerr << "mapless bench dds: " << pid.status().message() << "\n";
        stop_all(children, 2000);
        return false;
      }
      children.push_back({"agent" + std::to_string(r), *pid, 0, true});
    }
    const std::string sim_log = (out / ("sim_" + tag + ".log")).string();
    auto sim = spawn(sim_cmd, sim_log);
    if (!sim.ok()) {
      std::cerr << "mapless bench dds: " << sim.status().message() << "\n";
      stop_all(children, 2000);
      return false;
    }
    std::vector<Child> sim_child = {{"sim", *sim, 0, true}};
    std::vector<CpuSample> cpu;
    std::vector<double> last_cpu(static_cast<size_t>(n) + 1, 0.0);
    while (reap(sim_child) > 0) {
      CpuSample sample;
      sample.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
      for (size_t i = 0; i < last_cpu.size(); ++i) {
        last_cpu[i] = std::max(last_cpu[i], cpu_seconds(i == 0 ? sim_child[0].pid : children[i - 1].pid));
        sample.cpu_s += last_cpu[i];
      }
      cpu.push_back(sample);
      if (reap(children) < n || stop.load()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (const auto& c : children) {
      if (!c.running && run.error.empty()) {
        run.error = c.name + " stopped with " + describe(c.status) + ": " +
                    first_error((out / (c.name + "_" + tag + ".log")).string());
      }
    }
    stop_all(sim_child, 5000);
    stop_all(children, 5000);
    if (stop.load()) return false;
    if (run.error.empty() && !parse_sim_log(sim_log, run)) run.error = "no tick figures in " + sim_log;
    if (run.error.empty() && run.ticks_per_s > 0) {
      run.busy_cores = busy_cores(cpu, run.ticking_from_s, run.ticking_to_s);
      // Per tick of wall time over the span (ticks_per_s is over the ticks' own durations).
      const double span_s = run.ticking_to_s - run.ticking_from_s;
      if (run.busy_cores >= 0 && span_s > 0)
        run.cpu_per_tick_us = run.busy_cores * span_s / static_cast<double>(run.ticks) * 1e6;
    }
    return true;
  };
  const fs::path pattern = bin / "mapless_dds_pattern";
  if (raw && !fs::exists(pattern)) {
    std::cerr << "mapless bench dds: --raw needs " << pattern.string()
              << " (built with the tests, tests/bench/dds_pattern.cpp)\n";
    return 1;
  }
  for (const int n : agents.value()) {
    const fs::path cfg = out / ("bench_" + std::to_string(n) + ".pbtxt");
    {
      std::ofstream f(cfg);
      f << "# Written by mapless bench dds from " << experiment->path << "\n"
        << experiment_with(*experiment, n, one_robot_policy, episode_steps);
      if (!f) {
        std::cerr << "mapless bench dds: cannot write " << cfg.string() << "\n";
        return 1;
      }
    }
    for (const int e : env_counts.value()) {
      for (const auto& profile : profiles) {
        Run run;
        run.agents = n;
        run.envs = e;
        run.profile = profile;
        std::fprintf(stderr, "mapless bench dds: %d agent(s), %d env(s), %s, %lld ticks\n", n, e, profile.c_str(),
                     static_cast<long long>(ticks));
        const std::string tag = std::to_string(n) + "_" + std::to_string(e) + "_" + fs::path(profile).stem().string();
        const std::vector<std::string> common = {"--config",  cfg.string(), "--domain", std::to_string(domain++),
                                                 "--profile", profile,      "--envs",   std::to_string(e)};
        std::vector<std::vector<std::string>> agent_cmds;
        for (int r = 0; r < n; ++r) {
          std::vector<std::string> cmd = {(bin / "mapless-agent").string(), "--robot-id", std::to_string(r),
                                          "--greedy", "--verbose"};
          if (!baseline.empty()) cmd.insert(cmd.end(), {"--baseline", baseline});
          cmd.insert(cmd.end(), common.begin(), common.end());
          agent_cmds.push_back(std::move(cmd));
        }
        std::vector<std::string> sim_cmd = {(bin / "mapless-sim").string(), "--ticks", std::to_string(ticks),
                                            "--quiet"};
        sim_cmd.insert(sim_cmd.end(), common.begin(), common.end());
        if (!run_processes(run, agent_cmds, sim_cmd, tag)) return failed_or_stopped();
        {
          std::vector<std::string> logs;
          for (int r = 0; r < n; ++r) logs.push_back((out / ("agent" + std::to_string(r) + "_" + tag + ".log")).string());
          read_trajectory_bytes(logs, run);
        }
        if (raw) {
          // Fast DDS alone in the same pattern, profile and tick count, right after.
          std::fprintf(stderr, "mapless bench dds: %d agent(s), %s, %lld ticks, Fast DDS alone\n", n, profile.c_str(),
                       static_cast<long long>(ticks));
          // The pattern's batches hold one part (at most 64 envs).
          const std::vector<std::string> raw_common = {
              "--agents",  std::to_string(n), "--domain", std::to_string(domain++),
              "--profile", profile,           "--envs",   std::to_string(std::min(e, 64))};
          std::vector<std::vector<std::string>> raw_agents;
          for (int r = 0; r < n; ++r) {
            std::vector<std::string> cmd = {pattern.string(), "agent", "--id", std::to_string(r)};
            cmd.insert(cmd.end(), raw_common.begin(), raw_common.end());
            raw_agents.push_back(std::move(cmd));
          }
          std::vector<std::string> raw_sim = {pattern.string(), "sim", "--ticks", std::to_string(ticks)};
          raw_sim.insert(raw_sim.end(), raw_common.begin(), raw_common.end());
          Run r;
          if (!run_processes(r, raw_agents, raw_sim, "raw_" + tag)) return failed_or_stopped();
          run.raw_ticks_per_s = r.error.empty() ? r.ticks_per_s : -1;
          run.raw_error = r.error;
          if (!r.error.empty()) failed = true;
        }
        if (!run.error.empty()) failed = true;
        runs.push_back(run);
      }
    }
  }
  std::printf(
      "| agents | envs | profile | ticks | ticks/s | env-steps/s | tick p50 (us) | tick p99 (us) | cores busy | CPU "
      "per tick (us) | bytes a robot sent a tick (mean, most) |%s\n"
      "|---|---|---|---|---|---|---|---|---|---|---|%s\n",
      raw ? " Fast DDS alone (ticks/s) | mapless / Fast DDS alone |" : "", raw ? "---|---|" : "");
  for (const auto& r : runs) {
    if (r.error.empty()) {
      std::printf("| %d | %d | %s | %ld | %.0f | %.0f | %.1f | %.1f | ", r.agents, r.envs, r.profile.c_str(), r.ticks,
                  r.ticks_per_s, r.ticks_per_s * r.envs, r.p50_us, r.p99_us);
      if (r.busy_cores >= 0) {
        std::printf("%.2f | %.0f |", r.busy_cores, r.cpu_per_tick_us);
      } else {
        std::printf("too short to measure | |");
      }
      if (r.bytes_per_robot_tick >= 0) {
        std::printf(" %.0f, %ld |", r.bytes_per_robot_tick, r.most_bytes);
      } else {
        std::printf(" |");
      }
    } else {
      std::printf("| %d | %d | %s | failed: %s | | | | | | | |", r.agents, r.envs, r.profile.c_str(), r.error.c_str());
    }
    if (raw) {
      if (r.raw_ticks_per_s > 0) {
        std::printf(
            " %.0f | %s |", r.raw_ticks_per_s,
            r.error.empty()
                ? (std::to_string(static_cast<int>(std::lround(100.0 * r.ticks_per_s / r.raw_ticks_per_s))) + " %")
                      .c_str()
                : "");
      } else {
        std::printf(" failed: %s | |", r.raw_error.c_str());
      }
    }
    std::printf("\n");
  }
  if (!json.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : runs) {
      nlohmann::json run = {{"agents", r.agents}, {"envs", r.envs}, {"profile", r.profile}, {"ok", r.error.empty()}};
      if (r.error.empty()) {
        run.update({{"ticks", r.ticks},
                    {"ticks_per_s", r.ticks_per_s},
                    {"env_steps_per_s", r.ticks_per_s * r.envs},
                    {"tick_p50_us", r.p50_us},
                    {"tick_p99_us", r.p99_us}});
        // Negative: the run was too short to sample the CPU.
        if (r.busy_cores >= 0) run.update({{"busy_cores", r.busy_cores}, {"cpu_per_tick_us", r.cpu_per_tick_us}});
        if (r.raw_ticks_per_s > 0) run["raw_ticks_per_s"] = r.raw_ticks_per_s;
        if (r.bytes_per_robot_tick >= 0)
          run.update({{"bytes_per_robot_tick", r.bytes_per_robot_tick}, {"most_bytes_per_robot_tick", r.most_bytes}});
        if (!r.raw_error.empty()) run["raw_error"] = r.raw_error;
      } else {
        run["error"] = r.error;
      }
      j.push_back(std::move(run));
    }
    if (auto s = write_json_file(json, j); !s.is_ok()) {
      std::cerr << "mapless bench dds: " << s.message() << "\n";
      return 1;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace mapless::cli
