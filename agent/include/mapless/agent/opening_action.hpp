#pragma once
// The opening action (beyond the dissertation): a fifth output of a learned policy, beside its four
// moves. Taking it hands the step over to the map-free explorer, which chooses an opening of the
// robot's memory of what was seen (by a learned pointer over the openings, OpeningScorer, or the
// hand rule's cheapest) and gives the next move along its router's route there. The policy learns
// when to go to an opening and when to move on its own. Plain C++, no middleware.

#include <cstdint>
#include <optional>
#include <span>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/opening_scorer.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/status.hpp"
#include "mapless/common/types.hpp"

namespace mapless {

/// The index of the opening action among a policy's outputs: after the moves.
inline constexpr int kOpeningAction = kNumActions;
/// Outputs of a policy with the opening action.
inline constexpr int kActionsWithOpening = kNumActions + 1;

/// The mask of a policy of `actions` outputs (kNumActions or kActionsWithOpening) from the moves
/// `allowed`: the opening action is always allowed (the explorer always has a move to give).
inline std::uint8_t policy_mask(std::uint8_t allowed, int actions) {
  return actions > kNumActions ? static_cast<std::uint8_t>(allowed | (1u << kOpeningAction)) : allowed;
}

/// The mask of every output of a policy of `actions` outputs allowed.
inline std::uint8_t full_mask(int actions) { return static_cast<std::uint8_t>((1u << actions) - 1u); }

/// Outputs of the actor an experiment trains and runs: kActionsWithOpening with
/// exploration.seen.opening_action, kNumActions otherwise.
inline int policy_actions(const config::Experiment& e) {
  return e.exploration().seen().opening_action() ? kActionsWithOpening : kNumActions;
}

/// The learned choice the experiment's opening action goes to (exploration.seen.opening_choice,
/// resolved against the experiment file), or none (the hand rule); errors name the file and the field.
Result<std::optional<OpeningScorer>> load_opening_choice(const ExperimentFile& experiment);

/// What the opening action of one robot stands for, step by step in an episode: its own
/// explorer (goal, route, given-up openings), the pointer that chooses (a copy, greedy, paced by its
/// decision_steps()), or none for the hand rule; once taken, the action lasts `steps` steps (mask()
/// allows nothing else in the steps after). Allocation-free per step once warmed up.
class OpeningActionRobot {
 public:
  /// `choice`: the learned pointer (copied), or nullptr for the hand rule's cheapest opening.
  OpeningActionRobot(std::uint64_t seed, int robot, const OpeningScorer* choice, int steps = 1);
  /// Starts an episode as a fresh OpeningActionRobot(seed, robot, choice, steps) would.
  void reset(std::uint64_t seed, int robot);
  /// The mask of the policy (kActionsWithOpening outputs) this step, from the moves `allowed`:
  /// the opening action alone while one is under way, else the moves and it.
  std::uint8_t mask(std::uint8_t allowed) const {
    return left_ > 0 ? static_cast<std::uint8_t>(1u << kOpeningAction) : policy_mask(allowed, kActionsWithOpening);
  }
  /// The move for the policy's action `action` (taken under this step's mask()): itself for a
  /// move; for the opening action, the explorer's next move, for the robot whose module is
  /// `module` (it must keep a memory) and whose current scan is `scan_m`.
  Action move(int action, const ExplorationModule& module, std::span<const float, kNumBeams> scan_m);

 private:
  OpeningsRobot robot_;
  std::optional<OpeningScorer> choice_;
  ChoicePacing pacing_;
  Rng unused_rng_{0};  // greedy choices draw nothing
  int steps_ = 1;
  int left_ = 0;  // steps of the opening action under way still to come
};

/// The robot steps a policy with the opening action decided and those its opening action moved (the steps it
/// was taken and the steps it lasted), over every episode it ran.
struct OpeningActionTally {
  std::int64_t robot_steps = 0;
  std::int64_t opening_steps = 0;
  /// opening_steps / robot_steps, 0 before any step.
  double share() const {
    return robot_steps > 0 ? static_cast<double>(opening_steps) / static_cast<double>(robot_steps) : 0.0;
  }
};

/// The OpeningActionRobot of each robot of a team of `robots`.
class OpeningActions {
 public:
  OpeningActions() = default;
  OpeningActions(int robots, std::uint64_t seed, const OpeningScorer* choice, int steps = 1);
  /// A new episode of `seed` for every robot; no opening action under way.
  void reset(std::uint64_t seed);
  /// Robot `robot`'s OpeningActionRobot::mask().
  std::uint8_t mask(int robot, std::uint8_t allowed) const { return robots_[static_cast<size_t>(robot)].mask(allowed); }
  /// Robot `robot`'s OpeningActionRobot::move().
  Action move(int robot, int action, const ExplorationModule& module, std::span<const float, kNumBeams> scan_m) {
    return robots_[static_cast<size_t>(robot)].move(action, module, scan_m);
  }

 private:
  std::vector<OpeningActionRobot> robots_;
};

}  // namespace mapless
