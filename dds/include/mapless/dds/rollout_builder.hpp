#pragma once
// Rollout collection of a training agent, for one environment: the transitions it records (state,
// action, mask, log-probability), each completed by the simulator's step feedback (reward, done),
// and the rollout it sends to the trainer every ppo.rollout_steps decisions. No DDS entity here:
// the agent writes what finish() returns.

#include <cstdint>
#include <optional>
#include <span>

#include "mapless_dds.h"

namespace mapless::dds {

/// The transitions of one environment's current rollout, and the last rollout sent.
class RolloutBuilder {
 public:
  /// Records a transition taken at (episode, tick), with the team's state of its scan (for a
  /// centralised critic); it waits for that step's feedback, which may already be in
  /// (offer_feedback() before record()). A recurrent actor also gives `start` (1 when its core
  /// state was zeroed, an episode's start, since the transition before) and `core_before`, its core
  /// state before this decision: kept as the rollout's core_h0 when this is its first transition.
  /// Returns the transitions dropped (0 or 1): this one, when the feedback already in says that the
  /// simulator did not apply `action` (it moved on without it), as offer_feedback() does. When the
  /// last transition kept is of another episode and did not end it (the one that did was dropped),
  /// it is marked as a cut (done 2), so that no return flows from one episode into the next.
  [[nodiscard]] std::size_t record(std::span<const float> state, std::span<const float, msg::kTeamState> team_state, std::uint8_t action,
              std::uint8_t mask, float logprob, std::uint32_t episode, std::uint64_t tick, std::uint8_t start = 0,
              std::span<const float> core_before = {});

  /// Keeps the latest feedback of the simulator and completes the waiting transition with it if
  /// it is that transition's (the feedback of tick t arrives with tick t + 1). When the feedback
  /// says the simulator applied another move than the transition's (255: the action came after
  /// the deadline and the robot stayed), that transition never happened and is dropped instead.
  /// Returns the transitions dropped (0 or 1); the caller undoes what the decision changed (a
  /// recurrent core's step).
  [[nodiscard]] std::size_t offer_feedback(const msg::StepFeedback& feedback);

  /// True while the last transition waits for its feedback.
  bool awaiting_feedback() const { return awaiting_feedback_; }

  /// True when (episode, tick) is the tick whose feedback completes the waiting transition: the
  /// next tick of its episode, or the first of the next episode.
  bool feedback_comes_with(std::uint32_t episode, std::uint64_t tick) const;

  /// Transitions recorded in the current rollout.
  std::size_t size() const { return rollout_.actions().size(); }

  /// Forgets the waiting transition (its feedback will not come); returns how many were dropped
  /// (0 or 1). A core zeroed before it counts as zeroed before the next transition recorded.
  std::size_t drop_pending();

  /// Forgets every transition of the current rollout; returns how many.
  std::size_t drop_all();

  /// Closes the current rollout (the state after its last transition is `next_state`, with the
  /// team's state `next_team_state`) and returns
  /// it (to be written: DDS writers take a mutable sample), numbered with this environment's next
  /// sequence number; it is kept as the last sent, and the next rollout starts empty.
  msg::Rollout& finish(std::uint16_t env_id, std::uint16_t robot_id, std::uint32_t policy_version,
                             std::span<const float> next_state, std::span<const float, msg::kTeamState> next_team_state);

  /// The last rollout finish() returned, to send again; nullptr when there is none (or it was
  /// forgotten).
  msg::Rollout* last_sent() { return kept_ > 0 ? &sent_[newest()] : nullptr; }
  const msg::Rollout* last_sent() const { return kept_ > 0 ? &sent_[newest()] : nullptr; }
  /// Of the last two rollouts finish() returned, the one for `round` (its policy_version), to send
  /// again; nullptr when neither is.
  msg::Rollout* sent_for(std::uint32_t round) {
    for (std::uint64_t k = 0; k < kept_; ++k) {
      msg::Rollout& r = sent_[(rollouts_finished_ - 1 - k) % 2];
      if (r.policy_version() == round) return &r;
    }
    return nullptr;
  }
  void forget_sent() { kept_ = 0; }

  /// Rollouts finished so far.
  std::uint64_t rollouts_finished() const { return rollouts_finished_; }

  /// The current rollout (read only).
  const msg::Rollout& current() const { return rollout_; }

 private:
  std::size_t complete();
  void clear_transitions();
  // Forgets the last transition; a core zeroed before it is marked zeroed before the next.
  void pop_transition();

  msg::Rollout rollout_;
  bool awaiting_feedback_ = false;
  std::uint32_t feedback_episode_ = 0;
  std::uint64_t feedback_tick_ = 0;
  msg::StepFeedback feedback_;
  bool feedback_buffered_ = false;
  std::size_t state_size_ = 0;  // of the recorded states
  bool carry_start_ = false;    // a dropped transition's start passes to the next one recorded
  // The episode of the last transition kept, while that transition did not end it.
  std::optional<std::uint32_t> open_episode_;
  std::uint64_t rollouts_finished_ = 0;
  std::size_t newest() const { return static_cast<std::size_t>((rollouts_finished_ - 1) % 2); }

  msg::Rollout sent_[2];  // the last two finished, the newest at newest()
  std::uint64_t kept_ = 0;  // how many of them are kept (0 to 2)
};

}  // namespace mapless::dds
