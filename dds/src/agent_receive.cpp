// The agent's receiving side: every sample a reader delivers is checked, counted when refused, and
// kept where the tick will look for it (see agent_app_impl.hpp).
#include <algorithm>
#include <cstdio>

#include "agent_app_impl.hpp"
#include "mapless/dds/qos.hpp"

namespace mapless::dds {
namespace {

constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

}  // namespace

// Takes every sample waiting in `reader` (of kind `source`; of robot `from`'s trajectories).
// Called by that reader's listener only: taking from another reader while holding `mutex` could
// deadlock with that reader's receive thread, which holds the reader's lock while it calls us.
void AgentApp::Impl::take_from(Source source, int from, fdds::DataReader* reader) {
  switch (source) {
    case Source::kScan:
      return take_scans(reader);
    case Source::kTrajectory:
      return take_trajectories(from, reader);
    case Source::kSummary:
      return take_summaries(reader);
    case Source::kPolicy:
      return take_policies(reader);
    case Source::kMapUpdates:
      return take_map_updates(from, reader);
  }
}

void AgentApp::Impl::take_scans(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  gen::LaserScanBatch& batch = rx_scan;
  while (reader->take_next_sample(&batch, &info) == kOk) {
    if (!info.valid_data) continue;
    if (!rejects.ok(SampleTopic::kScan, check(batch, limits))) continue;
    if (!rejects.on_own_topic(SampleTopic::kScan, batch.robot_id(), options.robot_id)) continue;
    bool old_session = false;
    for (const gen::LaserScan& scan : batch.scans()) {
      if (!rejects.ok(SampleTopic::kScan, check(scan, limits))) continue;
      Env& env = envs[scan.env_id()];
      if (env.sim_known && scan.session() != env.sim_session) {
        // Another simulator: followed from its first scan seen, unless it is one left before (the
        // old simulator's last samples in flight must not switch the env back).
        if (env.retired(scan.session())) {
          rejects.ok(SampleTopic::kScan, SampleFault::kSession);
          old_session = true;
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
    // After the scans, which tell a new simulator's session: the feedback completes the
    // transitions of the step that led to them, before the tick they begin is decided. An old
    // simulator's feedback would complete the new one's transitions of the same ticks.
    if (options.train && !old_session) take_feedback(batch);
  }
}

void AgentApp::Impl::take_trajectories(int j, fdds::DataReader* reader) {
  fdds::SampleInfo info;
  gen::TrajectoryBatch& batch = rx_trajectory;
  while (reader->take_next_sample(&batch, &info) == kOk) {
    if (!info.valid_data) continue;
    if (!rejects.ok(SampleTopic::kTrajectory, check(batch, limits))) continue;
    if (!rejects.on_own_topic(SampleTopic::kTrajectory, batch.robot_id(), j)) continue;
    for (const gen::Trajectory& t : batch.trajectories()) {
      if (!rejects.ok(SampleTopic::kTrajectory, check(t, limits))) continue;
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
      link.bytes += gen::Trajectory::getCdrSerializedSize(t);
      env.silent[t.robot_id()] = false;  // it speaks again
      if (env.awaiting && t.episode() == env.episode && t.tick() == env.tick)
        env.inputs_ns = std::max(env.inputs_ns, info.reception_timestamp.to_ns());
      env.inbox[t.robot_id()].put(t);
    }
  }
}

void AgentApp::Impl::take_summaries(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  gen::EpisodeSummary& summary = rx_summary;
  while (reader->take_next_sample(&summary, &info) == kOk) {
    if (!info.valid_data) continue;
    if (!rejects.ok(SampleTopic::kSummary, check(summary, limits))) continue;
    if (summary.last()) finished = true;
    publish_link_stats(summary.episode());
  }
}

void AgentApp::Impl::take_feedback(const gen::LaserScanBatch& batch) {
  for (const gen::StepFeedback& fb : batch.feedback()) {
    if (!rejects.ok(SampleTopic::kFeedback, check(fb, limits))) continue;
    Env& env = envs[fb.env_id()];
    undo_dropped(env, env.rollout.offer_feedback(fb));  // dropped: the simulator moved on without its move
  }
}

void AgentApp::Impl::take_policies(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  gen::PolicyUpdate& update = rx_policy;
  while (reader->take_next_sample(&update, &info) == kOk) {
    if (!info.valid_data) continue;
    if (!rejects.ok(SampleTopic::kPolicy, check(update, limits, {}))) continue;
    if (update.robot_id() != options.robot_id) continue;
    if (!rejects.ok(SampleTopic::kPolicy,
                    check(update, limits, actor.head.sizes(), static_cast<size_t>(actor.core.num_params()),
                          static_cast<size_t>(actor.points.num_params())),
                    "expected the shape of robot " + std::to_string(options.robot_id) + "'s actor" +
                        (actor.recurrent() ? " and its core of " + std::to_string(actor.core.num_params()) + " parameters" : "") +
                        (actor.points.empty() ? "" : " and its point encoder of " + std::to_string(actor.points.num_params()) + " parameters"))) {
      continue;
    }
    // A new trainer session (a restarted trainer, resumed from its checkpoint) sets the version
    // afresh; within one session versions only grow. The trainer sends its current version again
    // while it waits (see kRepublishMs).
    const long in_use = policy.version();
    const auto verdict = policy.offer(update.session(), update.version());
    if (verdict == PolicyVersions::Verdict::kRepeat) continue;
    if (verdict == PolicyVersions::Verdict::kStale) {
      rejects.ok(SampleTopic::kPolicy, SampleFault::kStale,
                 "version " + std::to_string(update.version()) + " after " + std::to_string(in_use));
      continue;
    }
    std::copy(update.params().begin(), update.params().end(), actor.head.params().data());
    std::copy(update.core_params().begin(), update.core_params().end(), actor.core.params().data());
    std::copy(update.points_params().begin(), update.points_params().end(), actor.points.params().data());
    if (verdict == PolicyVersions::Verdict::kNewSession) {
      resync_with_trainer();
    } else if (in_use < 0) {
      // The first weights of the run: the trainer's round is their version.
      for (auto& env : envs) env.next_round = policy.version();
    }
  }
}

// A restarted simulator numbers its episodes from 0 again: the env forgets the old simulator's
// ticks, and (in training) the transitions whose feedback will not come.
void AgentApp::Impl::new_simulator(Env& env, int env_id, std::uint64_t session) {
  env.served_any = false;
  env.awaiting = false;
  env.state_ready = false;
  env.scans.forget_if([&](const gen::LaserScan& s, const TickKey&) { return s.session() != session; });
  for (auto& box : env.inbox) box.clear();
  std::fill(env.silent.begin(), env.silent.end(), false);
  if (options.train) drop_collected(env);
  finished = false;
  std::fprintf(stderr, "mapless-agent %d: env %d: a new simulator session; following it\n", options.robot_id, env_id);
}

// A restarted trainer waits for rollouts of the version it published: what was collected for the
// old one is dropped, and the agent acts with the new weights at once.
void AgentApp::Impl::resync_with_trainer() {
  for (auto& env : envs) {
    drop_collected(env);
    env.rollout.forget_sent();
    env.wait_version = policy.version();
    env.next_round = policy.version();
  }
  std::fprintf(stderr, "mapless-agent %d: a new trainer session: now at policy version %ld\n", options.robot_id,
               policy.version());
}

// An env's scan for (episode, tick) that is older than the tick served last, or further ahead
// than an episode can be, is refused.
SampleFault AgentApp::Impl::check_served(const Env& env, std::uint32_t episode, std::uint64_t tick) const {
  if (!env.served_any) return SampleFault::kNone;
  const auto f = check_time(episode, tick, env.served_episode, env.served_tick, limits);
  // A repeat of the tick served last is harmless (begin_tick() skips it); only older ones are stale.
  if (f == SampleFault::kStale && episode == env.served_episode && tick == env.served_tick) return SampleFault::kNone;
  return f;
}

void AgentApp::Impl::publish_link_stats(std::uint32_t episode) {
  const int k = options.robot_id;
  for (int j = 0; j < robots; ++j) {
    if (j == k) continue;
    const auto& l = seen[static_cast<size_t>(j)];
    std::uint64_t decided = 0, delivered = 0;
    for (const auto& env : envs) {
      decided += env.comm.loss().decided(j, k);
      delivered += env.comm.loss().delivered_count(j, k);
    }
    tx_links.robot_id(static_cast<std::uint16_t>(k));
    tx_links.sender(static_cast<std::uint16_t>(j));
    tx_links.episode(episode);
    tx_links.sent(l.any ? l.last - l.first + 1 : 0);
    tx_links.arrived(l.arrived);
    tx_links.decided(decided);
    tx_links.let_through(delivered);
    tx_links.bytes_arrived(l.bytes);
    links_writer->write(&tx_links);  // for observers only: a failed write costs the run nothing
  }
}

}  // namespace mapless::dds
