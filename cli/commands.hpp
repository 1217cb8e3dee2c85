#pragma once
// The subcommands of the `mapless` tool. Each returns the process exit code.

#include <string>
#include <vector>

namespace mapless::cli {

/// `mapless random-walk --config FILE [--episodes N] [--seed S] [--map PATH] [--record OUT]`
int random_walk_command(const std::vector<std::string>& args);

/// `mapless train --config FILE [--out DIR] [--steps N] [--seed S] [--init ROBOT=CHECKPOINT]...`
int train_command(const std::vector<std::string>& args);

}  // namespace mapless::cli
