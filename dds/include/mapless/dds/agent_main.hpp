#pragma once
// The mapless-agent process: parse the command line, load the experiment and the policy, build
// the agent, run until the simulator's last episode or a signal. agent/main.cpp calls it.

#include <cstdint>
#include <functional>

namespace mapless::dds {

/// Runs mapless-agent with `argv`; returns the exit code (0, 1 on failure, 2 on a bad command
/// line). `after_decision`, if set, is called after each action, on the thread that took it.
int agent_main(int argc, char** argv, std::function<void(std::uint64_t decisions)> after_decision = {});

}  // namespace mapless::dds
