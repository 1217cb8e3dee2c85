#include "mapless/dds/agent_app.hpp"
#include "mapless/dds/sample_inbox.hpp"

#include <array>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "mapless/agent/comm_module.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/agent/policy_file.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace mapless::dds {
namespace {

using Clock = std::chrono::steady_clock;
namespace gen = mapless::msg;
constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

// Empties a rollout's transitions (its capacity stays).
void clear_transitions(gen::Rollout& ro) {
  ro.states().clear();
  ro.actions().clear();
  ro.masks().clear();
  ro.logprobs().clear();
  ro.rewards().clear();
  ro.dones().clear();
}

template <class T, size_t Slots = 4>
using Recent = RecentSamples<T, Slots>;

// Another robot's trajectories by tick: 64 ticks kept (a delay model may want old ones; older
// than that is far behind), in fixed slots, so that receiving allocates nothing.
using Inbox = Recent<gen::Trajectory, 64>;

}  // namespace

// The transport loss of the experiment for this agent, or none.
std::optional<TransportLoss> transport_loss_of(const ExperimentFile& e, const AgentOptions& o) {
  if (e.config.comm().transport_loss() <= 0.0) return std::nullopt;
  if (o.profile.name == "mapless_shm") throw BuildError("comm.transport_loss needs a UDP profile, not shared memory");
  return TransportLoss{e.config.comm().transport_loss(),
                       hash_seed(e.config.seed(), 0x7472616e73ULL, static_cast<std::uint64_t>(o.robot_id))};
}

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
    Recent<gen::LaserScan> scans;
    gen::LaserScan scan;  // of the tick being served
    // The tick being served: its observations were taken and the trajectory published, and the
    // others' trajectories are awaited until `exchange_deadline`.
    bool awaiting = false;
    std::uint32_t episode = 0;
    std::uint64_t tick = 0;
    bool served_any = false;
    std::uint32_t served_episode = 0;
    std::uint64_t served_tick = 0;
    Clock::time_point exchange_deadline;
    std::vector<bool> will_arrive;  // per other robot, decided once per tick
    std::vector<bool> silent;       // per other robot: missed the last exchange, not waited for
    // Trajectories received from the others, by (episode, tick), per robot.
    std::vector<Inbox> inbox;  // per sender
    // Training: the transitions of the current rollout, and whether the last one still waits for
    // its feedback (reward and done arrive with the next tick).
    gen::Rollout rollout;
    bool awaiting_feedback = false;
    std::uint32_t feedback_episode = 0;
    std::uint64_t feedback_tick = 0;
    std::uint64_t rollouts_sent = 0;
    // Training: the policy version this env waits for before it acts again (one past the version
    // of the rollout it sent). Per env: envs whose transitions were dropped fill their rollouts
    // later, and must go on acting until they do.
    long wait_version = -1;
    // The last rollout sent, kept until the trainer's next version shows it arrived.
    gen::Rollout sent;
    bool has_sent = false;
    bool state_ready = false;
    // Reception times (system clock, ns) of the newest scan taken, and of the newest input
    // of the tick being served: the start of its decision latency.
    std::int64_t last_input_ns = 0;
    std::int64_t inputs_ns = 0;
    std::vector<float> state_cache;
    // Training: the latest step feedback received (see take_feedback()).
    gen::StepFeedback fb_last;
    bool fb_buffered = false;
  };

  ExperimentFile experiment;
  AgentOptions options;
  std::optional<TransportLoss> transport_loss;
  // Samples are handled where they arrive, on Fast DDS's receive threads (one thread hand-off per
  // hop instead of two), under `mutex`; the run() thread only keeps the deadlines. Declared ahead
  // of the participant: its readers may call the listener until they are deleted.
  enum class Source { kScan, kTrajectory, kSummary, kFeedback, kPolicy };
  struct Listener : fdds::DataReaderListener {
    Listener(Impl* i, Source s, int f) : impl(i), source(s), from(f) {}
    Impl* impl;
    Source source;
    int from;  // the sender, for trajectories
    void on_data_available(fdds::DataReader* reader) override { impl->on_data(source, from, reader); }
  };
  std::mutex mutex;
  std::condition_variable woken;  // run() waits on it: finished, or a deadline moved
  bool running = false;  // decisions are taken (set by run() once the action writer is matched)
  bool closing = false;  // samples are left alone (run() returned, or the app is being deleted)
  std::deque<Listener> listeners;  // addresses stay put as listeners are added
  Participant participant;
  std::vector<fdds::DataReader*> trajectory_readers;  // per other robot (nullptr for this one)
  fdds::DataWriter* trajectory_writer;
  fdds::DataWriter* action_writer = nullptr;
  fdds::DataWriter* rollout_writer = nullptr;
  // Training: the version of the actor in use (-1 before the trainer's first), and the version the
  // agent waits for after sending a rollout.
  long policy_version = -1;
  std::uint64_t policy_session = 0;
  bool policy_session_known = false;
  Clock::time_point last_send;
  static constexpr int kResendAfterMs = 2000;
  std::uint64_t decisions_seen = 0;
  Clock::time_point last_progress = Clock::now();
  bool stuck_reported = false;
  std::uint64_t rollouts_resent = 0;
  int rollout_steps = 0;
  int robots;
  std::vector<Env> envs;
  Mlp<float> actor;
  Mlp<float>::Workspace ws;
  std::vector<float> logits = std::vector<float>(kNumActions);
  // Per sender: the trajectory sequence numbers seen over DDS (first, last, how many arrived).
  struct LinkSeen {
    bool any = false;
    std::uint64_t first = 0, last = 0, arrived = 0;
  };
  std::vector<LinkSeen> seen;
  Rng rng;
  AgentStats stats;
  SampleLimits limits;
  SampleRejects rejects;
  bool finished = false;
  gen::Trajectory traj_msg;
  gen::Action action_msg;

  Impl(const ExperimentFile& e, AgentOptions o)
      : experiment(e),
        options(std::move(o)),
        transport_loss(transport_loss_of(e, options)),
        participant(options.domain_id, options.profile, "mapless-agent-" + std::to_string(options.robot_id),
                    transport_loss ? &*transport_loss : nullptr),
        robots(e.config.world().num_robots()),
        rejects("mapless-agent " + std::to_string(options.robot_id)) {
    const int k = options.robot_id;
    if (k < 0 || k >= robots) {
      throw BuildError("--robot-id " + std::to_string(k) + " is outside [0, " + std::to_string(robots) +
                       ") for world.num_robots = " + std::to_string(robots));
    }
    if (e.config.exploration().trajectory_points() * 2 > gen::kMaxTrajectoryValues) {
      throw BuildError("exploration.trajectory_points = " + std::to_string(e.config.exploration().trajectory_points()) +
                       ": the DDS trajectory message holds at most " + std::to_string(gen::kMaxTrajectoryValues / 2) +
                       " points");
    }
    const auto rc = robot_config(e.config, k);
    seen.resize(static_cast<size_t>(robots));
    for (int i = 0; i < options.envs; ++i) {
      envs.emplace_back(ExplorationModule(e.config.exploration(), robots, k, rc.listen()),
                        CommModule(e.config.comm(), e.config.seed(), robots, k));
      envs.back().will_arrive.assign(static_cast<size_t>(robots), false);
      envs.back().silent.assign(static_cast<size_t>(robots), false);
      envs.back().inbox.resize(static_cast<size_t>(robots));
    }
    std::string path = options.policy;
    if (path.empty() && options.train) {
      // Training: the trainer's weights arrive as policy updates; start from a network of the right shape.
      std::vector<int> sizes{envs[0].module.state_size()};
      config::PpoConfig ppo = e.config.ppo();
      for (int h : ppo.network().hidden_size()
                       ? std::vector<int>(ppo.network().hidden().begin(), ppo.network().hidden().end())
                       : std::vector<int>{64, 64}) {
        sizes.push_back(h);
      }
      sizes.push_back(kNumActions);
      actor = Mlp<float>(sizes);
    } else if (path.empty()) {
      if (rc.policy().empty()) {
        throw BuildError("robot " + std::to_string(k) + " has no policy: set robot[" + std::to_string(k) +
                         "].policy in the experiment or pass --policy CHECKPOINT");
      }
      path = resolve_experiment_path(e, rc.policy());
    }
    if (!path.empty()) actor = value_or_throw(load_actor(path, envs[0].module.state_size()));
    rng.reseed(hash_seed(options.seed, 0x706f6c69ULL, static_cast<std::uint64_t>(k)));
    limits.robots = robots;
    limits.envs = options.envs;
    limits.trajectory_values = 2 * e.config.exploration().trajectory_points();
    limits.max_tick = static_cast<std::uint64_t>(e.config.world().max_episode_steps());
    if (options.train) {
      rollout_steps = e.config.ppo().rollout_steps();
      for (auto& env : envs) env.wait_version = 0;  // the trainer's initial weights
    }
    // Everything a listener touches is set from here on: the readers deliver to their listeners
    // (on_data) from their creation. The participant owns them.
    participant.reader(participant.topic<gen::LaserScanPubSubType>(topic_name(TopicKind::kScan, k)),
                       reader_qos(TopicKind::kScan), listen(Source::kScan));
    trajectory_readers.assign(static_cast<size_t>(robots), nullptr);
    for (int j = 0; j < robots; ++j) {
      if (j == k) continue;
      trajectory_readers[static_cast<size_t>(j)] =
          participant.reader(participant.topic<gen::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory, j)),
                             reader_qos(TopicKind::kTrajectory), listen(Source::kTrajectory, j));
    }
    participant.reader(participant.topic<gen::EpisodeSummaryPubSubType>(topic_name(TopicKind::kSummary)),
                       reader_qos(TopicKind::kSummary), listen(Source::kSummary));
    trajectory_writer =
        participant.writer(participant.topic<gen::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory, k)),
                           writer_qos(TopicKind::kTrajectory));
    participant.drop_data_of(trajectory_writer);  // a no-op without transport loss
    if (options.train) {
      participant.reader(participant.topic<gen::StepFeedbackPubSubType>(topic_name(TopicKind::kFeedback, k)),
                         reader_qos(TopicKind::kFeedback), listen(Source::kFeedback));
      participant.reader(participant.topic<gen::PolicyUpdatePubSubType>(topic_name(TopicKind::kPolicy)),
                         reader_qos(TopicKind::kPolicy), listen(Source::kPolicy));
      rollout_writer = participant.writer(participant.topic<gen::RolloutPubSubType>(topic_name(TopicKind::kRollout, k)),
                                          writer_qos(TopicKind::kRollout));
    }
    // The action writer comes last, in run(): the simulator starts ticking once every agent's
    // action writer is matched, and by then every agent must hear every other (see run()).
  }

  ~Impl() {
    std::lock_guard<std::mutex> lock(mutex);
    closing = true;  // the members below the participant go first; its readers must leave them be
  }

  // A new listener for a reader of `source` (from robot `from`), owned here.
  Listener* listen(Source source, int from = -1) { return &listeners.emplace_back(this, source, from); }

  // A reader's samples, on its receive thread: taken, and the ticks they complete served at once.
  void on_data(Source source, int from, fdds::DataReader* reader) {
    std::lock_guard<std::mutex> lock(mutex);
    if (closing) return;
    take_from(source, from, reader);
    stats.rejected_samples = rejects.total();
    if (running) advance();
    if (finished) woken.notify_all();
  }

  // Begins and finishes every tick the samples in allow; true when any moved.
  bool advance() {
    bool any = false;
    for (bool progressed = true; progressed;) {
      progressed = false;
      for (int e = 0; e < static_cast<int>(envs.size()); ++e) {
        progressed = begin_tick(envs[static_cast<size_t>(e)]) || progressed;
        progressed = finish_tick(envs[static_cast<size_t>(e)], e) || progressed;
      }
      any = any || progressed;
    }
    return any;
  }

  // Waits until this agent's trajectory reader and writer are matched with every other agent.
  void wait_for_team(const std::atomic<bool>& stop) {
    const auto until = Clock::now() + std::chrono::milliseconds(options.startup_timeout_ms);
    while (!stop.load() && Clock::now() < until) {
      bool all = true;
      for (auto* reader : trajectory_readers) {
        if (reader == nullptr) continue;
        fdds::SubscriptionMatchedStatus heard;
        reader->get_subscription_matched_status(heard);
        all = all && heard.current_count >= 1;
      }
      fdds::PublicationMatchedStatus heard_by;
      trajectory_writer->get_publication_matched_status(heard_by);
      if (all && heard_by.current_count >= robots - 1) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::fprintf(stderr, "mapless-agent %d: not every other agent was discovered within %d ms; starting anyway\n",
                 options.robot_id, options.startup_timeout_ms);
  }


  // An env's scan for (episode, tick) that is older than the tick served last, or further ahead
  // than an episode can be, is refused.
  SampleFault check_served(const Env& env, std::uint32_t episode, std::uint64_t tick) const {
    if (!env.served_any) return SampleFault::kNone;
    const auto f = check_time(episode, tick, env.served_episode, env.served_tick, limits);
    // A repeat of the tick served last is harmless (begin_tick() skips it); only older ones are stale.
    if (f == SampleFault::kStale && episode == env.served_episode && tick == env.served_tick) return SampleFault::kNone;
    return f;
  }

  // Samples are taken into these, kept across drains so that their sequences keep their capacity
  // (a fresh local would allocate for each sample of a type with a sequence).
  gen::LaserScan rx_scan;
  gen::Trajectory rx_trajectory;
  gen::EpisodeSummary rx_summary;
  gen::StepFeedback rx_feedback;
  gen::PolicyUpdate rx_policy;

  // Takes every sample waiting in `reader` (of kind `source`; of robot `from`'s trajectories).
  // Called by that reader's listener only: taking from another reader while holding `mutex` could
  // deadlock with that reader's receive thread, which holds the reader's lock while it calls us.
  void take_from(Source source, int from, fdds::DataReader* reader) {
    switch (source) {
      case Source::kScan: return take_scans(reader);
      case Source::kTrajectory: return take_trajectories(from, reader);
      case Source::kSummary: return take_summaries(reader);
      case Source::kFeedback: return take_feedback_samples(reader);
      case Source::kPolicy: return take_policies(reader);
    }
  }

  void take_scans(fdds::DataReader* reader) {
    fdds::SampleInfo info;
    gen::LaserScan& scan = rx_scan;
    while (reader->take_next_sample(&scan, &info) == kOk) {
      if (!info.valid_data) continue;
      if (!rejects.ok(SampleTopic::kScan, check(scan, limits))) continue;
      if (!rejects.on_own_topic(SampleTopic::kScan, scan.robot_id(), options.robot_id)) continue;
      Env& env = envs[scan.env_id()];
      if (env.sim_known && scan.session() != env.sim_session) {
        // Another simulator: followed from its first scan seen, unless it is one left before (the
        // old simulator's last samples in flight must not switch the env back).
        if (env.retired(scan.session())) {
          rejects.ok(SampleTopic::kScan, SampleFault::kSession);
          continue;
        }
        env.retire(env.sim_session);
        new_simulator(env, scan.env_id(), scan.session());
      }
      env.sim_known = true;
      env.sim_session = scan.session();
      if (!rejects.ok(SampleTopic::kScan, check_served(env, scan.episode(), scan.tick()))) continue;
      env.scans.put(scan);
      env.last_input_ns = std::max(env.last_input_ns, info.reception_timestamp.to_ns());
    }
  }

  void take_trajectories(int j, fdds::DataReader* reader) {
    fdds::SampleInfo info;
    gen::Trajectory& t = rx_trajectory;
    while (reader->take_next_sample(&t, &info) == kOk) {
      if (!info.valid_data) continue;
      if (!rejects.ok(SampleTopic::kTrajectory, check(t, limits))) continue;
      if (!rejects.on_own_topic(SampleTopic::kTrajectory, t.robot_id(), j)) continue;
      Env& env = envs[t.env_id()];
      // Late trajectories are normal (and the delay model wants them); only the far future is not.
      if (env.served_any &&
          check_time(t.episode(), t.tick(), env.served_episode, env.served_tick, limits) == SampleFault::kFuture) {
        rejects.ok(SampleTopic::kTrajectory, SampleFault::kFuture);
        continue;
      }
      auto& link = seen[t.robot_id()];
      if (!link.any) link.first = t.seq();
      link.any = true;
      link.first = std::min(link.first, t.seq());
      link.last = std::max(link.last, t.seq());
      ++link.arrived;
      env.silent[t.robot_id()] = false;  // it speaks again
      if (env.awaiting && t.episode() == env.episode && t.tick() == env.tick)
        env.inputs_ns = std::max(env.inputs_ns, info.reception_timestamp.to_ns());
      env.inbox[t.robot_id()].put(t);
    }
  }

  void take_summaries(fdds::DataReader* reader) {
    fdds::SampleInfo info;
    gen::EpisodeSummary& summary = rx_summary;
    while (reader->take_next_sample(&summary, &info) == kOk) {
      if (info.valid_data && summary.last()) finished = true;
    }
  }

  void take_feedback_samples(fdds::DataReader* reader) {
    fdds::SampleInfo info;
    gen::StepFeedback& fb = rx_feedback;
    while (reader->take_next_sample(&fb, &info) == kOk) {
      if (!info.valid_data) continue;
      if (!rejects.ok(SampleTopic::kFeedback, check(fb, limits))) continue;
      if (!rejects.on_own_topic(SampleTopic::kFeedback, fb.robot_id(), options.robot_id)) continue;
      Env& env = envs[fb.env_id()];
      // Kept even when no transition waits for it yet: an action taken late (after a wait for the
      // policy) is recorded after the simulator already sent that step's feedback.
      env.fb_last = fb;
      env.fb_buffered = true;
      take_feedback(env);
    }
  }

  void take_policies(fdds::DataReader* reader) {
    fdds::SampleInfo info;
    gen::PolicyUpdate& update = rx_policy;
    while (reader->take_next_sample(&update, &info) == kOk) {
      if (!info.valid_data) continue;
      if (!rejects.ok(SampleTopic::kPolicy, check(update, limits, {}))) continue;
      if (update.robot_id() != options.robot_id) continue;
      if (!rejects.ok(SampleTopic::kPolicy, check(update, limits, actor.sizes()),
                      "expected the shape of robot " + std::to_string(options.robot_id) + "'s actor")) {
        continue;
      }
      // A new trainer session (a restarted trainer, resumed from its checkpoint) sets the version
      // afresh; within one session versions only grow.
      const bool new_session = policy_session_known && update.session() != policy_session;
      // The trainer sends its current version again while it waits (see kRepublishMs).
      if (!new_session && static_cast<long>(update.version()) == policy_version) continue;
      if (!new_session && static_cast<long>(update.version()) < policy_version) {
        rejects.ok(SampleTopic::kPolicy, SampleFault::kStale,
                   "version " + std::to_string(update.version()) + " after " + std::to_string(policy_version));
        continue;
      }
      std::copy(update.params().begin(), update.params().end(), actor.params().data());
      policy_version = static_cast<long>(update.version());
      policy_session = update.session();
      policy_session_known = true;
      if (new_session) resync_with_trainer();
    }
  }

  // Completes the env's last transition with the feedback kept for it, if it is there.
  void take_feedback(Env& env) {
    if (!env.awaiting_feedback || !env.fb_buffered) return;
    const auto& fb = env.fb_last;
    if (fb.episode() != env.feedback_episode || fb.tick() != env.feedback_tick + 1) return;
    env.rollout.rewards().push_back(fb.reward());
    // 2 marks a cut by the step limit or the path budget: the trainer bootstraps it.
    env.rollout.dones().push_back(fb.truncated() ? 2 : fb.done() ? 1 : 0);
    env.awaiting_feedback = false;
    env.fb_buffered = false;
  }

  // True when a scan of a later tick than the open one is in: the simulator has moved on.
  bool moved_on(const Env& env) const {
    const TickKey open{env.episode, env.tick};
    for (size_t i = 0; i < env.scans.kSlots; ++i) {
      if (env.scans.used[i] && env.scans.keys[i] > open) return true;
    }
    return false;
  }

  // Drops the transitions the env collected (counted), and the wait for the last one's feedback.
  void drop_collected(Env& env) {
    stats.transitions_dropped += env.rollout.actions().size();
    clear_transitions(env.rollout);
    env.awaiting_feedback = false;
  }

  // A restarted simulator numbers its episodes from 0 again: the env forgets the old simulator's
  // ticks, and (in training) the transitions whose feedback will not come.
  void new_simulator(Env& env, int env_id, std::uint64_t session) {
    env.served_any = false;
    env.awaiting = false;
    env.state_ready = false;
    for (size_t i = 0; i < env.scans.kSlots; ++i) {
      env.scans.used[i] = env.scans.used[i] && env.scans.samples[i].session() == session;
    }
    for (auto& box : env.inbox) box.clear();
    std::fill(env.silent.begin(), env.silent.end(), false);
    if (options.train) drop_collected(env);
    finished = false;
    std::fprintf(stderr, "mapless-agent %d: env %d: a new simulator session; following it\n", options.robot_id, env_id);
  }

  // A restarted trainer waits for rollouts of the version it published: what was collected for the
  // old one is dropped, and the agent acts with the new weights at once.
  void resync_with_trainer() {
    for (auto& env : envs) {
      drop_collected(env);
      env.has_sent = false;
      env.wait_version = policy_version;
    }
    std::fprintf(stderr, "mapless-agent %d: a new trainer session: now at policy version %ld\n", options.robot_id,
                 policy_version);
  }

  // A rollout whose answer (the next policy version) is late is sent again: the trainer may have
  // missed it (a restarted trainer whose reader was not matched yet). The trainer takes a repeat
  // of a round's rollout in place of the first and counts a repeat of an old round as stale.
  void resend_if_unanswered() {
    if (!options.train || Clock::now() - last_send < std::chrono::milliseconds(kResendAfterMs)) return;
    int again = 0;
    for (auto& env : envs) {
      if (policy_version >= env.wait_version || !env.has_sent ||
          static_cast<long>(env.sent.policy_version()) != policy_version)
        continue;
      rollout_writer->write(&env.sent);
      ++rollouts_resent;
      ++again;
    }
    if (again > 0 && rollouts_resent == static_cast<std::uint64_t>(again)) {
      std::fprintf(stderr, "mapless-agent %d: no policy version %ld after %d ms: sending the rollouts again (%d)\n",
                   options.robot_id, policy_version + 1, kResendAfterMs, again);
    }
    last_send = Clock::now();
  }

  // Says once what the agent waits for when it has not decided for a while (a stalled run).
  void report_if_stuck() {
    const auto now = Clock::now();
    if (stats.decisions != decisions_seen) {
      decisions_seen = stats.decisions;
      last_progress = now;
      stuck_reported = false;
      return;
    }
    if (stuck_reported || now - last_progress < std::chrono::seconds(10)) return;
    stuck_reported = true;
    std::string envs_text;
    for (size_t e = 0; e < envs.size(); ++e) {
      const auto& env = envs[e];
      envs_text += " env " + std::to_string(e) + ": tick " + std::to_string(env.episode) + "/" +
                   std::to_string(env.tick) + (env.awaiting ? " open" : " closed") +
                   (env.awaiting_feedback ? ", awaiting feedback" : "") +
                   (env.state_ready ? ", awaiting policy " + std::to_string(env.wait_version) : "") + ", " +
                   std::to_string(env.rollout.actions().size()) + " transitions;";
    }
    std::fprintf(stderr, "mapless-agent %d: no decision for 10 s (policy version %ld);%s\n", options.robot_id,
                 policy_version, envs_text.c_str());
  }

  std::uint64_t rollouts_sent() const {
    std::uint64_t n = 0;
    for (const auto& env : envs) n += env.rollouts_sent;
    return n;
  }

  // Forgets the last recorded transition, whose feedback will not come.
  void drop_pending_transition(Env& env) {
    auto& ro = env.rollout;
    if (ro.actions().empty()) return;
    ro.states().resize(ro.states().size() - static_cast<size_t>(env.module.state_size()));
    ro.actions().pop_back();
    ro.masks().pop_back();
    ro.logprobs().pop_back();
    env.awaiting_feedback = false;
    ++stats.transitions_dropped;
  }

  // Sends the env's rollout (the state now is the one after its last transition).
  void send_rollout(Env& env, int env_id, std::span<const float> next_state) {
    auto& ro = env.rollout;
    ro.env_id(static_cast<std::uint16_t>(env_id));
    ro.robot_id(static_cast<std::uint16_t>(options.robot_id));
    ro.seq(env.rollouts_sent++);
    ro.policy_version(static_cast<std::uint32_t>(std::max(0L, policy_version)));
    ro.state_size(static_cast<std::uint16_t>(next_state.size()));
    ro.steps(static_cast<std::uint32_t>(ro.actions().size()));
    ro.next_state().assign(next_state.begin(), next_state.end());
    rollout_writer->write(&ro);
    env.sent = ro;
    env.has_sent = true;
    last_send = Clock::now();
    clear_transitions(ro);
    env.wait_version = policy_version + 1;
  }

  // Starts serving the newest tick whose scan (with its pose) is in.
  bool begin_tick(Env& env) {
    if (env.awaiting) return false;
    const TickKey served{env.served_episode, env.served_tick};
    size_t newest = env.scans.kSlots;
    for (size_t i = 0; i < env.scans.kSlots; ++i) {
      if (!env.scans.used[i]) continue;
      const TickKey k = env.scans.keys[i];
      if (env.served_any && k <= served) continue;
      if (newest == env.scans.kSlots || k > env.scans.keys[newest]) newest = i;
    }
    if (newest == env.scans.kSlots) return false;
    const TickKey at = env.scans.keys[newest];
    env.scan = env.scans.samples[newest];
    env.scans.forget_up_to(at);
    env.episode = env.scan.episode();
    env.tick = env.scan.tick();
    env.inputs_ns = env.last_input_ns;
    const Pose pose{env.scan.x_m(), env.scan.y_m(), env.scan.theta_rad()};
    std::span<const float, kNumBeams> ranges(env.scan.ranges_m().data(), kNumBeams);
    // Tick 0 starts an episode; an agent that joins (or rejoins) mid-episode starts its trajectory
    // where it finds itself.
    const bool joining = env.tick > 0 && (!env.served_any || env.served_episode != env.episode);
    if (env.tick == 0 || joining) {
      env.module.reset(ranges, pose, hash_seed(env.scan.episode_seed(), static_cast<std::uint64_t>(options.robot_id)));
      env.comm.reset(env.episode);
      for (auto& box : env.inbox) box.forget_before_episode(env.episode);
    } else {
      env.module.step(ranges, pose);
    }
    const auto values = env.module.trajectory().values();
    traj_msg.env_id(env.scan.env_id());
    traj_msg.robot_id(static_cast<std::uint16_t>(options.robot_id));
    traj_msg.episode(env.episode);
    traj_msg.tick(env.tick);
    traj_msg.seq(traj_msg.seq() + 1);
    traj_msg.num_values(static_cast<std::uint16_t>(values.size()));
    std::copy(values.begin(), values.end(), traj_msg.values_m().begin());
    trajectory_writer->write(&traj_msg);
    env.awaiting = true;
    env.exchange_deadline = Clock::now() + std::chrono::milliseconds(options.exchange_timeout_ms);
    const bool by_range = experiment.config.comm().max_range_m() > 0.0;
    for (int j = 0; j < robots; ++j) {
      if (j == options.robot_id || robots == 1) continue;
      // Without a range limit the decision needs no message: wait only for what will arrive.
      env.will_arrive[static_cast<size_t>(j)] = by_range ? true : env.comm.decide(j, env.tick, 0.0, in_sight(env, j));
    }
    return true;
  }

  // Whether robot j is in line of sight at the tick being served (the simulator's bits in the scan).
  static bool in_sight(const Env& env, int j) { return ((env.scan.in_sight() >> j) & 1u) != 0; }

  // Finishes a tick when every expected trajectory is in (or time is up): state, policy, action.
  bool finish_tick(Env& env, int env_id) {
    if (!env.awaiting) return false;
    // Training: a state computed while the trainer was making a new policy acts once it is in.
    if (env.state_ready) {
      if (policy_version < env.wait_version) return false;
      env.state_ready = false;
      if (moved_on(env)) {
        // Too late: the simulator applied "stay" for this tick. Acting now would record a move
        // that never happened; the next tick is served instead.
        env.awaiting = false;
        ++stats.ticks_skipped;
        return true;
      }
      return act(env, env_id, env.state_cache);
    }
    // Training: the last transition's feedback comes before the next decision. It is on its way
    // if this is the tick right after it (or the first of the next episode); otherwise the
    // simulator moved on without that action (a missed deadline) and the transition is dropped.
    if (options.train && env.awaiting_feedback) {
      const bool next = (env.episode == env.feedback_episode && env.tick == env.feedback_tick + 1) ||
                        (env.episode == env.feedback_episode + 1 && env.tick == 0);
      if (next) return false;
      drop_pending_transition(env);
    }
    const auto key = std::make_pair(env.episode, env.tick);
    bool complete = true;
    for (int j = 0; j < robots && complete; ++j) {
      if (j == options.robot_id || !env.will_arrive[static_cast<size_t>(j)] || env.silent[static_cast<size_t>(j)])
        continue;
      complete = env.inbox[static_cast<size_t>(j)].at(key) != nullptr;
    }
    if (!complete && Clock::now() < env.exchange_deadline) return false;
    const bool by_range = experiment.config.comm().max_range_m() > 0.0;
    for (int j = 0; j < robots; ++j) {
      if (j == options.robot_id) continue;
      const gen::Trajectory* it = env.inbox[static_cast<size_t>(j)].at(key);
      bool deliver = env.will_arrive[static_cast<size_t>(j)];
      if (by_range) {
        double dist = 0.0;
        if (it != nullptr && it->num_values() >= 2)
          dist = std::hypot(it->values_m()[0] - env.scan.x_m(), it->values_m()[1] - env.scan.y_m());
        deliver = env.comm.decide(j, env.tick, dist, in_sight(env, j));
      }
      if (!deliver) continue;
      if (it == nullptr) {
        // Let through by the loss model but not there in time: the sender is down or late. It is
        // not waited for again until it is heard from.
        ++stats.trajectories_missing;
        env.silent[static_cast<size_t>(j)] = true;
        continue;
      }
      env.comm.accept(j, env.tick, std::span<const float>(it->values_m().data(), it->num_values()));
    }
    env.comm.release(env.tick, env.module);
    const auto state = env.module.state();
    if (options.train && static_cast<int>(env.rollout.actions().size()) == rollout_steps)
      send_rollout(env, env_id, state);
    if (options.train && policy_version < env.wait_version) {
      env.state_cache.assign(state.begin(), state.end());
      env.state_ready = true;  // still awaiting: act once the policy is in
      return true;
    }
    if (options.train && moved_on(env)) {
      env.awaiting = false;  // the exchange outlasted the simulator's deadline: see above
      ++stats.ticks_skipped;
      return true;
    }
    return act(env, env_id, state);
  }

  // Runs the policy on `state` and publishes the action; in training, records the transition.
  bool act(Env& env, int env_id, std::span<const float> state) {
    actor.forward_one(state, logits, ws);
    const std::uint8_t mask = env.module.action_mask();
    mask_logits<float>(logits, mask);
    const int a = options.greedy ? argmax<float>(logits) : sample_categorical<float>(logits, rng);
    if (options.train) {
      float m = logits[0];
      for (float v : logits) m = std::max(m, v);
      double z = 0;
      for (float v : logits) z += std::exp(static_cast<double>(v - m));
      env.rollout.states().insert(env.rollout.states().end(), state.begin(), state.end());
      env.rollout.actions().push_back(static_cast<std::uint8_t>(a));
      env.rollout.masks().push_back(mask);
      env.rollout.logprobs().push_back(static_cast<float>(logits[static_cast<size_t>(a)] - m - std::log(z)));
      env.awaiting_feedback = true;
      env.feedback_episode = env.episode;
      env.feedback_tick = env.tick;
      take_feedback(env);  // already in when the simulator moved on before its scan came
    }
    action_msg.env_id(static_cast<std::uint16_t>(env_id));
    action_msg.robot_id(static_cast<std::uint16_t>(options.robot_id));
    action_msg.episode(env.episode);
    action_msg.tick(env.tick);
    action_msg.action(static_cast<std::uint8_t>(a));
    action_writer->write(&action_msg);
    eprosima::fastrtps::rtps::Time_t now;
    eprosima::fastrtps::rtps::Time_t::now(now);
    stats.decision_latency_us.add(static_cast<double>(now.to_ns() - env.inputs_ns) * 1e-3);
    ++stats.decisions;
    if (options.after_decision) options.after_decision(stats.decisions);
    env.awaiting = false;
    env.served_any = true;
    env.served_episode = env.episode;
    env.served_tick = env.tick;
    return true;
  }
};

AgentApp::AgentApp(const ExperimentFile& experiment, AgentOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(options))) {}

AgentApp::~AgentApp() = default;

const AgentStats& AgentApp::stats() const { return impl_->stats; }

Status AgentApp::run(const std::atomic<bool>& stop) {
  Impl& a = *impl_;
  if (a.robots > 1) a.wait_for_team(stop);
  try {
    a.action_writer = a.participant.writer(
        a.participant.topic<gen::ActionPubSubType>(topic_name(TopicKind::kAction, a.options.robot_id)),
        writer_qos(TopicKind::kAction));
  } catch (const BuildError& e) {
    return Status::internal(e.what());
  }
  // An action written before this writer has matched the simulator's reader is lost (volatile):
  // wait for the match before the first decision.
  const auto until = Clock::now() + std::chrono::milliseconds(a.options.startup_timeout_ms);
  for (fdds::PublicationMatchedStatus m; !stop.load() && Clock::now() < until;) {
    a.action_writer->get_publication_matched_status(m);
    if (m.current_count >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  {
    // From here the listeners decide; this thread keeps the deadlines of the exchange (a robot's
    // trajectory that never comes) and the training round's resends, and notices a stop.
    std::unique_lock<std::mutex> lock(a.mutex);
    a.running = true;
    a.advance();  // what came in before
    while (!stop.load() && !a.finished) {
      auto wake = Clock::now() + std::chrono::milliseconds(20);
      for (const auto& env : a.envs) {
        if (env.awaiting && !env.state_ready) wake = std::min(wake, env.exchange_deadline);
      }
      a.woken.wait_until(lock, wake);
      a.advance();
      a.resend_if_unanswered();
      a.report_if_stuck();
    }
    a.running = false;
    a.closing = true;  // the counts below stay as they are
  }
  if (a.options.progress) {
    // Loss per incoming link: over DDS from the sender's sequence numbers, and after the
    // communication module's loss model from its decisions.
    for (int j = 0; j < a.robots; ++j) {
      if (j == a.options.robot_id) continue;
      const auto& l = a.seen[static_cast<size_t>(j)];
      const std::uint64_t sent = l.any ? l.last - l.first + 1 : 0;
      std::uint64_t decided = 0, delivered = 0;
      for (const auto& env : a.envs) {
        decided += env.comm.loss().decided(j, a.options.robot_id);
        delivered += env.comm.loss().delivered_count(j, a.options.robot_id);
      }
      std::fprintf(
          stderr,
          "mapless-agent %d: link %d->%d: %llu sent, %llu arrived over DDS (%.2f %% lost), loss model let %llu of %llu "
          "through (%.2f %% lost)\n",
          a.options.robot_id, j, a.options.robot_id, static_cast<unsigned long long>(sent),
          static_cast<unsigned long long>(l.arrived),
          sent ? 100.0 * (1.0 - static_cast<double>(l.arrived) / static_cast<double>(sent)) : 0.0,
          static_cast<unsigned long long>(delivered), static_cast<unsigned long long>(decided),
          decided ? 100.0 * (1.0 - static_cast<double>(delivered) / static_cast<double>(decided)) : 0.0);
    }
    if (a.experiment.config.comm().transport_loss() > 0.0) {
      const auto d = a.participant.transport_dropped(), p = a.participant.transport_passed();
      std::fprintf(stderr, "mapless-agent %d: transport dropped %llu of %llu outgoing trajectory datagrams (%.2f %%)\n",
                   a.options.robot_id, static_cast<unsigned long long>(d), static_cast<unsigned long long>(d + p),
                   d + p ? 100.0 * static_cast<double>(d) / static_cast<double>(d + p) : 0.0);
    }
    a.stats.rejected_samples = a.rejects.total();
    if (a.rejects.total() > 0)
      std::fprintf(stderr, "mapless-agent %d: dropped samples: %s\n", a.options.robot_id, a.rejects.summary().c_str());
    std::fprintf(stderr, "mapless-agent %d: decision latency (last input in to action out) p50 %.1f us, p99 %.1f us\n",
                 a.options.robot_id, a.stats.decision_latency_us.quantile(0.5), a.stats.decision_latency_us.quantile(0.99));
    std::fprintf(stderr, "mapless-agent %d: %llu decisions, %llu rejected samples, %llu trajectories missing%s\n",
                 a.options.robot_id, static_cast<unsigned long long>(a.stats.decisions),
                 static_cast<unsigned long long>(a.stats.rejected_samples),
                 static_cast<unsigned long long>(a.stats.trajectories_missing),
                 a.options.train ? (", " + std::to_string(a.stats.transitions_dropped) + " transitions dropped, " +
                                    std::to_string(a.stats.ticks_skipped) + " ticks skipped, policy version " +
                                    std::to_string(a.policy_version) + ", " + std::to_string(a.rollouts_sent()) +
                                    " rollouts sent, " + std::to_string(a.rollouts_resent) + " sent again")
                                       .c_str()
                                 : "");
  }
  return Status::ok();
}

}  // namespace mapless::dds
