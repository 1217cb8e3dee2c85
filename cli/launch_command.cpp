#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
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
#include "mapless/common/args.hpp"
#include "mapless/common/config.hpp"

namespace mapless::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
extern "C" void on_launch_signal(int) { g_stop.store(true); }

constexpr const char* kUsage =
    "usage: mapless launch --config FILE [--episodes N] [--out DIR] [--domain D] [--profile P] [--seed S] [--security DIR]\n"
    "                      [--greedy] [--policy ROBOT=CHECKPOINT]... [--deadline-ms MS] [--png OUT]\n"
    "                      [--train [--envs N] [--steps N]]\n";

int count_episodes(const std::string& log) {
  std::ifstream in(log);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.rfind("mapless-sim: episode ", 0) == 0;
  return n;
}

}  // namespace

int launch_command(const std::vector<std::string>& argv) {
  std::vector<std::string> rest;
  auto policies = take_robot_paths(argv, "--policy", rest);
  if (!policies.ok()) {
    std::cerr << "mapless launch: " << policies.status().message() << "\n" << kUsage;
    return 2;
  }
  auto args = Args::parse(rest, {{"config", true}, {"episodes", true}, {"out", true}, {"domain", true}, {"profile", true}, {"security", true},
                                 {"seed", true}, {"greedy", false}, {"deadline-ms", true}, {"png", true},
                                 {"train", false}, {"envs", true}, {"steps", true}});
  if (!args.ok() || !args->has("config")) {
    std::cerr << "mapless launch: " << (args.ok() ? "--config FILE is required" : args.status().message()) << "\n" << kUsage;
    return 2;
  }
  auto experiment = load_experiment(*args->get("config"));
  if (!experiment.ok()) {
    std::cerr << "mapless launch: " << experiment.status().message() << "\n";
    return 1;
  }
  const bool train = args->has("train");
  const auto episodes = args->get_int("episodes", 10, 1, 1000000000);
  const auto envs = args->get_int("envs", train ? experiment->config.ppo().num_envs() : 1, 1, 1024);
  if (!envs.ok()) {
    std::cerr << "mapless launch: " << envs.status().message() << "\n";
    return 2;
  }
  const auto domain = args->get_int("domain", 1 + static_cast<long>(::getpid()) % 200, 0, 232);
  if (!episodes.ok() || !domain.ok()) {
    std::cerr << "mapless launch: " << (episodes.ok() ? domain : episodes).status().message() << "\n";
    return 2;
  }
  const int robots = experiment->config.world().num_robots();
  std::map<int, std::string> policy_of = policies.value();
  for (const auto& [r, path] : policy_of) {
    if (r >= robots) {
      std::cerr << "mapless launch: --policy " << r << "=" << path << ": robot index outside [0, " << robots << ")\n";
      return 2;
    }
  }
  const std::string name = experiment->config.name().empty() ? "run" : experiment->config.name();
  const fs::path out = args->get("out").value_or("runs/" + name + "-launch");
  std::error_code ec;
  fs::create_directories(out / "records", ec);
  if (ec) {
    std::cerr << "mapless launch: --out " << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  const fs::path bin = bin_dir();
  std::vector<std::string> common = {"--config", fs::absolute(*args->get("config")).string(), "--domain", std::to_string(*domain)};
  for (const char* opt : {"profile", "seed"}) {
    if (const auto v = args->get(opt)) {
      common.push_back(std::string("--") + opt);
      common.push_back(*v);
    }
  }
  if (const auto v = args->get("security")) {
    common.push_back("--security");
    common.push_back(fs::absolute(*v).string());
  }

  std::signal(SIGINT, on_launch_signal);
  std::signal(SIGTERM, on_launch_signal);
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
  for (int r = 0; r < robots && ok; ++r) {
    std::vector<std::string> cmd = {(bin / "mapless-agent").string(), "--robot-id", std::to_string(r), "--verbose", "--envs",
                                    std::to_string(*envs)};
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (train && robot_config(experiment->config, r).learn()) cmd.push_back("--train");
    if (policy_of.count(r)) cmd.insert(cmd.end(), {"--policy", policy_of[r]});
    if (args->has("greedy")) cmd.push_back("--greedy");
    ok = start("agent" + std::to_string(r), cmd);
  }
  if (ok && train) {
    std::vector<std::string> cmd = {(bin / "mapless-trainer").string(), "--envs", std::to_string(*envs), "--out", out.string()};
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (const auto st = args->get("steps")) cmd.insert(cmd.end(), {"--steps", *st});
    ok = start("trainer", cmd);
  }
  if (ok) {
    // Training runs until the trainer is done; evaluation for a number of episodes.
    std::vector<std::string> cmd = {(bin / "mapless-sim").string(), "--envs", std::to_string(*envs), "--episodes",
                                    train ? "0" : std::to_string(*episodes), "--records", (out / "records").string()};
    if (train) cmd = {(bin / "mapless-sim").string(), "--envs", std::to_string(*envs), "--episodes", "0", "--quiet"};
    cmd.insert(cmd.end(), common.begin(), common.end());
    if (const auto d = args->get("deadline-ms")) cmd.insert(cmd.end(), {"--deadline-ms", *d});
    ok = start("sim", cmd);
  }
  std::fprintf(stderr, "mapless launch: %s: simulator and %d agent(s) in DDS domain %lld, logs in %s\n", name.c_str(), robots,
               static_cast<long long>(*domain), out.string().c_str());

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
        if (!clean && !g_stop.load()) {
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
      std::fprintf(stderr, "mapless launch: %d/%lld episodes\n", shown, static_cast<long long>(*episodes));
      last_shown = shown;
    }
    // Stop everything on a signal, on a failure, or when the agents outlive the simulator.
    // Training ends with the trainer: the simulator and the agents are then stopped at once.
    const bool linger = sim_done_at && std::chrono::steady_clock::now() - *sim_done_at > std::chrono::seconds(train ? 0 : 10);
    if (g_stop.load() || failed || linger) {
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
    if (g_stop.load()) return 130;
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
  if (g_stop.load()) {
    std::fprintf(stderr, "mapless launch: stopped by a signal\n");
    return 130;
  }
  if (!failed) {
    const std::string png = args->get("png").value_or((out / "episode_0.png").string());
    if (auto s = render_record_file(experiment->config, (out / "records" / "episode_0.pbtxt").string(), png, 16); !s.is_ok()) {
      std::fprintf(stderr, "mapless launch: picture: %s\n", s.message().c_str());
      return 1;
    }
    std::printf("picture of episode 0: %s\n", png.c_str());
  }
  return failed ? 1 : 0;
}

}  // namespace mapless::cli
