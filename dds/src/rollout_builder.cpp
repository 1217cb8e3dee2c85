#include "mapless/dds/rollout_builder.hpp"

#include <algorithm>
#include <utility>

namespace mapless::dds {

std::size_t RolloutBuilder::record(std::span<const float> state, std::span<const float, msg::kTeamState> team_state,
                                   std::uint8_t action, std::uint8_t mask, float logprob, std::uint32_t episode,
                                   std::uint64_t tick, std::uint8_t start, std::span<const float> core_before) {
  if (rollout_.actions().empty()) rollout_.core_h0().assign(core_before.begin(), core_before.end());
  if (open_episode_ && *open_episode_ != episode && !rollout_.dones().empty() &&
      rollout_.dones().size() == rollout_.actions().size()) {
    // The transition that ended the last one's episode was dropped: that episode was cut there, and
    // the trainer must not carry returns over into this one.
    rollout_.dones().back() = 2;
    open_episode_.reset();
  }
  rollout_.starts().push_back(carry_start_ ? 1 : start);
  carry_start_ = false;
  state_size_ = state.size();
  rollout_.states().insert(rollout_.states().end(), state.begin(), state.end());
  rollout_.team_states().insert(rollout_.team_states().end(), team_state.begin(), team_state.end());
  rollout_.actions().push_back(action);
  rollout_.masks().push_back(mask);
  rollout_.logprobs().push_back(logprob);
  awaiting_feedback_ = true;
  feedback_episode_ = episode;
  feedback_tick_ = tick;
  return complete();  // already in when the simulator moved on before this tick's scan came
}

std::size_t RolloutBuilder::offer_feedback(const msg::StepFeedback& feedback) {
  // Kept even when no transition waits for it yet: an action taken late (after a wait for the
  // policy) is recorded after the simulator already sent that step's feedback, which then says
  // the robot stayed.
  feedback_ = feedback;
  feedback_buffered_ = true;
  return complete();
}

bool RolloutBuilder::feedback_comes_with(std::uint32_t episode, std::uint64_t tick) const {
  return (episode == feedback_episode_ && tick == feedback_tick_ + 1) || (episode == feedback_episode_ + 1 && tick == 0);
}

std::size_t RolloutBuilder::complete() {
  if (!awaiting_feedback_ || !feedback_buffered_) return 0;
  if (feedback_.episode() != feedback_episode_ || feedback_.tick() != feedback_tick_ + 1) return 0;
  if (feedback_.move() != rollout_.actions().back()) {
    // The simulator moved on without this action: its reward and next state are another move's.
    pop_transition();
    feedback_buffered_ = false;
    return 1;
  }
  rollout_.rewards().push_back(feedback_.reward());
  // 2 marks a cut by the step limit or the path budget: the trainer bootstraps it.
  rollout_.dones().push_back(feedback_.truncated() ? 2 : feedback_.done() ? 1 : 0);
  open_episode_ = feedback_.done() ? std::nullopt : std::optional<std::uint32_t>(feedback_episode_);
  awaiting_feedback_ = false;
  feedback_buffered_ = false;
  return 0;
}

std::size_t RolloutBuilder::drop_pending() {
  if (rollout_.actions().empty() || !awaiting_feedback_) return 0;
  pop_transition();
  return 1;
}

void RolloutBuilder::pop_transition() {
  rollout_.states().resize(rollout_.states().size() - state_size_);
  rollout_.team_states().resize(rollout_.team_states().size() - msg::kTeamState);
  rollout_.actions().pop_back();
  rollout_.masks().pop_back();
  rollout_.logprobs().pop_back();
  carry_start_ = rollout_.starts().back() != 0;
  rollout_.starts().pop_back();
  awaiting_feedback_ = false;
}

std::size_t RolloutBuilder::drop_all() {
  const std::size_t n = rollout_.actions().size();
  clear_transitions();
  awaiting_feedback_ = false;
  carry_start_ = false;
  open_episode_.reset();
  return n;
}

msg::Rollout& RolloutBuilder::finish(std::uint16_t env_id, std::uint16_t robot_id, std::uint32_t policy_version,
                                           std::span<const float> next_state,
                                           std::span<const float, msg::kTeamState> next_team_state) {
  rollout_.env_id(env_id);
  rollout_.robot_id(robot_id);
  rollout_.seq(rollouts_finished_);
  rollout_.policy_version(policy_version);
  rollout_.state_size(static_cast<std::uint16_t>(next_state.size()));
  rollout_.steps(static_cast<std::uint32_t>(rollout_.actions().size()));
  rollout_.next_state().assign(next_state.begin(), next_state.end());
  std::copy(next_team_state.begin(), next_team_state.end(), rollout_.next_team_state().begin());
  msg::Rollout& kept = sent_[rollouts_finished_ % 2];
  ++rollouts_finished_;
  kept_ = std::min<std::uint64_t>(kept_ + 1, 2);
  // Swapped, not copied: the rollout being built takes the buffers of the one two rollouts back,
  // which clear_transitions() empties with their capacity kept.
  std::swap(kept, rollout_);
  clear_transitions();
  return kept;
}

void RolloutBuilder::clear_transitions() {
  // Their capacity stays: the next rollout fills them again without allocating.
  rollout_.states().clear();
  rollout_.team_states().clear();
  rollout_.actions().clear();
  rollout_.masks().clear();
  rollout_.logprobs().clear();
  rollout_.rewards().clear();
  rollout_.dones().clear();
  rollout_.starts().clear();
  rollout_.core_h0().clear();
  open_episode_.reset();
}

}  // namespace mapless::dds
