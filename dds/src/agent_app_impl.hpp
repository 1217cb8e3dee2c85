#pragma once
// The agent process's inside (private to dds/src): one environment's view of the robot, the DDS
// entities, and the steps of a tick. Split by concern over the sources of dds/src/:
//   agent_app.cpp      building the entities, the run() loop, resends, the end-of-run summary;
//   agent_receive.cpp  taking samples from the readers (scans with feedback, trajectories, policies);
//   agent_tick.cpp     the tick: begin (own scan in), finish (the others' trajectories in), act.
// The plain pieces they use are unit-tested on their own: RecentSamples (the inbox of received
// samples), RolloutBuilder (rollout collection) and PolicyVersions (policy updates).

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mapless/agent/actor.hpp"
#include "mapless/agent/comm_module.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/opening_action.hpp"
#include "mapless/agent/opening_scorer.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/dds/agent_app.hpp"
#include "mapless/dds/policy_versions.hpp"
#include "mapless/dds/rollout_builder.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/dds/sample_inbox.hpp"
#include "mapless_ddsPubSubTypes.h"
#ifdef MAPLESS_AGENT_FRONTIER
#include "mapless/trainer/frontier.hpp"
#endif

namespace mapless::dds {

namespace gen = mapless::msg;
using AgentClock = std::chrono::steady_clock;

/// Another robot's trajectories by tick: 64 ticks kept (a delay model may want old ones; older
/// than that is far behind), in fixed slots, so that receiving allocates nothing.
using Inbox = RecentSamples<gen::Trajectory, 64>;

/// The transport loss of the experiment for this agent, or none; throws BuildError for loss in the
/// middleware on a shared-memory profile.
std::optional<TransportLoss> transport_loss_of(const ExperimentFile& e, const AgentOptions& o);

struct AgentApp::Impl {
  // One environment's view of this robot.
  struct Env {
    Env(ExplorationModule m, CommModule c) : module(std::move(m)), comm(std::move(c)) {}
    ExplorationModule module;
    CommModule comm;
    bool sim_known = false;
    std::uint64_t sim_session = 0;
    std::array<std::uint64_t, 4> retired_sessions{};  // the last simulators left, newest last
    size_t retired_count = 0;
    bool retired(std::uint64_t s) const {
      for (size_t i = 0; i < std::min(retired_count, retired_sessions.size()); ++i) {
        if (retired_sessions[i] == s) return true;
      }
      return false;
    }
    void retire(std::uint64_t s) { retired_sessions[retired_count++ % retired_sessions.size()] = s; }
    RecentSamples<gen::LaserScan> scans;
    gen::LaserScan scan;  // of the tick being served
    // The tick being served: its observations were taken and the trajectory published, and the
    // others' trajectories are awaited until `exchange_deadline`.
    bool awaiting = false;
    std::uint32_t episode = 0;
    std::uint64_t tick = 0;
    bool served_any = false;
    std::uint32_t served_episode = 0;
    std::uint64_t served_tick = 0;
    AgentClock::time_point exchange_deadline;
    std::vector<bool> will_arrive;  // per other robot, decided once per tick
    std::vector<bool> silent;       // per other robot: missed the last exchange, not waited for
    // Trajectories received from the others, by (episode, tick), per robot.
    std::vector<Inbox> inbox;  // per sender
    // Training: the transitions of the current rollout (each completed by the next tick's step
    // feedback) and the last rollout sent, kept until the trainer's next version shows it arrived.
    RolloutBuilder rollout;
    // Training: the policy version this env waits for before it acts again (one past the version
    // of the rollout it sent). Per env: envs whose transitions were dropped fill their rollouts
    // later, and must go on acting until they do.
    long wait_version = -1;
    // Training: the round of the rollout being collected (its policy_version): the trainer's
    // version when the agent joined its session, one more for each rollout sent.
    long next_round = 0;
    bool state_ready = false;
    // Reception times (system clock, ns) of the newest scan taken, and of the newest input
    // of the tick being served: the start of its decision latency.
    std::int64_t last_input_ns = 0;
    std::int64_t inputs_ns = 0;
    std::vector<float> state_cache;
    // A recurrent actor's state in this environment: zeroed when an episode starts, carried on.
    std::vector<float> core_state;
    // Training a recurrent actor: its state before the last decision (restored when that
    // transition is dropped, so that the state follows the recorded transitions alone), and
    // whether it was zeroed since the last recorded transition.
    std::vector<float> core_before;
    bool core_started = false;
    // With --baseline openings: the hand-made explorer of this episode.
    std::optional<OpeningsRobot> explorer;
    // With --openings-policy: the stream of this episode's choices of opening.
    Rng choice_rng{1};
    ChoicePacing pacing;
    // A policy with the opening action (exploration.seen.opening_action): the explorer it hands
    // steps to, this episode's.
    std::optional<OpeningActionRobot> opening;
#ifdef MAPLESS_AGENT_FRONTIER
    // With --baseline frontier: the robot (kept across episodes, as one process keeps it), the
    // grid size of this episode, and the others' map updates by (episode, tick), per sender.
    std::optional<FrontierRobot> frontier;
    std::uint32_t grid_cells = 0;
    std::vector<RecentSamples<gen::MapUpdates, 16>> map_inbox;
#endif
  };

  ExperimentFile experiment;
  AgentOptions options;
  std::optional<TransportLoss> transport_loss;
  // Samples are handled where they arrive, on Fast DDS's receive threads (one thread hand-off per
  // hop instead of two), under `mutex`; the run() thread only keeps the deadlines. Declared ahead
  // of the participant: its readers may call the listener until they are deleted.
  enum class Source { kScan, kTrajectory, kSummary, kPolicy, kMapUpdates };
  // `robot`: the sender, for trajectories.
  using Listener = ForwardingListener<Impl, Source>;
  void take(Source source, int from, fdds::DataReader* reader) { on_data(source, from, reader); }
  std::mutex mutex;
  std::condition_variable woken;   // run() waits on it: finished, or a deadline moved
  bool running = false;            // decisions are taken (set by run() once the action writer is matched)
  bool closing = false;            // samples are left alone (run() returned, or the app is being deleted)
  std::deque<Listener> listeners;  // addresses stay put as listeners are added
  Participant participant;
  std::vector<fdds::DataReader*> trajectory_readers;  // per other robot (nullptr for this one)
  fdds::DataWriter* trajectory_writer;
  fdds::DataWriter* action_writer = nullptr;
  fdds::DataWriter* rollout_writer = nullptr;
  fdds::DataWriter* links_writer = nullptr;
  // The frontier baseline's map updates: readers per other robot (nullptr for this one), writer.
  std::vector<fdds::DataReader*> map_readers;
  fdds::DataWriter* map_writer = nullptr;
  bool sends_maps = false;  // --baseline frontier with maps sent, in a team
  gen::MapUpdates tx_map, rx_map;
  std::vector<Pose> heard_scratch;  // what the module heard of the teammates (frontier_move)
  // A fault that ends the run (a grid too large for a keyframe), reported by run().
  std::string fatal;
  gen::LinkStats tx_links;
  // Training: the version of the actor in use (-1 before the trainer's first) and its trainer session.
  PolicyVersions policy;
  AgentClock::time_point last_send;
  static constexpr int kResendAfterMs = 2000;
  std::uint64_t decisions_seen = 0;
  AgentClock::time_point last_progress = AgentClock::now();
  bool stuck_reported = false;
  std::uint64_t rollouts_resent = 0;
  int rollout_steps = 0;
  int policy_lag = 0;  // train.policy_lag: rounds an env may collect ahead of the policy it waits for
  int robots;
  std::vector<Env> envs;
  // The policy: its head alone, or with a recurrent core whose state each Env carries.
  Actor actor;
  // With --openings-policy: the learned choice of opening.
  std::optional<OpeningScorer> opening_scorer;
  // A policy with the opening action: whether it has one, and the choice it goes to (none: the hand rule's).
  bool opening_action = false;
  std::optional<OpeningScorer> opening_choice;
  Actor::Workspace ws;
  std::vector<float> logits = std::vector<float>(kNumActions);
  // Per sender: the trajectory sequence numbers seen over DDS (first, last, how many arrived).
  struct LinkSeen {
    bool any = false;
    std::uint64_t first = 0, last = 0, arrived = 0;
    std::uint64_t bytes = 0;  // of the samples that arrived (trajectories, map updates), serialized
  };
  std::vector<LinkSeen> seen;
  Rng rng;
  AgentStats stats;
  SampleLimits limits;
  SampleRejects rejects;
  bool finished = false;
  // What the ticks begun and decided in one pass of advance() send, per batch part; flush() writes
  // each non-empty batch once (one trajectory and one action sample per part, whatever the envs).
  std::vector<gen::TrajectoryBatch> tx_trajectories;
  // Trajectory elements written and kept for reuse, with the storage of their sequences (a fresh
  // element would allocate it again each tick).
  std::vector<gen::Trajectory> spare_trajectories;
  std::vector<gen::ActionBatch> tx_actions;
  std::vector<std::uint64_t> tx_trajectory_envs, tx_action_envs;  // per part: the envs in the batch
  // The next element of env `env`'s batch; a batch that has one of that env already is written
  // first (a batch holds each env once).
  gen::Trajectory& next_trajectory(int env);
  gen::Action& next_action(int env);
  std::uint64_t trajectory_seq = 0;

  Impl(const ExperimentFile& e, AgentOptions o);

  ~Impl() {
    std::lock_guard<std::mutex> lock(mutex);
    closing = true;  // the members below the participant go first; its readers must leave them be
  }

  // A new listener for a reader of `source` (from robot `from`), owned here.
  Listener* listen(Source source, int from = -1) { return &listeners.emplace_back(this, source, from); }

  // Whether robot j is in line of sight at the tick being served (the simulator's bits in the scan).
  static bool in_sight(const Env& env, int j) { return ((env.scan.in_sight() >> j) & 1u) != 0; }
  // The team's state of the env's current scan (for the trainer's centralised critic).
  static std::span<const float, gen::kTeamState> team_state(const Env& env) {
    return std::span<const float, gen::kTeamState>(env.scan.team_state().data(), gen::kTeamState);
  }

  // True when a scan of a later tick than the open one is in: the simulator has moved on.
  static bool moved_on(const Env& env) { return env.scans.any_after({env.episode, env.tick}); }

  std::uint64_t rollouts_sent() const {
    std::uint64_t n = 0;
    for (const auto& env : envs) n += env.rollout.rollouts_finished();
    return n;
  }

  // Samples are taken into these, kept across drains so that their sequences keep their capacity
  // (a fresh local would allocate for each sample of a type with a sequence).
  gen::LaserScanBatch rx_scan;
  gen::TrajectoryBatch rx_trajectory;
  // A received trajectory with its memory of what was seen, as the message the communication
  // module carries (ExplorationModule::message()).
  std::vector<float> rx_message;
  gen::EpisodeSummary rx_summary;
  gen::PolicyUpdate rx_policy;

  // A reader's samples, on its receive thread: taken, and the ticks they complete served at once.
  void on_data(Source source, int from, fdds::DataReader* reader);
  /// Writes this robot's figures of each incoming link (after an episode summary).
  void publish_link_stats(std::uint32_t episode);

  // Waits until this agent's trajectory reader and writer are matched with every other agent.
  void wait_for_team(const std::atomic<bool>& stop);

  // A rollout whose answer (the next policy version) is late is sent again: the trainer may have
  // missed it (a restarted trainer whose reader was not matched yet). The trainer takes a repeat
  // of a round's rollout in place of the first and counts a repeat of an old round as stale.
  void resend_if_unanswered();

  // Says once what the agent waits for when it has not decided for a while (a stalled run).
  void report_if_stuck();

  // Takes every sample waiting in `reader` (of kind `source`; of robot `from`'s trajectories).
  // Called by that reader's listener only: taking from another reader while holding `mutex` could
  // deadlock with that reader's receive thread, which holds the reader's lock while it calls us.
  void take_from(Source source, int from, fdds::DataReader* reader);

  void take_scans(fdds::DataReader* reader);

  void take_trajectories(int j, fdds::DataReader* reader);

  void take_summaries(fdds::DataReader* reader);

  void take_map_updates(int j, fdds::DataReader* reader);

  // The frontier baseline, at the start of an episode (the scan's grid) and at each tick: the
  // robot's message sent (begin_frontier_tick), the others' taken as the loss model lets them
  // through (deliver_map), the move (frontier_move).
  void begin_frontier_episode(Env& env);
  void begin_frontier_tick(Env& env, std::span<const float, kNumBeams> ranges, const Pose& pose);
  void deliver_map(Env& env, int j);
  bool map_arrived(const Env& env, int j) const;
  int frontier_move(Env& env);

  // Training: offers a scan batch's step feedback to the rollouts of its environments.
  void take_feedback(const gen::LaserScanBatch& batch);

  void take_policies(fdds::DataReader* reader);

  // A restarted simulator numbers its episodes from 0 again: the env forgets the old simulator's
  // ticks, and (in training) the transitions whose feedback will not come.
  void new_simulator(Env& env, int env_id, std::uint64_t session);

  // A restarted trainer waits for rollouts of the version it published: what was collected for the
  // old one is dropped, and the agent acts with the new weights at once.
  void resync_with_trainer();

  // An env's scan for (episode, tick) that is older than the tick served last, or further ahead
  // than an episode can be, is refused.
  SampleFault check_served(const Env& env, std::uint32_t episode, std::uint64_t tick) const;

  // Begins and finishes every tick the samples in allow, then writes what they send; true when any moved.
  bool advance();

  // Writes the trajectory and action batches filled since the last flush.
  void flush();

  // Starts serving the newest tick whose scan (with its pose) is in.
  bool begin_tick(Env& env);

  // Finishes a tick when every expected trajectory is in (or time is up): state, policy, action.
  bool finish_tick(Env& env, int env_id);

  // Runs the policy on `state` and publishes the action; in training, records the transition.
  bool act(Env& env, int env_id, std::span<const float> state);

  // Sends the env's rollout (the state now is the one after its last transition).
  void send_rollout(Env& env, int env_id, std::span<const float> next_state);

  // Forgets the last recorded transition, whose feedback will not come.
  void drop_pending_transition(Env& env);
  void undo_dropped(Env& env, std::size_t dropped);

  // Drops the transitions the env collected (counted), and the wait for the last one's feedback.
  void drop_collected(Env& env);
};

}  // namespace mapless::dds
