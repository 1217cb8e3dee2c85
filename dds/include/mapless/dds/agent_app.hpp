#pragma once
// mapless-agent: one robot's exploration module, communication module and policy behind DDS.
// It takes its own scans and poses, publishes its trajectory each tick, receives the others'
// through the communication module (which applies the loss model), assembles the state, runs
// the policy and publishes the action.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "mapless/common/config.hpp"
#include "mapless/common/latency.hpp"
#include "mapless/dds/participant.hpp"

namespace mapless::dds {

/// The frontier baseline's robot (`mapless-agent --baseline frontier`): the trainer's FrontierRobot,
/// its map updates sent on mapless/map_updates/K through the same loss as the trajectories; what
/// `mapless eval --baseline frontier --frontier-maps sent|own` runs in one process. Not in an
/// inference-only build (MAPLESS_AGENT_ONLY).
struct FrontierAgentOptions {
  bool on = false;
  /// nearest, minpos or utility (FrontierAssignment).
  std::string assignment = "utility";
  /// Send map updates (maps sent); off: each robot maps alone (nothing shared).
  bool share = true;
  /// MapSharingOptions: ticks of history a message carries again, ticks between keyframes.
  int history_ticks = 2;
  int keyframe_ticks = 50;
  /// Keep out of, and from beside, teammates' heard positions.
  bool avoid_teammates = true;
};

/// True when this build's agent has the frontier baseline.
bool agent_has_frontier();

/// How an agent process runs.
struct AgentOptions {
  int domain_id = 0;
  Profile profile;
  int robot_id = 0;
  /// Environments the simulator hosts; this agent serves robot_id in each.
  int envs = 1;
  /// Checkpoint of the policy; "" takes robot[robot_id].policy of the experiment.
  std::string policy;
  /// Drive the robot with the hand-made map-free explorer (OpeningsRobot) instead of a policy:
  /// the experiment readied by prepare_openings_experiment, as `mapless eval --baseline openings`.
  bool openings = false;
  /// With `openings`: the learned choice of opening of this policy file (mapless train-openings),
  /// as `mapless eval --openings-policy`; "" keeps the hand rule.
  std::string opening_policy;
  /// Drive the robot with the frontier baseline instead of a policy.
  FrontierAgentOptions frontier;
  bool greedy = false;
  /// Training: send a rollout every ppo.rollout_steps decisions per environment, act with the
  /// weights the trainer publishes (waiting for each new version after a rollout).
  bool train = false;
  /// Seed of the policy's sampling stream (the experiment's seed by default).
  std::uint64_t seed = 1;
  /// How long a tick waits for the other robots' trajectories that the loss model lets through.
  int exchange_timeout_ms = 1000;
  /// How long the start waits for every other agent to be discovered, milliseconds.
  int startup_timeout_ms = 30000;
  bool progress = false;
  /// Called where the decision was taken (a Fast DDS receive thread, or the thread in run() for a
  /// deadline) after each action is written, with the number of decisions so
  /// far (tests observe the loop through it; empty in the product).
  std::function<void(std::uint64_t decisions)> after_decision;
};

/// Counts an agent keeps.
struct AgentStats {
  std::uint64_t decisions = 0;
  std::uint64_t rejected_samples = 0;     // malformed or out of range
  std::uint64_t trajectories_missing = 0;  // let through by the loss model, never arrived in time
  std::uint64_t transitions_dropped = 0;   // training: actions the simulator never applied
  std::uint64_t ticks_skipped = 0;         // training: ticks the simulator left while the policy was awaited
  std::uint64_t lagged_decisions = 0;      // training with policy lag: decisions by the weights before the round's
  /// Trajectories this agent sent (one per environment and tick, with the memory of what was seen
  /// when the experiment keeps one) and their bytes, serialized (CDR; the batch's 12 bytes a
  /// sample and the RTPS and transport headers not counted).
  std::uint64_t trajectories_sent = 0;
  std::uint64_t trajectory_bytes = 0;
  /// The largest trajectory element sent, serialized (with its memory), bytes.
  std::uint64_t trajectory_max_bytes = 0;
  /// The frontier baseline: map update samples sent, their bytes (serialized) and the largest; map
  /// updates the loss model let through whose sample did not arrive in time.
  std::uint64_t map_updates_sent = 0;
  std::uint64_t map_bytes = 0;
  std::uint64_t map_max_bytes = 0;
  std::uint64_t map_updates_missing = 0;
  /// From the reception of the last input a decision needed (its scan or another robot's
  /// trajectory) to its action written, microseconds.
  LatencyHistogram decision_latency_us;
};

/// The agent process around ExplorationModule, CommModule and the actor network.
class AgentApp {
 public:
  /// Loads the policy and builds the DDS entities; throws BuildError with context.
  AgentApp(const ExperimentFile& experiment, AgentOptions options);
  ~AgentApp();

  /// Serves ticks until the simulator's last episode ends or `stop` is set.
  Status run(const std::atomic<bool>& stop);
  const AgentStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapless::dds
