#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <optional>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "process_util.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/stop_signal.hpp"

namespace mapless::cli {
namespace {

namespace fs = std::filesystem;


int count_episodes(const std::string& log) {
  std::ifstream in(log);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.rfind("mapless-sim: episode ", 0) == 0;
  return n;
}

}  // namespace

int launch_command(const std::vector<std::string>& argv) {
  CLI::App cli("Runs the simulator and one agent process per robot (and, with --train, the trainer) over DDS, "
               "shows progress, and prints each episode's figures and each link's loss.",
               "mapless launch");
  std::string config, out_arg, profile, security, seed, deadline, png, steps, mcap, tick_ms;
  int view_port = -1, observers = 0;
  int episodes = 10, envs_arg = 0, domain = 0;
  bool greedy = false, train = false;
  std::map<int, std::string> policy_of;
  cli.add_option("--config", config, "experiment file (Protobuf text format)")->required()->type_name("FILE");
  cli.add_option("--episodes", episodes, "episodes to run (evaluation)")->check(integer_in(1, 1000000000))->capture_default_str();
  cli.add_option("--out", out_arg, "folder of the logs, records and picture (default: runs/NAME-launch)")->type_name("DIR");
  cli.add_option("--domain", domain, "DDS domain id (default: MAPLESS_DOMAIN, else one drawn from the process id)")
      ->check(integer_in(0, kLastDdsDomain));
  cli.add_option("--profile", profile, "transport profile: udp_loopback (default), shm, or FILE.xml:PROFILE")->type_name("P");
  cli.add_option("--security", security, "DDS Security folder (deploy/security/make-certs.sh)")->type_name("DIR");
  cli.add_option("--seed", seed, "random seed (default: the experiment's)")->check(unsigned_integer())->type_name("S");
  cli.add_flag("--greedy", greedy, "the agents take the most likely move instead of sampling");
  std::string baseline;
  cli.add_option("--baseline", baseline,
                 "the agents drive by a baseline instead of the policies: openings (hand-made, map-free) or frontier (each "
                 "agent its own grid, map updates sent through the communication module)")
      ->check(CLI::IsMember({"openings", "frontier"}));
  std::string opening_policy;
  cli.add_option("--openings-policy", opening_policy,
                 "--baseline openings: each agent's opening chosen by this learned policy (mapless train-openings)")
      ->type_name("FILE");
  // --baseline frontier's options, passed on to each agent as given (mapless-agent checks them).
  std::array<std::pair<std::string, std::string>, 5> frontier_args{{{"--frontier-assignment", ""},
                                                                    {"--frontier-maps", ""},
                                                                    {"--map-history", ""},
                                                                    {"--map-keyframe-ticks", ""},
                                                                    {"--teammate-avoidance", ""}}};
  for (auto& [option, value] : frontier_args) {
    cli.add_option(option, value, "--baseline frontier: mapless-agent's " + option)->type_name("V");
  }
  add_robot_paths(cli, "--policy", policy_of, "policy of robot ROBOT instead of the experiment's (repeatable)");
  cli.add_option("--deadline-ms", deadline, "how long a tick waits for the agents' actions, in ms (default 2000)")
      ->check(integer_in(1, 600000))
      ->type_name("MS");
  cli.add_option("--png", png, "where to write the picture of episode 0 (default: OUT/episode_0.png)")->type_name("OUT.png");
  cli.add_option("--view", view_port, "also start mapless-view serving the run on this port (0: a free one); it prints the URL")
      ->check(integer_in(0, 65535))
      ->type_name("PORT");
  cli.add_option("--mcap", mcap, "also record environment 0 into this MCAP file (through mapless-view)")->type_name("OUT.mcap");
  cli.add_option("--observers", observers,
                 "readers of the scans besides the agents and the viewer (another DDS implementation, a logger) that the "
                 "simulator waits for before its first tick")
      ->check(integer_in(0, 64))
      ->capture_default_str();
  cli.add_option("--tick-ms", tick_ms, "each tick lasts at least this long, in ms: a run slowed down to be watched")
      ->check(integer_in(0, 60000))
      ->type_name("MS");
  cli.add_flag("--train", train, "train instead: the agents collect rollouts, mapless-trainer updates the networks");
  cli.add_option("--envs", envs_arg, "environments the simulator hosts (default: 1; with --train ppo.num_envs)")
      ->check(integer_in(1, 1024));
  cli.add_option("--steps", steps, "with --train: environment steps to train for (default: train.total_steps)")
      ->check(integer_in(1, 1000000000000LL))
      ->type_name("N");
  std::string train_json;
  cli.add_option("--json", train_json, "with --train: the trainer's summary of the run as JSON (schema: docs/json.md)")
      ->type_name("OUT");
  if (auto code = parse_command_line(cli, argv)) return *code;
  if (cli.count("--domain") == 0) {
    const auto d = default_domain(1 + static_cast<int>(::getpid() % 200));
    if (!d.ok()) {
      std::cerr << "mapless launch: " << d.status().message() << "\n";
      return 2;
    }
    domain = *d;
  }
  if (!baseline.empty() && (train || !policy_of.empty())) {
    std::cerr << "mapless launch: --baseline " << baseline << " drives the robots by hand-made rules: not with --train or --policy\n";
    return 2;
  }
  if (!opening_policy.empty() && baseline != "openings") {
    std::cerr << "mapless launch: --openings-policy goes with --baseline openings\n";
    return 2;
  }
  for (const auto& [option, value] : frontier_args) {
    if (!value.empty() && baseline != "frontier") {
      std::cerr << "mapless launch: " << option << " is an option of --baseline frontier\n";
      return 2;
    }
  }
  if (!train_json.empty() && !train) {
    std::cerr << "mapless launch: --json is the trainer's summary: it needs --train\n";
    return 2;
  }
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless launch: " << experiment.status().message() << "\n";
    return 1;
  }
  if (auto s = train ? check_trains_over_dds(experiment->config, experiment->path)
                     : check_runs_over_dds(experiment->config, experiment->path);
      !s.is_ok()) {
    std::cerr << "mapless launch: " << s.message() << "\n";
    return 1;
  }
  const int envs = envs_arg > 0 ? envs_arg : train ? experiment->config.ppo().num_envs() : 1;
  const int robots = experiment->config.world().num_robots();
  for (const auto& [r, path] : policy_of) {
    if (r >= robots) {
      std::cerr << "mapless launch: --policy " << r << "=" << path << ": robot index outside [0, " << robots << ")\n";
      return 2;
    }
  }
  const std::string name = experiment->config.name().empty() ? "run" : experiment->config.name();
  const fs::path out = out_arg.empty() ? fs::path("runs/" + name + "-launch") : fs::path(out_arg);
  std::error_code ec;
  fs::create_directories(out / "records", ec);
  if (ec) {
    std::cerr << "mapless launch: --out " << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  const fs::path bin = bin_dir();
  std::vector<std::string> common = {"--config", fs::absolute(config).string(), "--domain", std::to_string(domain)};
  if (!profile.empty()) common.insert(common.end(), {"--profile", profile});
  if (!seed.empty()) common.insert(common.end(), {"--seed", seed});
  if (!security.empty()) common.insert(common.end(), {"--security", fs::absolute(security).string()});

  const auto& stop = install_stop_handler();
  std::vector<Child> children;
  auto start = [&](const std::string& child_name, std::vector<std::string> cmd) -> bool {
    auto pid = spawn(cmd, (out / (child_name + ".log")).string());
    if (!pid.ok()) {
      std::cerr << "mapless launch: " << pid.status().message() << "\n";
      return false;
    }
    children.push_back({child_name, pid.value(), 0, true});
    return true;
  };
  bool ok = true;
  // The viewer first: the simulator waits for it (--observers) so that it sees the run from tick 0.
  const bool view = view_port >= 0 || !mcap.empty();
  if (view) {
    std::vector<std::string> cmd = {(bin / "mapless-view").string(), "--envs", std::to_string(envs)};
    if (view_port >= 0) {
      cmd.insert(cmd.end(), {"--port", std::to_string(view_port)});
    } else {
      cmd.push_back("--no-server");
    }
    if (!mcap.empty()) cmd.insert(cmd.end(), {"--mcap", fs::absolute(mcap).string()});
    cmd.insert(cmd.end(), common.begin(), common.end());
    ok = start("view", cmd);
    // Its first line names the address to open.
    const auto view_log = (out / "view.log").string();
    for (int i = 0; ok && view_port >= 0 && i < 200; ++i) {
      std::ifstream vin(view_log);
      std::string vline;
      bool shown = false;
      while (std::getline(vin, vline)) {
        if (const auto at = vline.find("open http://"); at != std::string::npos) {
          std::fprintf(stderr, "mapless launch: watch the run: %s\n", vline.c_str() + at);
          shown = true;
        }
      }
      if (shown) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  for (int r = 0; r < robots && ok; ++r) {
    std::vector<std::string> cmd = {(bin / "mapless-agent").string(), "--robot-id", std::to_string(r), "--verbose", "--envs",
                                    std::to_string(envs)};
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (train && robot_config(experiment->config, r).learn()) cmd.push_back("--train");
    if (policy_of.count(r)) cmd.insert(cmd.end(), {"--policy", policy_of[r]});
    if (greedy) cmd.push_back("--greedy");
    if (!baseline.empty()) cmd.insert(cmd.end(), {"--baseline", baseline});
    if (!opening_policy.empty()) cmd.insert(cmd.end(), {"--openings-policy", fs::absolute(opening_policy).string()});
    for (const auto& [option, value] : frontier_args) {
      if (!value.empty()) cmd.insert(cmd.end(), {option, value});
    }
    ok = start("agent" + std::to_string(r), cmd);
  }
  if (ok && train) {
    std::vector<std::string> cmd = {(bin / "mapless-trainer").string(), "--envs", std::to_string(envs), "--out", out.string()};
    if (!train_json.empty()) cmd.insert(cmd.end(), {"--json", fs::absolute(train_json).string()});
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (!steps.empty()) cmd.insert(cmd.end(), {"--steps", steps});
    ok = start("trainer", cmd);
  }
  if (ok) {
    // Training runs until the trainer is done; evaluation for a number of episodes.
    std::vector<std::string> cmd = {(bin / "mapless-sim").string(), "--envs", std::to_string(envs), "--episodes",
                                    train ? "0" : std::to_string(episodes), "--records", (out / "records").string()};
    if (train) cmd = {(bin / "mapless-sim").string(), "--envs", std::to_string(envs), "--episodes", "0", "--quiet"};
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (!deadline.empty()) cmd.insert(cmd.end(), {"--deadline-ms", deadline});
    if (view || observers > 0) cmd.insert(cmd.end(), {"--observers", std::to_string(observers + (view ? 1 : 0))});
    if (!tick_ms.empty()) cmd.insert(cmd.end(), {"--tick-ms", tick_ms});
    ok = start("sim", cmd);
  }
  std::fprintf(stderr, "mapless launch: %s: simulator and %d agent(s) in DDS domain %lld, logs in %s\n", name.c_str(), robots,
               static_cast<long long>(domain), out.string().c_str());

  const auto sim_log = (out / "sim.log").string();
  int last_shown = -1;
  std::optional<std::chrono::steady_clock::time_point> sim_done_at;
  bool failed = !ok;
  while (true) {
    int running = 0;
    for (auto& c : children) {
      if (!c.running) continue;
      const pid_t w = ::waitpid(c.pid, &c.status, WNOHANG);
      if (w == c.pid) {
        c.running = false;
        const bool clean = WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
        if (!clean && !stop.load()) {
          std::fprintf(stderr, "mapless launch: %s stopped with %s (see %s)\n", c.name.c_str(), describe(c.status).c_str(),
                       (out / (c.name + ".log")).string().c_str());
          failed = true;
        }
        if (c.name == (train ? "trainer" : "sim")) sim_done_at = std::chrono::steady_clock::now();
      } else {
        ++running;
      }
    }
    if (running == 0) break;
    const int shown = train ? 0 : count_episodes(sim_log);
    if (!train && shown != last_shown) {
      std::fprintf(stderr, "mapless launch: %d/%lld episodes\n", shown, static_cast<long long>(episodes));
      last_shown = shown;
    }
    // Stop everything on a signal, on a failure, or when the agents outlive the simulator.
    // Training ends with the trainer: the simulator and the agents are then stopped at once.
    const bool linger = sim_done_at && std::chrono::steady_clock::now() - *sim_done_at > std::chrono::seconds(train ? 0 : 10);
    if (stop.load() || failed || linger) {
      stop_all(children, 5000);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (train) {
    // The trainer's summary: steps and the first and last returns of each learning robot.
    std::ifstream tin(out / "trainer.log");
    std::string tline;
    while (std::getline(tin, tline)) {
      if (tline.find("env steps;") != std::string::npos || tline.find("mean return") != std::string::npos) std::printf("%s\n", tline.c_str());
    }
    if (stop.load()) return 130;
    if (!failed) std::printf("checkpoints and metrics in %s\n", out.string().c_str());
    return failed ? 1 : 0;
  }
  // The simulator's log ends with one line per episode; show them, then the loss of each link.
  std::ifstream in(sim_log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("mapless-sim: episode ", 0) == 0) std::printf("%s\n", line.c_str() + 13);
  }
  for (int r = 0; r < robots; ++r) {
    std::ifstream alog(out / ("agent" + std::to_string(r) + ".log"));
    while (std::getline(alog, line)) {
      if (line.find(": link ") != std::string::npos) std::printf("%s\n", line.c_str());
    }
  }
  if (view) {
    std::ifstream vlog(out / "view.log");
    while (std::getline(vlog, line)) {
      if (line.find("ticks and") != std::string::npos || line.find("recorded ") != std::string::npos) std::printf("%s\n", line.c_str());
    }
  }
  if (stop.load()) {
    std::fprintf(stderr, "mapless launch: stopped by a signal\n");
    return 130;
  }
  if (!failed) {
    if (png.empty()) png = (out / "episode_0.png").string();
    if (auto s = render_record_file(experiment->config, (out / "records" / "episode_0.pbtxt").string(), png, 16); !s.is_ok()) {
      std::fprintf(stderr, "mapless launch: picture: %s\n", s.message().c_str());
      return 1;
    }
    std::printf("picture of episode 0: %s\n", png.c_str());
  }
  return failed ? 1 : 0;
}

}  // namespace mapless::cli
