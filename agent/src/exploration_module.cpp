#include "mapless/agent/exploration_module.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mapless/common/config.hpp"
#include "mapless/common/status.hpp"

namespace mapless {

ExplorationModule::ExplorationModule(const config::ExplorationConfig& config, int num_robots, int robot_index,
                                     bool listen, bool others_when_alone)
    : encoder_(config.zones()),
      trajectory_(config.trajectory_points(), config.trajectory_method()),
      num_robots_(num_robots),
      robot_index_(robot_index),
      others_points_(others_points(config)),
      listen_(listen && (num_robots > 1 || others_when_alone)),
      egocentric_(config.trajectory_frame() == config::TRAJECTORY_FRAME_EGOCENTRIC),
      mask_moves_(config.mask_collision_moves()),
      mask_teammates_(config.mask_teammate_moves()),
      range_sectors_(config.range_sectors()),
      sector_range_m_(static_cast<float>(config.sector_range_m())),
      teammate_positions_(listen_ ? config.teammate_positions() : 0) {
  if (num_robots < 1) throw BuildError("exploration module: num_robots must be >= 1");
  if (range_sectors_ < 0 || range_sectors_ > kNumBeams || (range_sectors_ > 0 && kNumBeams % range_sectors_ != 0) ||
      !(sector_range_m_ > 0.0f)) {
    throw BuildError("exploration module: range_sectors " + std::to_string(range_sectors_) +
                     " must be 0 or divide 360, and sector_range_m must be > 0");
  }
  if (teammate_positions_ < 0 || teammate_positions_ > 7) {
    throw BuildError("exploration module: teammate_positions " + std::to_string(teammate_positions_) + " outside [0, 7]");
  }
  if (robot_index < 0 || robot_index >= num_robots) {
    throw BuildError("exploration module: robot index " + std::to_string(robot_index) + " outside [0, " +
                     std::to_string(num_robots) + ")");
  }
  received_.assign(static_cast<size_t>(num_robots), std::vector<float>(2 * static_cast<size_t>(config.trajectory_points()), 0.0f));
  heard_.assign(static_cast<size_t>(num_robots), false);
  others_view_.reserve(static_cast<size_t>(num_robots));
  nearest_.reserve(static_cast<size_t>(num_robots));
  const size_t most_points = static_cast<size_t>(num_robots) * static_cast<size_t>(config.trajectory_points());
  merge_scratch_.points.reserve(most_points);
  merge_scratch_.table.reserve(std::max<size_t>(16, 4 * most_points));
  state_.assign(static_cast<size_t>(mapless::state_size(config.trajectory_points(), others_points_, listen_ ? 2 : 1,
                                                                 range_sectors_, teammate_positions_)),
                0.0f);
}

void ExplorationModule::reset(std::span<const float, kNumBeams> scan, const Pose& pose, std::uint64_t seed) {
  rng_.reseed(seed);
  zones_ = encoder_.encode(scan);
  encode_sectors(scan, sector_range_m_, std::span<float>(sectors_.data(), static_cast<size_t>(range_sectors_)));
  trajectory_.reset({static_cast<float>(pose.x_m), static_cast<float>(pose.y_m)});
  if (seen_) {
    seen_->reset();
    seen_->observe(scan, {static_cast<float>(pose.x_m), static_cast<float>(pose.y_m)});
  }
  for (auto& r : received_) std::fill(r.begin(), r.end(), 0.0f);
  std::fill(heard_.begin(), heard_.end(), false);
}

void ExplorationModule::step(std::span<const float, kNumBeams> scan, const Pose& pose) {
  zones_ = encoder_.encode(scan);
  encode_sectors(scan, sector_range_m_, std::span<float>(sectors_.data(), static_cast<size_t>(range_sectors_)));
  trajectory_.push({static_cast<float>(pose.x_m), static_cast<float>(pose.y_m)}, rng_);
  if (seen_) seen_->observe(scan, {static_cast<float>(pose.x_m), static_cast<float>(pose.y_m)});
}

void ExplorationModule::receive(int robot, std::span<const float> message) {
  if (robot < 0 || robot >= num_robots_ || robot == robot_index_) return;
  auto& r = received_[static_cast<size_t>(robot)];
  std::fill(r.begin(), r.end(), 0.0f);
  const auto trajectory = message.first(std::min(message.size(), static_cast<size_t>(trajectory_.capacity()) * 2));
  std::copy(trajectory.begin(), trajectory.end(), r.begin());
  heard_[static_cast<size_t>(robot)] = true;
  if (seen_ && message.size() > trajectory.size()) {
    if (!seen_->merge(message.subspan(trajectory.size()))) ++rejected_;
  }
}

void ExplorationModule::enable_seen_memory(const config::SeenConfig& config, double radius_m) {
  if (config.state_openings() < 0 || config.state_openings() > config.openings() || config.state_viewpoints() < 0 ||
      config.state_viewpoints() > std::min(config.viewpoints(), kMaxStateViewpoints)) {
    throw BuildError("exploration module: seen.state_openings " + std::to_string(config.state_openings()) + " outside [0, " +
                     std::to_string(config.openings()) + "] or seen.state_viewpoints " + std::to_string(config.state_viewpoints()) +
                     " outside [0, " + std::to_string(std::min(config.viewpoints(), kMaxStateViewpoints)) + "]");
  }
  seen_.emplace(config, radius_m);
  state_.resize(state_.size() - 2 * static_cast<size_t>(state_openings_ + state_viewpoints_) +
                2 * static_cast<size_t>(config.state_openings() + config.state_viewpoints()));
  state_openings_ = config.state_openings();
  state_viewpoints_ = config.state_viewpoints();
  by_distance_.reserve(static_cast<size_t>(std::max(config.openings(), config.viewpoints())));
  message_.assign(2 * static_cast<size_t>(trajectory_.capacity()) + static_cast<size_t>(seen_->message_size()), 0.0f);
}

std::span<const float> ExplorationModule::message() {
  const auto own = trajectory_.values();
  if (!seen_) return own;
  std::copy(own.begin(), own.end(), message_.begin());
  seen_->write_message(std::span<float>(message_).subspan(own.size()));
  return message_;
}

std::span<const float> ExplorationModule::state() {
  for (int z = 0; z < kNumZones; ++z) state_[static_cast<size_t>(z)] = static_cast<float>(zones_[static_cast<size_t>(z)]);
  const auto own = trajectory_.values();
  std::copy(own.begin(), own.end(), state_.begin() + kNumZones);
  const Point2 here = trajectory_.point(0);
  if (egocentric_) {
    for (int i = 0; i < trajectory_.capacity(); ++i) {
      if (!trajectory_.filled(i)) continue;
      state_[kNumZones + 2 * static_cast<size_t>(i)] -= here.x;
      state_[kNumZones + 2 * static_cast<size_t>(i) + 1] -= here.y;
    }
  }
  if (listen_) {
    others_view_.clear();
    for (int j = 0; j < num_robots_; ++j) {
      if (j == robot_index_) continue;
      // With two robots the other's vector goes in as is (zeros until heard from).
      if (heard_[static_cast<size_t>(j)] || num_robots_ == 2) others_view_.emplace_back(received_[static_cast<size_t>(j)]);
    }
    const std::span<float> out(state_.data() + kNumZones + own.size(), 2 * static_cast<size_t>(others_points_));
    merge_others(others_view_, others_points_, rng_, out, merge_scratch_);
    if (egocentric_) {
      // Received points carry no fill marks: exact zeros are the empty slots.
      for (size_t i = 0; i + 1 < out.size(); i += 2) {
        if (out[i] == 0.0f && out[i + 1] == 0.0f) continue;
        out[i] -= here.x;
        out[i + 1] -= here.y;
      }
    }
  }
  const auto memory = state_.end() - 2 * (state_openings_ + state_viewpoints_);
  const auto mates = memory - 2 * teammate_positions_;
  std::copy_n(sectors_.begin(), range_sectors_, mates - range_sectors_);
  if (teammate_positions_ > 0) {
    // Nearest first; equally near ones by robot index, so that the order never depends on timing.
    nearest_.clear();
    for (int j = 0; j < num_robots_; ++j) {
      if (j == robot_index_ || !heard_[static_cast<size_t>(j)]) continue;
      const auto& v = received_[static_cast<size_t>(j)];
      const float dx = v[0] - here.x, dy = v[1] - here.y;
      nearest_.emplace_back(dx * dx + dy * dy, j);
    }
    std::sort(nearest_.begin(), nearest_.end());
    std::fill(mates, memory, 0.0f);
    const size_t n = std::min(nearest_.size(), static_cast<size_t>(teammate_positions_));
    for (size_t i = 0; i < n; ++i) {
      const auto& v = received_[static_cast<size_t>(nearest_[i].second)];
      mates[static_cast<std::ptrdiff_t>(2 * i)] = egocentric_ ? v[0] - here.x : v[0];
      mates[static_cast<std::ptrdiff_t>(2 * i + 1)] = egocentric_ ? v[1] - here.y : v[1];
    }
  }
  if (seen_) write_memory_points(std::span<float>(state_).last(2 * static_cast<size_t>(state_openings_ + state_viewpoints_)), here);
  return state_;
}

void ExplorationModule::write_memory_points(std::span<float> out, Point2 here) {
  std::fill(out.begin(), out.end(), 0.0f);
  // The nearest `count` of `n` points, nearest first; equally near ones by index, so that the
  // order never depends on anything but the memory.
  const auto nearest = [&](int n, int count, auto point_of, std::span<float> dst) {
    by_distance_.clear();
    for (int i = 0; i < n; ++i) {
      const Point2 p = point_of(i);
      by_distance_.emplace_back((p.x - here.x) * (p.x - here.x) + (p.y - here.y) * (p.y - here.y), i);
    }
    const size_t m = std::min(by_distance_.size(), static_cast<size_t>(count));
    // The pairs are all distinct, so selecting then sorting gives the order a full sort would.
    const auto end = by_distance_.begin() + static_cast<std::ptrdiff_t>(m);
    if (m < by_distance_.size()) std::nth_element(by_distance_.begin(), end, by_distance_.end());
    std::sort(by_distance_.begin(), end);
    for (size_t k = 0; k < m; ++k) {
      const Point2 p = point_of(by_distance_[k].second);
      dst[2 * k] = egocentric_ ? p.x - here.x : p.x;
      dst[2 * k + 1] = egocentric_ ? p.y - here.y : p.y;
    }
  };
  const auto openings = seen_->openings();
  nearest(static_cast<int>(openings.size()), state_openings_,
          [&](int i) { return openings[static_cast<size_t>(i)].position; }, out.first(2 * static_cast<size_t>(state_openings_)));
  nearest(seen_->viewpoint_count(), state_viewpoints_, [&](int i) { return seen_->viewpoint(i); },
          out.subspan(2 * static_cast<size_t>(state_openings_)));
}

std::uint8_t ExplorationModule::action_mask() const {
  const std::uint8_t allowed = mask_moves_ ? allowed_moves(zones_) : std::uint8_t{0xF};
  if (!mask_teammates_) return allowed;
  const auto clear = static_cast<std::uint8_t>(allowed & teammate_clear_moves());
  return clear ? clear : allowed;
}

std::uint8_t ExplorationModule::teammate_clear_moves() const {
  const Point2 here = trajectory_.point(0);
  std::uint8_t clear = 0xF;
  for (int a = 0; a < kNumActions; ++a) {
    const float tx = here.x + static_cast<float>(kActionDx[a] * kCellSizeM);
    const float ty = here.y + static_cast<float>(kActionDy[a] * kCellSizeM);
    for (int j = 0; j < num_robots_; ++j) {
      if (j == robot_index_ || !heard_[static_cast<size_t>(j)]) continue;
      const auto& v = received_[static_cast<size_t>(j)];
      // Within one cell (4-connected) of the teammate: its cell or one it can step into now.
      // Cells are 0.2 m apart; 0.3 m leaves room for rounding and small pose drift.
      if (std::abs(tx - v[0]) + std::abs(ty - v[1]) < 1.5f * static_cast<float>(kCellSizeM)) {
        clear = static_cast<std::uint8_t>(clear & ~(1u << a));
        break;
      }
    }
  }
  return clear;
}

int robot_state_size(const config::Experiment& experiment, int robot, int num_robots) {
  const bool others = robot_config(experiment, robot).listen() && (num_robots > 1 || experiment.team().share_policy());
  const auto& x = experiment.exploration();
  const int memory = x.seen().viewpoints() > 0 ? x.seen().state_openings() + x.seen().state_viewpoints() : 0;
  return state_size(x.trajectory_points(), others_points(x), others ? 2 : 1, x.range_sectors(),
                    others ? x.teammate_positions() : 0, memory);
}

std::vector<PointSet> robot_point_sets(const config::Experiment& experiment, int robot, int num_robots) {
  const bool others = robot_config(experiment, robot).listen() && (num_robots > 1 || experiment.team().share_policy());
  const auto& x = experiment.exploration();
  std::vector<PointSet> sets{{kNumZones, x.trajectory_points()}};
  if (others) sets.push_back({kNumZones + 2 * x.trajectory_points(), others_points(x)});
  if (x.seen().viewpoints() > 0) {
    const auto& m = x.seen();
    int at = robot_state_size(experiment, robot, num_robots) - 2 * (m.state_openings() + m.state_viewpoints());
    if (m.state_openings() > 0) sets.push_back({at, m.state_openings()});
    at += 2 * m.state_openings();
    if (m.state_viewpoints() > 0) sets.push_back({at, m.state_viewpoints()});
  }
  return sets;
}

std::uint8_t allowed_moves(const Zones& zones) {
  std::uint8_t allowed = 0;
  for (int a = 0; a < kNumActions; ++a) {
    if (zones[static_cast<size_t>(kActionZone[a])] != ZoneStatus::kCollision) allowed |= static_cast<std::uint8_t>(1u << a);
  }
  return allowed ? allowed : std::uint8_t{0xF};
}

Action random_walk_action(const Zones& zones, Rng& rng, std::uint8_t clear) {
  std::array<Action, kNumActions> open{}, open_and_clear{};
  std::uint32_t n = 0, m = 0;
  for (int a = 0; a < kNumActions; ++a) {
    if (zones[static_cast<size_t>(kActionZone[a])] == ZoneStatus::kCollision) continue;
    open[n++] = static_cast<Action>(a);
    if ((clear >> a) & 1u) open_and_clear[m++] = static_cast<Action>(a);
  }
  if (m > 0) return open_and_clear[rng.uniform_int(m)];
  if (n == 0) return static_cast<Action>(rng.uniform_int(kNumActions));
  return open[rng.uniform_int(n)];
}

}  // namespace mapless
