#include "mapless/agent/opening_action.hpp"

#include <algorithm>

namespace mapless {

Result<std::optional<OpeningScorer>> load_opening_choice(const ExperimentFile& experiment) {
  const auto& seen = experiment.config.exploration().seen();
  if (!seen.opening_action() || seen.opening_choice().empty()) return std::optional<OpeningScorer>{};
  const std::string path = resolve_experiment_path(experiment, seen.opening_choice());
  auto p = load_opening_policy(path);
  if (!p.ok()) return Status::invalid_argument("exploration.seen.opening_choice: " + p.status().message());
  auto s = OpeningScorer::from_proto(p.value(), path);
  if (!s.ok()) return Status::invalid_argument("exploration.seen.opening_choice: " + s.status().message());
  return std::optional<OpeningScorer>(std::move(s).value());
}

OpeningActionRobot::OpeningActionRobot(std::uint64_t seed, int robot, const OpeningScorer* choice, int steps)
    : robot_(seed, robot), pacing_(choice != nullptr ? choice->decision_steps() : 1), steps_(steps < 1 ? 1 : steps) {
  if (choice != nullptr) choice_ = *choice;
}

void OpeningActionRobot::reset(std::uint64_t seed, int robot) {
  robot_.reset(seed, robot);
  pacing_.reset();
  left_ = 0;
}

Action OpeningActionRobot::move(int action, const ExplorationModule& module, std::span<const float, kNumBeams> scan_m) {
  if (action < kNumActions) return static_cast<Action>(action);
  left_ = left_ > 0 ? left_ - 1 : steps_ - 1;
  if (!choice_) return robot_.act(module, scan_m);
  const auto cands = robot_.candidates(module, scan_m);
  const int c = pacing_.pick(cands, [&] { return choice_->choose(cands, true, unused_rng_); });
  return robot_.walk(module, scan_m, c);
}

OpeningActions::OpeningActions(int robots, std::uint64_t seed, const OpeningScorer* choice, int steps) {
  robots_.reserve(static_cast<size_t>(robots));
  for (int r = 0; r < robots; ++r) robots_.emplace_back(seed, r, choice, steps);
}

void OpeningActions::reset(std::uint64_t seed) {
  for (size_t r = 0; r < robots_.size(); ++r) robots_[r].reset(seed, static_cast<int>(r));
}

}  // namespace mapless
