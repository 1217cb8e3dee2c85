#pragma once
// Checkpoints of one robot's networks and optimiser: Protobuf, written atomically. Reading a
// policy back is in mapless/agent/policy_file.hpp (the agent alone needs only that).

#include <string>

#include "mapless/agent/policy_file.hpp"
#include "mapless/common/status.hpp"
#include "mapless/trainer/ppo.hpp"

namespace mapless {

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, fsync, rename,
/// fsync of the folder. A crash leaves the old file or the new one, never a torn one.
Status write_file_atomically(const std::string& path, const std::string& bytes);

/// Builds the checkpoint of `learner` for robot `robot`.
checkpoint::Checkpoint make_checkpoint(const PpoLearner& learner, int robot, const config::Experiment& experiment,
                                       std::int64_t env_steps, std::int64_t updates);

/// Saves a checkpoint atomically.
Status save_checkpoint(const checkpoint::Checkpoint& ckpt, const std::string& path);

/// Copies networks (and optimiser state if present) into `learner`; refuses another shape.
Status restore_learner(const checkpoint::Checkpoint& ckpt, const std::string& path, PpoLearner& learner);

}  // namespace mapless
