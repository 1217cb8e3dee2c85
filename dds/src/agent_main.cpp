#include "mapless/dds/agent_main.hpp"

#include <iostream>
#include <string>

#include "mapless/dds/agent_app.hpp"
#include "mapless/dds/process.hpp"

namespace mapless::dds {

int agent_main(int argc, char** argv, std::function<void(std::uint64_t)> after_decision) {
  constexpr const char* kUsage =
      "usage: mapless-agent --config FILE --robot-id K [--domain D] [--profile udp_loopback|shm|FILE.xml:PROFILE]\n"
      "                     [--seed S] [--security DIR] [--envs N] [--policy CHECKPOINT] [--greedy] [--train] [--exchange-timeout-ms MS] [--verbose]\n";
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << kUsage;
      return 0;
    }
  }
  auto args = Args::parse({argv + 1, argv + argc}, with_process_options({{"robot-id", true}, {"envs", true}, {"policy", true},
                                                                               {"greedy", false}, {"exchange-timeout-ms", true}, {"train", false},
                                                                               {"verbose", false}}));
  if (!args.ok()) {
    std::cerr << "mapless-agent: " << args.status().message() << "\n" << kUsage;
    return 2;
  }
  // An agent reads no map (a robot has none): the experiment's map files need not exist here.
  auto common = read_process_options(args.value(), MapFiles::kIgnore);
  if (!common.ok()) {
    std::cerr << "mapless-agent: " << common.status().message() << "\n";
    return 2;
  }
  if (!args->has("robot-id")) {
    std::cerr << "mapless-agent: --robot-id K is required\n" << kUsage;
    return 2;
  }
  AgentOptions o;
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  const auto robot = args->get_int("robot-id", 0, 0, 1023);
  const auto envs = args->get_int("envs", 1, 1, 1024);
  const auto timeout = args->get_int("exchange-timeout-ms", common->experiment.config.comm().exchange_timeout_ms(), 0, 600000);
  for (const auto* r : {&robot, &envs, &timeout}) {
    if (!r->ok()) {
      std::cerr << "mapless-agent: " << r->status().message() << "\n";
      return 2;
    }
  }
  o.robot_id = static_cast<int>(*robot);
  o.envs = static_cast<int>(*envs);
  o.exchange_timeout_ms = static_cast<int>(*timeout);
  o.policy = args->get("policy").value_or("");
  o.greedy = args->has("greedy");
  o.train = args->has("train");
  o.progress = args->has("verbose");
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
