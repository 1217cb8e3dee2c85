#include "mapless/dds/agent_main.hpp"

#include <iostream>
#include <string>

#include "mapless/dds/agent_app.hpp"
#include "mapless/dds/process.hpp"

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
  cli.add_flag("--greedy", o.greedy, "take the most likely move instead of sampling");
  cli.add_flag("--train", o.train, "collect rollouts for mapless-trainer and take its weights");
  cli.add_option("--exchange-timeout-ms", timeout,
                 "longest wait for the other robots' trajectories in a tick, in ms (default: comm.exchange_timeout_ms)")
      ->check(integer_in(0, 600000))
      ->type_name("MS");
  cli.add_flag("--verbose", o.progress, "print each episode's summary");
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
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
