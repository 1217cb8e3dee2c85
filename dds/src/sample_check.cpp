#include "mapless/dds/sample_check.hpp"

#include <cmath>
#include <cstdio>

namespace mapless::dds {
namespace {

namespace gen = mapless::msg;

template <typename It>
bool all_finite(It begin, It end) {
  for (It i = begin; i != end; ++i) {
    if (!std::isfinite(*i)) return false;
  }
  return true;
}

template <typename C>
bool all_finite(const C& c) {
  return all_finite(c.begin(), c.end());
}

SampleFault ids(std::uint16_t env, std::uint16_t robot, const SampleLimits& l) {
  if (env >= l.envs) return SampleFault::kEnvId;
  if (robot >= l.robots) return SampleFault::kRobotId;
  return SampleFault::kNone;
}

static_assert(gen::kBatchEnvs >= 1 && gen::kBatchEnvs <= 64, "a batch's envs are tracked in one 64-bit mask");

// The elements of one sequence of a batch (which may be empty): each of the batch's robot, of an
// env within the batch's part and the experiment, no env twice.
template <class Elements>
SampleFault check_elements(std::uint16_t robot, std::uint16_t part, const Elements& elements, const SampleLimits& l) {
  if (elements.size() > gen::kBatchEnvs) return SampleFault::kSize;
  const int first = part * gen::kBatchEnvs;
  std::uint64_t seen = 0;
  for (const auto& e : elements) {
    if (e.robot_id() != robot) return SampleFault::kRobotId;
    const int env = e.env_id();
    if (env < first || env >= first + gen::kBatchEnvs || env >= l.envs) return SampleFault::kEnvId;
    const std::uint64_t bit = std::uint64_t{1} << (env - first);
    if ((seen & bit) != 0) return SampleFault::kInconsistent;
    seen |= bit;
  }
  return SampleFault::kNone;
}

SampleFault check_header(std::uint16_t robot, std::uint16_t part, const SampleLimits& l) {
  if (robot >= l.robots) return SampleFault::kRobotId;
  if (part * gen::kBatchEnvs >= l.envs) return SampleFault::kEnvId;
  return SampleFault::kNone;
}

template <class Elements>
SampleFault check_batch(std::uint16_t robot, std::uint16_t part, const Elements& elements, const SampleLimits& l) {
  if (auto f = check_header(robot, part, l); f != SampleFault::kNone) return f;
  if (elements.empty()) return SampleFault::kSize;
  return check_elements(robot, part, elements, l);
}

}  // namespace

SampleFault check(const gen::LaserScanBatch& s, const SampleLimits& l) {
  if (auto f = check_header(s.robot_id(), s.part(), l); f != SampleFault::kNone) return f;
  if (s.scans().empty() && s.feedback().empty()) return SampleFault::kSize;
  if (auto f = check_elements(s.robot_id(), s.part(), s.scans(), l); f != SampleFault::kNone) return f;
  return check_elements(s.robot_id(), s.part(), s.feedback(), l);
}
SampleFault check(const gen::ActionBatch& s, const SampleLimits& l) {
  return check_batch(s.robot_id(), s.part(), s.actions(), l);
}
SampleFault check(const gen::TrajectoryBatch& s, const SampleLimits& l) {
  return check_batch(s.robot_id(), s.part(), s.trajectories(), l);
}

const char* to_string(SampleFault f) {
  switch (f) {
    case SampleFault::kNone:
      return "none";
    case SampleFault::kNonFinite:
      return "non-finite value";
    case SampleFault::kEnvId:
      return "env id out of range";
    case SampleFault::kRobotId:
      return "robot id out of range";
    case SampleFault::kStale:
      return "stale (older than the current one)";
    case SampleFault::kFuture:
      return "too far in the future";
    case SampleFault::kSize:
      return "wrong size";
    case SampleFault::kInconsistent:
      return "inconsistent lengths";
    case SampleFault::kValue:
      return "value out of its domain";
    case SampleFault::kSession:
      return "from another simulator session";
    case SampleFault::kCount:
      break;
  }
  return "unknown";
}

const char* to_string(SampleTopic t) {
  switch (t) {
    case SampleTopic::kScan:
      return "scan";
    case SampleTopic::kPose:
      return "pose";
    case SampleTopic::kTrajectory:
      return "trajectory";
    case SampleTopic::kAction:
      return "action";
    case SampleTopic::kFeedback:
      return "feedback";
    case SampleTopic::kPolicy:
      return "policy";
    case SampleTopic::kRollout:
      return "rollout";
    case SampleTopic::kLinks:
      return "links";
    case SampleTopic::kSummary:
      return "episode_summary";
    case SampleTopic::kMapUpdates:
      return "map_updates";
    case SampleTopic::kCount:
      break;
  }
  return "unknown";
}

SampleFault check(const gen::LaserScan& s, const SampleLimits& l) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  // Ranges are metres from the robot: finite and not negative.
  for (float r : s.ranges_m()) {
    if (!std::isfinite(r)) return SampleFault::kNonFinite;
    if (r < 0.0f) return SampleFault::kValue;
  }
  if (!std::isfinite(s.x_m()) || !std::isfinite(s.y_m()) || !std::isfinite(s.theta_rad()))
    return SampleFault::kNonFinite;
  if (!all_finite(s.team_state())) return SampleFault::kNonFinite;
  if (s.tick() > l.max_tick) return SampleFault::kFuture;  // beyond any episode
  return SampleFault::kNone;
}

SampleFault check(const gen::Pose& s, const SampleLimits& l) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  if (!std::isfinite(s.x_m()) || !std::isfinite(s.y_m()) || !std::isfinite(s.theta_rad()))
    return SampleFault::kNonFinite;
  if (s.tick() > l.max_tick) return SampleFault::kFuture;  // beyond any episode
  return SampleFault::kNone;
}

SampleFault check(const gen::Trajectory& s, const SampleLimits& l) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  const size_t n = s.values_m().size();
  if (n > gen::kMaxTrajectoryValues || n % 2 != 0 || (l.trajectory_values > 0 && n != static_cast<size_t>(l.trajectory_values))) {
    return SampleFault::kSize;
  }
  if (!all_finite(s.values_m())) return SampleFault::kNonFinite;
  if (s.tick() > l.max_tick) return SampleFault::kFuture;  // beyond any episode
  if (l.seen_sectors >= 0 && s.seen().empty() != (l.seen_sectors == 0)) return SampleFault::kInconsistent;
  if (!s.seen().empty()) {
    const gen::SeenMemory& m = s.seen()[0];
    if (m.sectors() < 4 || m.sectors() > gen::kMaxSeenSectors || 360 % m.sectors() != 0) return SampleFault::kValue;
    if (l.seen_sectors > 0 && m.sectors() != l.seen_sectors) return SampleFault::kSize;
    if (m.viewpoint_xy().size() % 2 != 0) return SampleFault::kInconsistent;
    const size_t viewpoints = m.viewpoint_xy().size() / 2;
    if (m.opening_xy().size() % 4 != 0) return SampleFault::kInconsistent;
    const size_t no = m.opening_xy().size() / 4;
    if (viewpoints > static_cast<size_t>(l.seen_viewpoints) || no > static_cast<size_t>(l.seen_openings))
      return SampleFault::kSize;
    if (m.viewpoint_ranges().size() != viewpoints * m.sectors()) return SampleFault::kInconsistent;
  }
  return SampleFault::kNone;
}

SampleFault check(const gen::MapUpdates& s, const SampleLimits& l, int scans, std::uint32_t grid_cells) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  if (s.tick() > l.max_tick) return SampleFault::kFuture;  // beyond any episode
  if (s.scans().size() > static_cast<size_t>(scans)) return SampleFault::kSize;
  for (size_t k = 0; k < s.scans().size(); ++k) {
    const gen::MapScan& m = s.scans()[k];
    if (m.tick() > s.tick() || (k > 0 && m.tick() <= s.scans()[k - 1].tick())) return SampleFault::kInconsistent;
    if (!std::isfinite(m.x_m()) || !std::isfinite(m.y_m())) return SampleFault::kNonFinite;
    for (float r : m.ranges_m()) {
      if (!std::isfinite(r)) return SampleFault::kNonFinite;
      if (r < 0.0f) return SampleFault::kValue;
    }
  }
  if (s.keyframe_cells() == 0 && s.keyframe().empty()) return SampleFault::kNone;
  if (s.keyframe_cells() != grid_cells) return SampleFault::kSize;
  if (s.keyframe().size() != (static_cast<size_t>(s.keyframe_cells()) + 3) / 4) return SampleFault::kInconsistent;
  for (size_t i = 0; i < s.keyframe_cells(); ++i) {
    if (((s.keyframe()[i / 4] >> (2 * (i % 4))) & 3u) == 3u) return SampleFault::kValue;
  }
  return SampleFault::kNone;
}

void limit_seen(SampleLimits& l, const config::ExplorationConfig& x) {
  const auto& seen = x.seen();
  l.seen_sectors = seen.viewpoints() > 0 ? seen.sectors() : 0;
  l.seen_viewpoints = seen.broadcast_viewpoints() > 0 ? seen.broadcast_viewpoints() : seen.viewpoints();
  l.seen_openings = seen.openings();
}

SampleFault check(const gen::Action& s, const SampleLimits& l) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  if (s.move() >= 4) return SampleFault::kValue;
  return SampleFault::kNone;
}

SampleFault check(const gen::LinkStats& s, const SampleLimits& l) {
  if (s.robot_id() >= l.robots || s.sender() >= l.robots || s.robot_id() == s.sender()) return SampleFault::kRobotId;
  if (s.let_through() > s.decided() || s.arrived() > s.sent()) return SampleFault::kInconsistent;
  return SampleFault::kNone;
}

SampleFault check(const gen::EpisodeSummary& s, const SampleLimits& l) {
  if (s.env_id() >= l.envs) return SampleFault::kEnvId;
  if (s.path_length_m().size() != static_cast<size_t>(l.robots) ||
      s.missed_deadlines().size() != static_cast<size_t>(l.robots))
    return SampleFault::kSize;
  for (float p : s.path_length_m())
    if (!std::isfinite(p)) return SampleFault::kNonFinite;
  if (!std::isfinite(s.exploration_rate())) return SampleFault::kNonFinite;
  if (s.steps() > l.max_tick) return SampleFault::kFuture;
  return SampleFault::kNone;
}

SampleFault check(const gen::StepFeedback& s, const SampleLimits& l) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  if (!std::isfinite(s.reward()) || !std::isfinite(s.team_exploration_rate())) return SampleFault::kNonFinite;
  if (s.tick() > l.max_tick) return SampleFault::kFuture;  // beyond any episode
  if (s.move() >= 4 && s.move() != 255) return SampleFault::kValue;  // a move, or 255: stayed for want of one
  return SampleFault::kNone;
}

SampleFault check(const gen::PolicyUpdate& s, const SampleLimits& l, const std::vector<int>& sizes, std::size_t core_params,
                  std::size_t points_params) {
  if (s.robot_id() >= l.robots) return SampleFault::kRobotId;
  if (!sizes.empty()) {
    if (s.core_params().size() != core_params || s.points_params().size() != points_params) return SampleFault::kSize;
    if (s.sizes().size() != sizes.size()) return SampleFault::kSize;
    size_t params = 0;
    for (size_t i = 0; i < sizes.size(); ++i) {
      if (s.sizes()[i] != sizes[i]) return SampleFault::kSize;
      if (i > 0) params += static_cast<size_t>(sizes[i - 1] + 1) * static_cast<size_t>(sizes[i]);
    }
    if (s.params().size() != params) return SampleFault::kSize;
  }
  if (!all_finite(s.params()) || !all_finite(s.core_params()) || !all_finite(s.points_params())) return SampleFault::kNonFinite;
  return SampleFault::kNone;
}

SampleFault check(const gen::Rollout& s, const SampleLimits& l, int state_size, int steps, int core_hidden) {
  if (auto f = ids(s.env_id(), s.robot_id(), l); f != SampleFault::kNone) return f;
  if (s.state_size() != state_size || s.steps() != static_cast<std::uint32_t>(steps)) return SampleFault::kSize;
  const size_t n = s.steps(), size = s.state_size();
  if (s.states().size() != n * size || s.actions().size() != n || s.masks().size() != n || s.logprobs().size() != n ||
      s.rewards().size() != n || s.dones().size() != n || s.next_state().size() != size ||
      s.team_states().size() != n * gen::kTeamState || s.starts().size() != n ||
      s.core_h0().size() != static_cast<size_t>(core_hidden)) {
    return SampleFault::kInconsistent;
  }
  for (auto b : s.starts()) {
    if (b > 1) return SampleFault::kValue;
  }
  for (auto a : s.actions()) {
    if (a >= 4) return SampleFault::kValue;
  }
  for (auto d : s.dones()) {
    if (d > 2) return SampleFault::kValue;
  }
  for (auto m : s.masks()) {
    if (m > 15) return SampleFault::kValue;  // a bit per move
  }
  if (!all_finite(s.states()) || !all_finite(s.logprobs()) || !all_finite(s.rewards()) || !all_finite(s.next_state()) ||
      !all_finite(s.team_states()) || !all_finite(s.next_team_state()) || !all_finite(s.core_h0())) {
    return SampleFault::kNonFinite;
  }
  for (float lp : s.logprobs()) {
    if (lp > 0.0f) return SampleFault::kValue;  // a log-probability
  }
  return SampleFault::kNone;
}

SampleFault check_time(std::uint32_t episode, std::uint64_t tick, std::uint32_t now_episode, std::uint64_t now_tick,
                       const SampleLimits& l) {
  if (episode < now_episode || (episode == now_episode && tick < now_tick)) return SampleFault::kStale;
  if (tick > l.max_tick || episode - now_episode > l.max_episodes_ahead)
    return SampleFault::kFuture;  // episode >= now_episode
  return SampleFault::kNone;
}

bool SampleRejects::ok(SampleTopic t, SampleFault f, const std::string& detail) {
  if (f == SampleFault::kNone) return true;
  auto& n = counts_[static_cast<size_t>(t)][static_cast<size_t>(f)];
  if (n++ == 0) {
    std::fprintf(stderr, "%s: dropped a bad %s sample: %s%s%s (further ones of this kind are counted, not logged)\n",
                 who_.c_str(), to_string(t), to_string(f), detail.empty() ? "" : ", ", detail.c_str());
  }
  return false;
}

bool SampleRejects::on_own_topic(SampleTopic t, int robot_id, int topic_robot) {
  if (robot_id == topic_robot) return true;
  return ok(t, SampleFault::kRobotId,
            "robot " + std::to_string(robot_id) + " on robot " + std::to_string(topic_robot) + "'s topic");
}

std::uint64_t SampleRejects::count(SampleTopic t, SampleFault f) const {
  return counts_[static_cast<size_t>(t)][static_cast<size_t>(f)];
}

std::uint64_t SampleRejects::total() const {
  std::uint64_t s = 0;
  for (const auto& row : counts_) {
    for (auto n : row) s += n;
  }
  return s;
}

std::string SampleRejects::summary() const {
  std::string out;
  for (size_t t = 0; t < counts_.size(); ++t) {
    for (size_t f = 0; f < counts_[t].size(); ++f) {
      if (counts_[t][f] == 0) continue;
      if (!out.empty()) out += ", ";
      out += std::string(to_string(static_cast<SampleTopic>(t))) + "/" + to_string(static_cast<SampleFault>(f)) + ": " +
             std::to_string(counts_[t][f]);
    }
  }
  return out;
}

}  // namespace mapless::dds
