#pragma once
// Checkpoints of one robot's networks: Protobuf, written atomically, checked when read.

#include <string>

#include "mapless/common/status.hpp"
#include "mapless/trainer/ppo.hpp"
#include "mapless_checkpoint.pb.h"

namespace mapless {

/// Version written into every checkpoint; readers refuse any other.
inline constexpr std::uint32_t kCheckpointSchemaVersion = 1;

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, fsync, rename,
/// fsync of the folder. A crash leaves the old file or the new one, never a torn one.
Status write_file_atomically(const std::string& path, const std::string& bytes);

/// Builds the checkpoint of `learner` for robot `robot`.
checkpoint::Checkpoint make_checkpoint(const PpoLearner& learner, int robot, const config::Experiment& experiment,
                                       std::int64_t env_steps, std::int64_t updates);

/// Saves a checkpoint atomically.
Status save_checkpoint(const checkpoint::Checkpoint& ckpt, const std::string& path);

/// Reads a checkpoint and checks its version and the consistency of its shapes.
Result<checkpoint::Checkpoint> load_checkpoint(const std::string& path);
/// The same checks on a checkpoint's bytes; errors name `path`.
Result<checkpoint::Checkpoint> parse_checkpoint(const std::string& bytes, const std::string& path);

/// Copies networks (and optimiser state if present) into `learner`; refuses another shape.
Status restore_learner(const checkpoint::Checkpoint& ckpt, const std::string& path, PpoLearner& learner);

/// Copies a network of the checkpoint into `mlp`; refuses another shape.
Status restore_network(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp);

/// As restore_network, but a network with fewer inputs than `mlp` (and otherwise the same
/// shape) is accepted: its first-layer weights fill the first inputs and the others get zero
/// weights, so the widened network computes the same outputs while the extra inputs start unused.
Status restore_network_widening(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp);

/// Loads the actor of a checkpoint for a robot whose state has `state_size` numbers; refuses a
/// policy of another input size, naming both sizes.
Result<Mlp<float>> load_actor(const std::string& path, int state_size);
/// The actor of a loaded checkpoint, with the same check as load_actor.
Result<Mlp<float>> actor_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size);

}  // namespace mapless
