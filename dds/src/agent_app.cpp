// The agent process: building its DDS entities, the run() loop that keeps the deadlines, resends
// and the end-of-run summary. Receiving is in agent_receive.cpp, the tick in agent_tick.cpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <utility>

#include "agent_app_impl.hpp"
#include "mapless/agent/policy_file.hpp"
#include "mapless/dds/qos.hpp"
#include "mapless/dds/seen_wire.hpp"

namespace mapless::dds {

std::optional<TransportLoss> transport_loss_of(const ExperimentFile& e, const AgentOptions& o) {
  if (e.config.comm().transport_loss() <= 0.0) return std::nullopt;
  if (o.profile.name == "mapless_shm") throw BuildError("comm.transport_loss needs a UDP profile, not shared memory");
  return TransportLoss{e.config.comm().transport_loss(),
                       hash_seed(e.config.seed(), 0x7472616e73ULL, static_cast<std::uint64_t>(o.robot_id))};
}

namespace {

// The experiment as this agent runs it: readied for the hand-made explorer with --baseline openings.
ExperimentFile as_run(ExperimentFile e, const AgentOptions& o) {
  if (o.openings) {
    if (o.train) throw BuildError("--baseline openings drives robots with hand-made rules: there is nothing to train");
    prepare_openings_experiment(e.config);
  }
  if (o.train && e.config.exploration().seen().opening_action()) {
    throw BuildError(
        "exploration.seen.opening_action: training over DDS does not take the opening action; `mapless train` "
        "does (its policy then runs in this agent)");
  }
  if (o.frontier.on) {
    if (o.train) throw BuildError("--baseline frontier drives robots with hand-made rules: there is nothing to train");
    if (!agent_has_frontier())
      throw BuildError(
          "--baseline frontier: this mapless-agent is an inference-only build (MAPLESS_AGENT_ONLY) without it");
    if (o.openings) throw BuildError("--baseline: one baseline at a time");
  }
  return e;
}

// Sizes a trajectory sample (its values, and its memory of what was seen when `l` allows one)
// for the largest that a sample checked against `l` may carry, so that filling it allocates nothing.
void reserve_sample(gen::Trajectory& t, const SampleLimits& l) {
  t.values_m().reserve(static_cast<size_t>(l.trajectory_values));
  if (l.seen_sectors <= 0) return;
  t.seen().resize(1);
  auto& m = t.seen()[0];
  m.viewpoint_xy().reserve(static_cast<size_t>(2 * l.seen_viewpoints));
  m.viewpoint_ranges().reserve(static_cast<size_t>(l.seen_viewpoints * l.seen_sectors));
  m.opening_xy().reserve(static_cast<size_t>(4 * l.seen_openings));
}

}  // namespace

AgentApp::Impl::Impl(const ExperimentFile& experiment_file, AgentOptions o)
    : experiment(as_run(experiment_file, o)),
      options(std::move(o)),
      transport_loss(transport_loss_of(experiment, options)),
      participant(options.domain_id, options.profile, "mapless-agent-" + std::to_string(options.robot_id),
                  transport_loss ? &*transport_loss : nullptr),
      robots(experiment.config.world().num_robots()),
      rejects("mapless-agent " + std::to_string(options.robot_id)) {
  const int k = options.robot_id;
  if (k < 0 || k >= robots) {
    throw BuildError("--robot-id " + std::to_string(k) + " is outside [0, " + std::to_string(robots) +
                     ") for world.num_robots = " + std::to_string(robots));
  }
  if (experiment.config.exploration().trajectory_points() * 2 > gen::kMaxTrajectoryValues) {
    throw BuildError(
        "exploration.trajectory_points = " + std::to_string(experiment.config.exploration().trajectory_points()) +
        ": the DDS trajectory message holds at most " + std::to_string(gen::kMaxTrajectoryValues / 2) + " points");
  }
  check_seen_fits(experiment.config.exploration(), experiment.path);
  const auto rc = robot_config(experiment.config, k);
  seen.resize(static_cast<size_t>(robots));
  for (int i = 0; i < options.envs; ++i) {
    envs.emplace_back(ExplorationModule(experiment.config.exploration(), robots, k, rc.listen(),
                                        experiment.config.team().share_policy()),
                      CommModule(experiment.config.comm(), experiment.config.seed(), robots, k));
    if (experiment.config.exploration().seen().viewpoints() > 0) {
      envs.back().module.enable_seen_memory(experiment.config.exploration().seen(),
                                            experiment.config.world().exploration_radius_m());
    }
    envs.back().will_arrive.assign(static_cast<size_t>(robots), false);
    envs.back().silent.assign(static_cast<size_t>(robots), false);
    envs.back().inbox.resize(static_cast<size_t>(robots));
#ifdef MAPLESS_AGENT_FRONTIER
    if (options.frontier.on) envs.back().map_inbox.resize(static_cast<size_t>(robots));
#endif
  }
  sends_maps = options.frontier.on && options.frontier.share && robots > 1;
  std::string path = options.policy;
  if (path.empty() && options.train) {
    // Training: the trainer's weights arrive as policy updates; start from a network of the right
    // shape (a recurrent actor's head reads the state and the core's state).
    const int state_size = envs[0].module.state_size(), core = experiment.config.ppo().network().gru_hidden();
    if (core > 0) actor.core = Gru<float>(state_size, core);
    if (const auto& net = experiment.config.ppo().network(); net.point_features() > 0) {
      actor.points = PointEncoder<float>(robot_point_sets(experiment.config, k, robots), net.point_features());
    }
    std::vector<int> sizes{state_size + core + actor.points.outputs()};
    config::PpoConfig ppo = experiment.config.ppo();
    for (int h : ppo.network().hidden_size()
                     ? std::vector<int>(ppo.network().hidden().begin(), ppo.network().hidden().end())
                     : std::vector<int>{64, 64}) {
      sizes.push_back(h);
    }
    sizes.push_back(kNumActions);
    actor.head = Mlp<float>(sizes);
  } else if (path.empty() && !options.openings && !options.frontier.on) {
    if (rc.policy().empty()) {
      throw BuildError("robot " + std::to_string(k) + " has no policy: set robot[" + std::to_string(k) +
                       "].policy in the experiment or pass --policy CHECKPOINT");
    }
    path = resolve_experiment_path(experiment, rc.policy());
  }
  if (!path.empty()) actor = value_or_throw(load_policy(path, envs[0].module.state_size()));
  if (!path.empty() && actor.head.sizes().back() > kNumActions) {
    if (!experiment.config.exploration().seen().opening_action()) {
      throw BuildError(
          path + ": a policy with the opening action (" + std::to_string(actor.head.sizes().back()) +
          " outputs): run it with an experiment that sets exploration.seen.opening_action (and its memory)");
    }
    opening_action = true;
    opening_choice = value_or_throw(load_opening_choice(experiment));
    logits.assign(static_cast<size_t>(kActionsWithOpening), 0.0f);
  }
  if (!options.opening_policy.empty()) {
    const auto file = value_or_throw(load_opening_policy(options.opening_policy));
    opening_scorer.emplace(value_or_throw(OpeningScorer::from_proto(file, options.opening_policy)));
  }
  for (auto& env : envs) {
    env.core_state.assign(static_cast<size_t>(actor.core_size()), 0.0f);
    env.core_before.assign(static_cast<size_t>(actor.core_size()), 0.0f);
  }
  // Sized once: the decisions allocate nothing. The hand-made explorer has no network.
  if (!options.openings && !options.frontier.on) ws.input.assign(static_cast<size_t>(actor.head.inputs()), 0.0f);
  rng.reseed(hash_seed(options.seed, 0x706f6c69ULL, static_cast<std::uint64_t>(k)));
  limits.robots = robots;
  limits.envs = options.envs;
  limits.trajectory_values = 2 * experiment.config.exploration().trajectory_points();
  limit_seen(limits, experiment.config.exploration());
  // Trajectories are received into rx_trajectory, copied into the inbox's slots, and packed into
  // the samples sent: each is sized here for the largest a checked sample may carry, so that none
  // of that allocates as the memories grow or as the slots are first filled.
  for (auto& env : envs) {
    for (auto& box : env.inbox) {
      for (auto& sample : box.samples) reserve_sample(sample, limits);
    }
  }
  rx_trajectory.trajectories().resize(static_cast<size_t>(std::min<int>(options.envs, gen::kBatchEnvs)));
  for (auto& t : rx_trajectory.trajectories()) reserve_sample(t, limits);
  if (const SeenMemory* m = envs[0].module.seen_memory()) {
    rx_message.assign(static_cast<size_t>(limits.trajectory_values + m->message_size()), 0.0f);
  }
  limits.max_tick = static_cast<std::uint64_t>(experiment.config.world().max_episode_steps());
  // What a pass of advance() sends, per batch part: written together by flush().
  for (int p = 0; p < batch_parts(options.envs); ++p) {
    auto& t = tx_trajectories.emplace_back();
    t.robot_id(static_cast<std::uint16_t>(k));
    t.part(static_cast<std::uint16_t>(p));
    t.trajectories().reserve(gen::kBatchEnvs);
    auto& a = tx_actions.emplace_back();
    a.robot_id(static_cast<std::uint16_t>(k));
    a.part(static_cast<std::uint16_t>(p));
    a.actions().reserve(gen::kBatchEnvs);
  }
  spare_trajectories.reserve(static_cast<size_t>(gen::kBatchEnvs) * tx_trajectories.size());
  for (int e = 0; e < options.envs; ++e) reserve_sample(spare_trajectories.emplace_back(), limits);
  tx_trajectory_envs.assign(tx_trajectories.size(), 0);
  tx_action_envs.assign(tx_actions.size(), 0);
  if (options.train) {
    rollout_steps = experiment.config.ppo().rollout_steps();
    policy_lag = experiment.config.train().policy_lag();
    for (auto& env : envs) env.wait_version = 0;  // the trainer's initial weights
  }
  // Everything a listener touches is set from here on: the readers deliver to their listeners
  // (on_data) from their creation. The participant owns them.
  participant.reader(participant.topic<gen::LaserScanBatchPubSubType>(topic_name(TopicKind::kScan, k)),
                     reader_qos(TopicKind::kScan), listen(Source::kScan));
  trajectory_readers.assign(static_cast<size_t>(robots), nullptr);
  for (int j = 0; j < robots; ++j) {
    if (j == k) continue;
    trajectory_readers[static_cast<size_t>(j)] =
        participant.reader(participant.topic<gen::TrajectoryBatchPubSubType>(topic_name(TopicKind::kTrajectory, j)),
                           reader_qos(TopicKind::kTrajectory), listen(Source::kTrajectory, j));
  }
  if (sends_maps) {
    map_readers.assign(static_cast<size_t>(robots), nullptr);
    for (int j = 0; j < robots; ++j) {
      if (j == k) continue;
      map_readers[static_cast<size_t>(j)] =
          participant.reader(participant.topic<gen::MapUpdatesPubSubType>(topic_name(TopicKind::kMapUpdates, j)),
                             reader_qos(TopicKind::kMapUpdates), listen(Source::kMapUpdates, j));
    }
    map_writer = participant.writer(participant.topic<gen::MapUpdatesPubSubType>(topic_name(TopicKind::kMapUpdates, k)),
                                    writer_qos(TopicKind::kMapUpdates));
  }
  participant.reader(participant.topic<gen::EpisodeSummaryPubSubType>(topic_name(TopicKind::kSummary)),
                     reader_qos(TopicKind::kSummary), listen(Source::kSummary));
  trajectory_writer =
      participant.writer(participant.topic<gen::TrajectoryBatchPubSubType>(topic_name(TopicKind::kTrajectory, k)),
                         writer_qos(TopicKind::kTrajectory));
  participant.drop_data_of(trajectory_writer);  // a no-op without transport loss
  links_writer = participant.writer(participant.topic<gen::LinkStatsPubSubType>(topic_name(TopicKind::kLinks, k)),
                                    writer_qos(TopicKind::kLinks));
  if (options.train) {
    participant.reader(participant.topic<gen::PolicyUpdatePubSubType>(topic_name(TopicKind::kPolicy)),
                       reader_qos(TopicKind::kPolicy), listen(Source::kPolicy));
    rollout_writer = participant.writer(participant.topic<gen::RolloutPubSubType>(topic_name(TopicKind::kRollout, k)),
                                        writer_qos(TopicKind::kRollout));
  }
  // The action writer comes last, in run(): the simulator starts ticking once every agent's
  // action writer is matched, and by then every agent must hear every other (see run()).
}

// A reader's samples, on its receive thread: taken, and the ticks they complete served at once.
void AgentApp::Impl::on_data(Source source, int from, fdds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(mutex);
  if (closing) return;
  take_from(source, from, reader);
  stats.rejected_samples = rejects.total();
  if (running) advance();
  if (finished) woken.notify_all();
}

// Waits until this agent's trajectory reader and writer are matched with every other agent.
void AgentApp::Impl::wait_for_team(const std::atomic<bool>& stop) {
  const auto until = AgentClock::now() + std::chrono::milliseconds(options.startup_timeout_ms);
  while (!stop.load() && AgentClock::now() < until) {
    bool all = true;
    for (const auto& readers : {trajectory_readers, map_readers}) {
      for (auto* reader : readers) {
        if (reader == nullptr) continue;
        fdds::SubscriptionMatchedStatus heard;
        reader->get_subscription_matched_status(heard);
        all = all && heard.current_count >= 1;
      }
    }
    for (auto* writer : {trajectory_writer, map_writer}) {
      if (writer == nullptr) continue;
      fdds::PublicationMatchedStatus heard_by;
      writer->get_publication_matched_status(heard_by);
      all = all && heard_by.current_count >= robots - 1;
    }
    if (all) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::fprintf(stderr, "mapless-agent %d: not every other agent was discovered within %d ms; starting anyway\n",
               options.robot_id, options.startup_timeout_ms);
}

// A rollout whose answer (the next policy version) is late is sent again: the trainer may have
// missed it (a restarted trainer whose reader was not matched yet). The trainer takes a repeat
// of a round's rollout in place of the first and counts a repeat of an old round as stale.
void AgentApp::Impl::resend_if_unanswered() {
  if (!options.train || AgentClock::now() - last_send < std::chrono::milliseconds(kResendAfterMs)) return;
  int again = 0;
  for (auto& env : envs) {
    // The trainer waits for the round of the version in use (with policy lag, the rollout sent
    // before the last).
    if (policy.version() >= env.wait_version || policy.version() < 0) continue;
    gen::Rollout* sent = env.rollout.sent_for(static_cast<std::uint32_t>(policy.version()));
    if (sent == nullptr) continue;
    rollout_writer->write(sent);
    ++rollouts_resent;
    ++again;
  }
  if (again > 0 && rollouts_resent == static_cast<std::uint64_t>(again)) {
    std::fprintf(stderr, "mapless-agent %d: no policy version %ld after %d ms: sending the rollouts again (%d)\n",
                 options.robot_id, policy.version() + 1, kResendAfterMs, again);
  }
  last_send = AgentClock::now();
}

// Says once what the agent waits for when it has not decided for a while (a stalled run).
void AgentApp::Impl::report_if_stuck() {
  const auto now = AgentClock::now();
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
                 (env.rollout.awaiting_feedback() ? ", awaiting feedback" : "") +
                 (env.state_ready ? ", awaiting policy " + std::to_string(env.wait_version) : "") + ", " +
                 std::to_string(env.rollout.size()) + " transitions;";
  }
  std::fprintf(stderr, "mapless-agent %d: no decision for 10 s (policy version %ld);%s\n", options.robot_id,
               policy.version(), envs_text.c_str());
}

AgentApp::AgentApp(const ExperimentFile& experiment, AgentOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(options))) {}

AgentApp::~AgentApp() = default;

const AgentStats& AgentApp::stats() const { return impl_->stats; }

Status AgentApp::run(const std::atomic<bool>& stop) {
  Impl& a = *impl_;
  if (a.robots > 1) a.wait_for_team(stop);
  try {
    a.action_writer = a.participant.writer(
        a.participant.topic<gen::ActionBatchPubSubType>(topic_name(TopicKind::kAction, a.options.robot_id)),
        writer_qos(TopicKind::kAction));
  } catch (const BuildError& e) {
    return Status::internal(e.what());
  }
  // An action written before this writer has matched the simulator's reader is lost (volatile):
  // wait for the match before the first decision.
  const auto until = AgentClock::now() + std::chrono::milliseconds(a.options.startup_timeout_ms);
  for (fdds::PublicationMatchedStatus m; !stop.load() && AgentClock::now() < until;) {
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
      auto wake = AgentClock::now() + std::chrono::milliseconds(20);
      for (const auto& env : a.envs) {
        if (env.awaiting && !env.state_ready) wake = std::min(wake, env.exchange_deadline);
      }
      a.woken.wait_until(lock, wake);
      a.advance();
      a.resend_if_unanswered();
      a.report_if_stuck();
      if (!a.fatal.empty()) break;
    }
    a.running = false;
    a.closing = true;  // the counts below stay as they are
  }
  if (!a.fatal.empty()) return Status::invalid_argument(a.fatal);
  // The link figures written after the last summary are for observers: let them arrive before
  // this writer goes (bounded: a viewer that left must not hold the agent).
  (void)a.links_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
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
      if (l.arrived > 0) {
        std::fprintf(stderr, "mapless-agent %d: from robot %d, %llu bytes arrived, %.0f a tick (serialized%s)\n",
                     a.options.robot_id, j, static_cast<unsigned long long>(l.bytes),
                     static_cast<double>(l.bytes) / static_cast<double>(l.arrived),
                     a.sends_maps ? ": trajectories and map updates" : "");
      }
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
    if (a.stats.trajectories_sent > 0) {
      std::fprintf(
          stderr,
          "mapless-agent %d: sent %llu trajectories in %llu bytes, %.0f bytes a tick, at most %llu (serialized)\n",
          a.options.robot_id, static_cast<unsigned long long>(a.stats.trajectories_sent),
          static_cast<unsigned long long>(a.stats.trajectory_bytes),
          static_cast<double>(a.stats.trajectory_bytes) / static_cast<double>(a.stats.trajectories_sent),
          static_cast<unsigned long long>(a.stats.trajectory_max_bytes));
    }
    if (a.stats.map_updates_sent > 0) {
      std::fprintf(
          stderr,
          "mapless-agent %d: sent %llu map updates in %llu bytes, %.0f bytes a tick, at most %llu (serialized); "
          "%llu let through but missing\n",
          a.options.robot_id, static_cast<unsigned long long>(a.stats.map_updates_sent),
          static_cast<unsigned long long>(a.stats.map_bytes),
          static_cast<double>(a.stats.map_bytes) / static_cast<double>(a.stats.map_updates_sent),
          static_cast<unsigned long long>(a.stats.map_max_bytes),
          static_cast<unsigned long long>(a.stats.map_updates_missing));
    }
    std::fprintf(stderr, "mapless-agent %d: decision latency (last input in to action out) p50 %.1f us, p99 %.1f us\n",
                 a.options.robot_id, a.stats.decision_latency_us.quantile(0.5),
                 a.stats.decision_latency_us.quantile(0.99));
    std::fprintf(stderr, "mapless-agent %d: %llu decisions, %llu rejected samples, %llu trajectories missing%s\n",
                 a.options.robot_id, static_cast<unsigned long long>(a.stats.decisions),
                 static_cast<unsigned long long>(a.stats.rejected_samples),
                 static_cast<unsigned long long>(a.stats.trajectories_missing),
                 a.options.train ? (", " + std::to_string(a.stats.transitions_dropped) + " transitions dropped, " +
                                    std::to_string(a.stats.ticks_skipped) + " ticks skipped, " +
                                    std::to_string(a.stats.lagged_decisions) +
                                    " decisions with the previous weights, policy version " +
                                    std::to_string(a.policy.version()) + ", " + std::to_string(a.rollouts_sent()) +
                                    " rollouts sent, " + std::to_string(a.rollouts_resent) + " sent again")
                                       .c_str()
                                 : "");
  }
  return Status::ok();
}

}  // namespace mapless::dds
