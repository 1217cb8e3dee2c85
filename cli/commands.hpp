#pragma once
// The subcommands of the `mapless` tool. Each returns the process exit code.

#include <string>
#include <vector>

namespace mapless::cli {

/// `mapless eval --config FILE [...]`; with `random_walk` the random-walk baseline, one line
/// per episode (`mapless random-walk`).
int eval_command(const std::vector<std::string>& args, bool random_walk);

/// `mapless optimum --config FILE [--map PATH]`: the exact shortest exploration of a small map.
int optimum_command(const std::vector<std::string>& args);

/// `mapless launch --config FILE [...]`: simulator and agents as separate processes over DDS.
int launch_command(const std::vector<std::string>& args);

/// `mapless train --config FILE [--out DIR] [--steps N] [--seed S] [--init ROBOT=CHECKPOINT]...`
int train_command(const std::vector<std::string>& args);

}  // namespace mapless::cli
