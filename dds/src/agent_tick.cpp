// The agent's tick, for each environment: begin it when the robot's own scan is in (step the
// exploration module, publish the trajectory, decide which others' trajectories will arrive),
// finish it when those are in or the exchange times out (state, policy, action), and, in training,
// record the transition and send the rollout (see agent_app_impl.hpp).
#include <algorithm>
#include <cmath>

#include "agent_app_impl.hpp"
#include "mapless/dds/seen_wire.hpp"

namespace mapless::dds {

// Begins and finishes every tick the samples in allow; true when any moved.
bool AgentApp::Impl::advance() {
  bool any = false;
  for (bool progressed = true; progressed;) {
    progressed = false;
    for (int e = 0; e < static_cast<int>(envs.size()); ++e) {
      progressed = begin_tick(envs[static_cast<size_t>(e)]) || progressed;
      progressed = finish_tick(envs[static_cast<size_t>(e)], e) || progressed;
    }
    any = any || progressed;
  }
  flush();
  return any;
}

void AgentApp::Impl::flush() {
  // Trajectories first: the others wait for them; the simulator waits for the actions.
  for (size_t p = 0; p < tx_trajectories.size(); ++p) {
    auto& b = tx_trajectories[p];
    if (b.trajectories().empty()) continue;
    stats.trajectories_sent += b.trajectories().size();
    for (const auto& t : b.trajectories()) {
      const std::uint64_t bytes = gen::Trajectory::getCdrSerializedSize(t);
      stats.trajectory_bytes += bytes;
      stats.trajectory_max_bytes = std::max(stats.trajectory_max_bytes, bytes);
    }
    trajectory_writer->write(&b);  // best effort: a lost batch is what the receivers' timeout is for
    // The elements go back to the pool with their sequences' storage: the next ticks reuse it.
    for (auto& t : b.trajectories()) spare_trajectories.push_back(std::move(t));
    b.trajectories().clear();
    tx_trajectory_envs[p] = 0;
  }
  for (size_t p = 0; p < tx_actions.size(); ++p) {
    auto& b = tx_actions[p];
    if (b.actions().empty()) continue;
    action_writer->write(&b);  // a failed write is a missed deadline, which the simulator counts
    b.actions().clear();
    tx_action_envs[p] = 0;
  }
}

gen::Trajectory& AgentApp::Impl::next_trajectory(int env) {
  const auto p = static_cast<size_t>(batch_part(env));
  const std::uint64_t bit = std::uint64_t{1} << (env % gen::kBatchEnvs);
  if ((tx_trajectory_envs[p] & bit) != 0) flush();
  tx_trajectory_envs[p] |= bit;
  auto& batch = tx_trajectories[p].trajectories();
  if (spare_trajectories.empty()) return batch.emplace_back();
  batch.push_back(std::move(spare_trajectories.back()));
  spare_trajectories.pop_back();
  return batch.back();
}

gen::Action& AgentApp::Impl::next_action(int env) {
  const auto p = static_cast<size_t>(batch_part(env));
  const std::uint64_t bit = std::uint64_t{1} << (env % gen::kBatchEnvs);
  if ((tx_action_envs[p] & bit) != 0) flush();
  tx_action_envs[p] |= bit;
  return tx_actions[p].actions().emplace_back();
}

// Starts serving the newest tick whose scan (with its pose) is in.
bool AgentApp::Impl::begin_tick(Env& env) {
  if (env.awaiting) return false;
  const TickKey served{env.served_episode, env.served_tick};
  const size_t newest = env.scans.newest_after(env.served_any ? &served : nullptr);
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
    std::fill(env.core_state.begin(), env.core_state.end(), 0.0f);
    std::fill(env.core_before.begin(), env.core_before.end(), 0.0f);
    env.core_started = true;
    for (auto& box : env.inbox) box.forget_before_episode(env.episode);
    if (options.openings) {
      if (env.explorer) {
        env.explorer->reset(options.seed, options.robot_id);
      } else {
        env.explorer.emplace(options.seed, options.robot_id);
      }
      env.choice_rng = Rng(hash_seed(options.seed, 0x43484f53ULL, static_cast<std::uint64_t>(options.robot_id)));
      env.pacing = ChoicePacing(opening_scorer ? opening_scorer->decision_steps() : 1);
    }
    if (opening_action) {
      // As `mapless eval` starts each episode's explorers.
      if (env.opening) {
        env.opening->reset(options.seed, options.robot_id);
      } else {
        env.opening.emplace(options.seed, options.robot_id, opening_choice ? &*opening_choice : nullptr,
                            experiment.config.exploration().seen().opening_action_steps());
      }
    }
    if (options.frontier.on) begin_frontier_episode(env);
  } else {
    env.module.step(ranges, pose);
  }
  if (options.frontier.on) begin_frontier_tick(env, ranges, pose);
  gen::Trajectory& traj_msg = next_trajectory(env.scan.env_id());
  traj_msg.env_id(env.scan.env_id());
  traj_msg.robot_id(static_cast<std::uint16_t>(options.robot_id));
  traj_msg.episode(env.episode);
  traj_msg.tick(env.tick);
  traj_msg.seq(++trajectory_seq);
  write_message(env.module, traj_msg);  // the trajectory, then the memory when the experiment keeps one
  env.awaiting = true;
  env.exchange_deadline = AgentClock::now() + std::chrono::milliseconds(options.exchange_timeout_ms);
  const bool by_range = experiment.config.comm().max_range_m() > 0.0;
  for (int j = 0; j < robots; ++j) {
    if (j == options.robot_id || robots == 1) continue;
    // Without a range limit the decision needs no message: wait only for what will arrive.
    env.will_arrive[static_cast<size_t>(j)] = by_range ? true : env.comm.decide(j, env.tick, 0.0, in_sight(env, j));
  }
  return true;
}

// Finishes a tick when every expected trajectory is in (or time is up): state, policy, action.
bool AgentApp::Impl::finish_tick(Env& env, int env_id) {
  if (!env.awaiting) return false;
  // Training: a state computed while the trainer was making a new policy acts once it is in.
  if (env.state_ready) {
    if (policy.version() < env.wait_version) return false;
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
  if (options.train && env.rollout.awaiting_feedback()) {
    if (env.rollout.feedback_comes_with(env.episode, env.tick)) return false;
    drop_pending_transition(env);
  }
  const auto key = std::make_pair(env.episode, env.tick);
  bool complete = true;
  for (int j = 0; j < robots && complete; ++j) {
    if (j == options.robot_id || !env.will_arrive[static_cast<size_t>(j)] || env.silent[static_cast<size_t>(j)])
      continue;
    complete = env.inbox[static_cast<size_t>(j)].at(key) != nullptr && (!sends_maps || map_arrived(env, j));
  }
  if (!complete && AgentClock::now() < env.exchange_deadline) return false;
  const bool by_range = experiment.config.comm().max_range_m() > 0.0;
  for (int j = 0; j < robots; ++j) {
    if (j == options.robot_id) continue;
    const gen::Trajectory* it = env.inbox[static_cast<size_t>(j)].at(key);
    bool deliver = env.will_arrive[static_cast<size_t>(j)];
    if (by_range) {
      double dist = 0.0;
      if (it != nullptr && it->values_m().size() >= 2)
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
    env.comm.accept(j, env.tick, read_message(env.module, *it, rx_message));
    if (options.frontier.on) deliver_map(env, j);
  }
  env.comm.release(env.tick, env.module);
  const auto state = env.module.state();
  if (options.train && static_cast<int>(env.rollout.size()) == rollout_steps) send_rollout(env, env_id, state);
  if (options.train && policy.version() < env.wait_version) {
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
bool AgentApp::Impl::act(Env& env, int env_id, std::span<const float> state) {
  if (options.train) {
    env.core_before.assign(env.core_state.begin(), env.core_state.end());
    if (policy.version() < env.next_round) ++stats.lagged_decisions;  // the trainer is still updating
  }
  const std::uint8_t mask = env.module.action_mask();
  int a = 0;
  if (env.explorer && opening_scorer) {
    // The learned choice of opening (the same stream as mapless eval --openings-policy).
    const std::span<const float, kNumBeams> scan(env.scan.ranges_m().data(), kNumBeams);
    const auto candidates = env.explorer->candidates(env.module, scan);
    const int choice =
        env.pacing.pick(candidates, [&] { return opening_scorer->choose(candidates, options.greedy, env.choice_rng); });
    a = static_cast<int>(env.explorer->walk(env.module, scan, choice));
  } else if (env.explorer) {
    a = static_cast<int>(
        env.explorer->act(env.module, std::span<const float, kNumBeams>(env.scan.ranges_m().data(), kNumBeams)));
  } else if (options.frontier.on) {
    a = frontier_move(env);
  } else {
    actor.decide(state, env.core_state, logits, ws);
    mask_logits<float>(logits, env.opening ? env.opening->mask(mask) : mask);
    a = options.greedy ? argmax<float>(logits) : sample_categorical<float>(logits, rng);
    if (env.opening)
      a = static_cast<int>(
          env.opening->move(a, env.module, std::span<const float, kNumBeams>(env.scan.ranges_m().data(), kNumBeams)));
  }
  if (options.train) {
    float m = logits[0];
    for (float v : logits) m = std::max(m, v);
    double z = 0;
    for (float v : logits) z += std::exp(static_cast<double>(v - m));
    const std::size_t dropped = env.rollout.record(state, team_state(env), static_cast<std::uint8_t>(a), mask,
                                                   static_cast<float>(logits[static_cast<size_t>(a)] - m - std::log(z)),
                                                   env.episode, env.tick, env.core_started ? 1 : 0, env.core_before);
    env.core_started = false;
    undo_dropped(env, dropped);
  }
  gen::Action& action_msg = next_action(env_id);
  action_msg.env_id(static_cast<std::uint16_t>(env_id));
  action_msg.robot_id(static_cast<std::uint16_t>(options.robot_id));
  action_msg.episode(env.episode);
  action_msg.tick(env.tick);
  action_msg.move(static_cast<std::uint8_t>(a));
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

// Sends the env's rollout (the state now is the one after its last transition).
void AgentApp::Impl::send_rollout(Env& env, int env_id, std::span<const float> next_state) {
  auto& ro = env.rollout.finish(static_cast<std::uint16_t>(env_id), static_cast<std::uint16_t>(options.robot_id),
                                static_cast<std::uint32_t>(env.next_round), next_state, team_state(env));
  rollout_writer->write(&ro);
  last_send = AgentClock::now();
  // The next round's transitions wait for this round's update, or (policy lag) the one before.
  ++env.next_round;
  env.wait_version = env.next_round - policy_lag;
}

// Forgets the last recorded transition, whose feedback will not come.
void AgentApp::Impl::drop_pending_transition(Env& env) { undo_dropped(env, env.rollout.drop_pending()); }

// After the rollout dropped its last `dropped` (0 or 1) transitions: counted, and their decision's
// step of the core undone, since the trainer replays the core over the recorded transitions alone.
void AgentApp::Impl::undo_dropped(Env& env, std::size_t dropped) {
  if (dropped > 0) env.core_state = env.core_before;
  stats.transitions_dropped += dropped;
}

// Drops the transitions the env collected (counted), and the wait for the last one's feedback.
void AgentApp::Impl::drop_collected(Env& env) { stats.transitions_dropped += env.rollout.drop_all(); }

}  // namespace mapless::dds
