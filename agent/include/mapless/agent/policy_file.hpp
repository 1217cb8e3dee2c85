#pragma once
// Policy files: reading a checkpoint (Protobuf) back, with its version and shapes checked, and
// the networks it holds. All an inference-only agent needs; writing is in the trainer.

#include <string>

#include "mapless/agent/actor.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/common/status.hpp"
#include "mapless_checkpoint.pb.h"

namespace mapless {

/// Version written into every checkpoint; readers refuse any other.
inline constexpr std::uint32_t kCheckpointSchemaVersion = 1;

/// Reads a checkpoint and checks its version and the consistency of its shapes. A checkpoint
/// without a critic is an inference-only policy (see actor_only()): it acts, it cannot be trained on.
Result<checkpoint::Checkpoint> load_checkpoint(const std::string& path);
/// The same checks on a checkpoint's bytes; errors name `path`.
Result<checkpoint::Checkpoint> parse_checkpoint(const std::string& bytes, const std::string& path);

/// The inference-only policy of a checkpoint, for a robot's board: the actor, the experiment and
/// the counts; no critic and no optimiser state (about a sixth of the bytes).
checkpoint::Checkpoint actor_only(const checkpoint::Checkpoint& ckpt);

/// Copies a network of the checkpoint into `mlp`; refuses another shape.
Status restore_network(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp);

/// As restore_network, but a network with fewer inputs or fewer outputs than `mlp` (and otherwise
/// the same shape) is accepted: its weights fill the first inputs and outputs and the others get
/// zero weights and biases, so the widened network computes the same outputs while the extra inputs
/// start unused and each extra output starts at 0 (an actor's opening action).
Status restore_network_widening(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp);

/// Loads the actor of a checkpoint for a robot whose state has `state_size` numbers; refuses a
/// policy of another input size, naming both sizes, and a recurrent one or one with a point encoder
/// (see load_policy).
Result<Mlp<float>> load_actor(const std::string& path, int state_size);
/// The actor of a loaded checkpoint, with the same checks as load_actor.
Result<Mlp<float>> actor_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size);

/// Loads the actor of a checkpoint, feedforward, recurrent or with a point encoder, for a robot whose state has
/// `state_size` numbers; refuses a policy of another input size, naming both sizes.
Result<Actor> load_policy(const std::string& path, int state_size);
/// The actor of a loaded checkpoint, with the same check as load_policy.
Result<Actor> policy_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size);

/// The point encoder of a checkpoint's sizes and point sets (zero weights), for parse_checkpoint's
/// checked checkpoints.
PointEncoder<float> point_encoder_of(const checkpoint::PointEncoder& pe);
/// Copies the checkpoint's point encoder into `points`; refuses other point sets or sizes.
Status restore_points(const checkpoint::PointEncoder& pe, const std::string& what, PointEncoder<float>& points);

/// Copies the checkpoint's recurrent core into `gru`; refuses another shape.
Status restore_core(const checkpoint::Network& net, const std::string& what, Gru<float>& gru);

}  // namespace mapless
