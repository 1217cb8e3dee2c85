#include "mapless/dds/agent_main.hpp"

#include <cstdio>
#include <iostream>
#include <string>

#include "mapless/dds/agent_app.hpp"
#include "mapless/dds/process.hpp"
#include "mapless/dds/ros2_agent.hpp"

namespace mapless::dds {

int agent_main(int argc, char** argv, std::function<void(std::uint64_t)> after_decision) {
  CLI::App cli("One robot's agent process: takes its scans over DDS, exchanges trajectories with the "
               "other robots through its communication module, and publishes its moves.",
               "mapless-agent");
  ProcessArgs process;
  add_process_options(cli, process);
  AgentOptions o;
  std::string timeout;
  cli.add_option("--robot-id", o.robot_id, "the robot this agent drives")->required()->check(integer_in(0, 1023))->type_name("K");
  cli.add_option("--envs", o.envs, "environments the simulator hosts (one decision each per tick)")
      ->check(integer_in(1, 1024))
      ->capture_default_str();
  cli.add_option("--policy", o.policy, "checkpoint or exported policy (default: the robot's policy in the experiment)")
      ->type_name("CHECKPOINT");
  std::string baseline;
  cli.add_option("--baseline", baseline,
                 "drive the robot with a baseline instead of a policy: openings, the hand-made map-free explorer; frontier, "
                 "the map-based explorer keeping its own grid (mapless eval --baseline frontier --frontier-maps sent)")
      ->check(CLI::IsMember({"openings", "frontier"}));
  cli.add_option("--openings-policy", o.opening_policy,
                 "--baseline openings: the opening chosen by this learned policy (mapless train-openings), its most "
                 "likely choice with --greedy, else drawn")
      ->type_name("FILE");
  FrontierAgentOptions& f = o.frontier;
  std::string maps = "sent", avoidance = "on";
  cli.add_option("--frontier-assignment", f.assignment, "--baseline frontier: nearest, minpos or utility (as mapless eval)")
      ->check(CLI::IsMember({"nearest", "minpos", "utility"}))
      ->capture_default_str();
  cli.add_option("--frontier-maps", maps,
                 "--baseline frontier: sent (map updates to the teammates on mapless/map_updates/K, through the "
                 "communication module's loss and delay) or own (nothing sent)")
      ->check(CLI::IsMember({"sent", "own"}))
      ->capture_default_str();
  cli.add_option("--map-history", f.history_ticks, "--frontier-maps sent: ticks of earlier scans a message carries again")
      ->check(integer_in(0, 16))
      ->capture_default_str();
  cli.add_option("--map-keyframe-ticks", f.keyframe_ticks,
                 "--frontier-maps sent: ticks between keyframes (the whole grid, 2 bits a cell); 0 = never")
      ->check(integer_in(0, 100000))
      ->capture_default_str();
  cli.add_option("--teammate-avoidance", avoidance, "--baseline frontier: keep out of and from beside teammates' heard positions")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cli.add_flag("--greedy", o.greedy, "take the most likely move instead of sampling");
  cli.add_flag("--train", o.train, "collect rollouts for mapless-trainer and take its weights");
  cli.add_option("--exchange-timeout-ms", timeout,
                 "longest wait for the other robots' trajectories in a tick, in ms (default: comm.exchange_timeout_ms)")
      ->check(integer_in(0, 600000))
      ->type_name("MS");
  cli.add_flag("--verbose", o.progress, "print each episode's summary");
  bool ros2 = false, cmd_vel = false;
  std::string ros_namespace;
  std::int64_t steps = 0;
  cli.add_flag("--ros2", ros2,
               "drive a ROS 2 robot: its laser on NS/scan and odometry on NS/odom, each move a goal on NS/goal_pose "
               "(robot[K].ros2 of the experiment maps them onto the team frame)");
  cli.add_option("--namespace", ros_namespace, "with --ros2: the robot's ROS 2 namespace")->type_name("NS");
  cli.add_flag("--cmd-vel", cmd_vel, "with --ros2: send geometry_msgs/Twist on NS/cmd_vel instead of goal poses");
  cli.add_option("--steps", steps, "with --ros2: stop after this many moves (0: when stopped)")
      ->check(integer_in(0, 1000000000000LL))
      ->capture_default_str();
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
  if (!ros2 && (cmd_vel || !ros_namespace.empty() || steps != 0)) {
    std::cerr << "mapless-agent: --namespace, --cmd-vel and --steps need --ros2\n";
    return 2;
  }
  o.openings = baseline == "openings";
  if (!o.opening_policy.empty() && !o.openings) {
    std::cerr << "mapless-agent: --openings-policy goes with --baseline openings\n";
    return 2;
  }
  if (!o.opening_policy.empty() && ros2) {
    std::cerr << "mapless-agent: --openings-policy drives a simulated robot: not with --ros2\n";
    return 2;
  }
  f.on = baseline == "frontier";
  f.share = maps == "sent";
  f.avoid_teammates = avoidance == "on";
  if (!baseline.empty() && (o.train || !o.policy.empty())) {
    std::cerr << "mapless-agent: --baseline " << baseline << " drives the robot by hand-made rules: not with --train or --policy\n";
    return 2;
  }
  for (const char* name : {"--frontier-assignment", "--frontier-maps", "--map-history", "--map-keyframe-ticks", "--teammate-avoidance"}) {
    if (!f.on && cli.count(name) > 0) {
      std::cerr << "mapless-agent: " << name << " is an option of --baseline frontier\n";
      return 2;
    }
  }
  if (f.on && !agent_has_frontier()) {
    std::cerr << "mapless-agent: --baseline frontier: this is an inference-only build (MAPLESS_AGENT_ONLY), without the frontier baseline\n";
    return 2;
  }
  if (f.on && ros2) {
    std::cerr << "mapless-agent: --baseline frontier needs the simulator's grid: not with --ros2\n";
    return 2;
  }
  if (ros2 && o.train) {
    std::cerr << "mapless-agent: --ros2 drives a robot with a trained policy; --train is for the simulator\n";
    return 2;
  }
  // An agent reads no map (a robot has none): the experiment's map files need not exist here.
  auto common = read_process_options(process, MapFiles::kIgnore);
  if (!common.ok()) {
    std::cerr << "mapless-agent: " << common.status().message() << "\n";
    return 2;
  }
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  o.exchange_timeout_ms = timeout.empty() ? common->experiment.config.comm().exchange_timeout_ms() : std::stoi(timeout);
  o.after_decision = std::move(after_decision);
  if (ros2) {
    Ros2AgentOptions r;
    r.domain_id = o.domain_id;
    r.profile = o.profile;
    r.robot_id = o.robot_id;
    r.ros_namespace = ros_namespace;
    r.cmd_vel = cmd_vel;
    r.policy = o.policy;
    r.greedy = o.greedy;
    r.openings = o.openings;
    r.seed = o.seed;
    r.steps = steps;
    r.progress = o.progress;
    try {
      Ros2AgentApp app(common->experiment, r);
      std::fprintf(stderr, "mapless-agent %d: driving a ROS 2 robot: %s, %s -> %s\n", r.robot_id, app.topic("scan").c_str(),
                   app.topic("odom").c_str(), app.topic(cmd_vel ? "cmd_vel" : "goal_pose").c_str());
      const auto& stop = install_stop_handler();
      if (auto s = app.run(stop); !s.is_ok()) {
        std::cerr << "mapless-agent: " << s.message() << "\n";
        return 1;
      }
      const auto st = app.stats();
      std::fprintf(stderr, "mapless-agent %d: %llu moves, %llu goals reached, %llu timed out, %llu rejected samples\n", r.robot_id,
                   static_cast<unsigned long long>(st.decisions), static_cast<unsigned long long>(st.goals_reached),
                   static_cast<unsigned long long>(st.goals_timed_out), static_cast<unsigned long long>(st.rejected_samples));
      return 0;
    } catch (const BuildError& e) {
      std::cerr << "mapless-agent: " << e.what() << "\n";
      return 1;
    }
  }
  try {
    AgentApp app(common->experiment, o);
    const auto& stop = install_stop_handler();
    if (auto s = app.run(stop); !s.is_ok()) {
      std::cerr << "mapless-agent: " << s.message() << "\n";
      return 1;
    }
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless-agent: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mapless::dds
