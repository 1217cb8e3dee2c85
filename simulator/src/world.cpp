#include "mapless/simulator/world.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "mapless/simulator/bresenham.hpp"
#include "mapless/simulator/reward.hpp"

namespace mapless {

World::World(std::vector<std::shared_ptr<const MapModel>> maps, const config::WorldConfig& world,
             const config::RewardConfig& reward)
    : maps_(std::move(maps)), world_config_(world), reward_config_(reward), num_robots_(world.num_robots()) {
  if (maps_.empty()) throw BuildError("world: no map");
  if (num_robots_ < 1) throw BuildError("world: num_robots must be >= 1");
  size_t max_cells = 0;
  size_t max_ray_cells = 1;
  for (const auto& m : maps_) {
    if (!m) throw BuildError("world: null map");
    if (m->num_reachable() < num_robots_) {
      throw BuildError(m->grid().source + ": " + std::to_string(m->num_reachable()) + " reachable cells for " +
                       std::to_string(num_robots_) + " robots");
    }
    if (std::abs(m->rays().range_m() - world.laser_range_m()) > 1e-9) {
      throw BuildError(m->grid().source + ": map model built for another laser range");
    }
    max_cells = std::max(max_cells, static_cast<size_t>(m->grid().num_cells()));
  }
  for (int b = 0; b < kNumBeams; ++b) max_ray_cells += maps_[0]->rays().offsets(b).size();
  scratch_cells_.reserve(max_ray_cells * static_cast<size_t>(num_robots_));
  stamp_.assign(max_cells, 0);
  explored_.reserve(static_cast<size_t>(
      std::max_element(maps_.begin(), maps_.end(),
                       [](const auto& a, const auto& b) { return a->bitmap_words() < b->bitmap_words(); })
          ->get()
          ->bitmap_words()));
  visited_.assign(static_cast<size_t>(num_robots_), std::vector<std::uint8_t>(max_cells, 0));
  starts_.resize(static_cast<size_t>(num_robots_));
  cells_.resize(static_cast<size_t>(num_robots_));
  targets_.resize(static_cast<size_t>(num_robots_));
  drift_.resize(static_cast<size_t>(num_robots_));
  seen_begin_.resize(static_cast<size_t>(num_robots_));
  seen_end_.resize(static_cast<size_t>(num_robots_));
  seen_slow_.resize(static_cast<size_t>(num_robots_));
  scratch_.resize(static_cast<size_t>(num_robots_));
  views_.resize(static_cast<size_t>(num_robots_));
  cut_.fill(kNoCut);
  cut_beams_.reserve(kNumBeams);
  result_.robots.resize(static_cast<size_t>(num_robots_));
}

const StepResult& World::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  const int map_index =
      maps_.size() > 1 ? static_cast<int>(rng_.uniform_int(static_cast<std::uint32_t>(maps_.size()))) : 0;
  const MapModel& m = *maps_[static_cast<size_t>(map_index)];
  const auto reachable = m.reachable_cells();
  std::vector<Cell>& starts = targets_;  // scratch until begin_episode
  for (int i = 0; i < num_robots_; ++i) {
    Cell c;
    bool taken;
    do {
      const int idx = reachable[rng_.uniform_int(static_cast<std::uint32_t>(reachable.size()))];
      c = {idx % m.grid().width, idx / m.grid().width};
      taken = std::find(starts.begin(), starts.begin() + i, c) != starts.begin() + i;
    } while (taken);
    starts[static_cast<size_t>(i)] = c;
  }
  const std::vector<Cell> chosen(starts.begin(), starts.end());
  begin_episode(seed, map_index, chosen);
  return result_;
}

Status World::reset(std::uint64_t seed, int map_index, std::span<const Cell> starts) {
  if (map_index < 0 || map_index >= num_maps()) {
    return Status::out_of_range("map index " + std::to_string(map_index) + " outside [0, " +
                                std::to_string(num_maps()) + ")");
  }
  if (static_cast<int>(starts.size()) != num_robots_) {
    return Status::invalid_argument(std::to_string(starts.size()) + " start cells for " + std::to_string(num_robots_) +
                                    " robots");
  }
  const MapModel& m = *maps_[static_cast<size_t>(map_index)];
  for (size_t i = 0; i < starts.size(); ++i) {
    const Cell c = starts[i];
    if (!m.grid().in_bounds(c.x, c.y) || !m.is_reachable(m.grid().index(c.x, c.y))) {
      return Status::invalid_argument("start cell (" + std::to_string(c.x) + ", " + std::to_string(c.y) +
                                      ") of robot " + std::to_string(i) + " is not a reachable free cell of " +
                                      m.grid().source);
    }
    if (std::find(starts.begin(), starts.begin() + static_cast<std::ptrdiff_t>(i), c) !=
        starts.begin() + static_cast<std::ptrdiff_t>(i)) {
      return Status::invalid_argument("start cell of robot " + std::to_string(i) + " is taken by another robot");
    }
  }
  rng_.reseed(seed);
  begin_episode(seed, map_index, starts);
  return Status::ok();
}

void World::begin_episode(std::uint64_t /*seed*/, int map_index, std::span<const Cell> starts) {
  map_index_ = map_index;
  const MapModel& m = map();
  explored_.assign(static_cast<size_t>(m.bitmap_words()), 0);
  explored_count_ = 0;
  for (int i = 0; i < num_robots_; ++i) {
    const auto ui = static_cast<size_t>(i);
    starts_[ui] = cells_[ui] = starts[ui];
    drift_[ui] = {};
    std::fill(visited_[ui].begin(), visited_[ui].begin() + m.grid().num_cells(), 0);
    visited_[ui][static_cast<size_t>(m.grid().index(starts[ui].x, starts[ui].y))] = 1;
    RobotStep& r = result_.robots[ui];
    r.reward = 0.0;
    r.collided = false;
    r.new_position = true;
    r.path_length_m = 0.0;
  }
  result_.step = 0;
  update_coverage();
  sense();
  result_.done = result_.success = result_.truncated = false;
}

bool World::line_of_sight(int a, int b) const {
  const GridMap& g = map().grid();
  const Cell p = cells_[static_cast<size_t>(a)], q = cells_[static_cast<size_t>(b)];
  // Walked from the lower endpoint of the pair, so that a to b and b to a are the same line.
  Cell from = p, to = q;
  if (q.x < p.x || (q.x == p.x && q.y < p.y)) std::swap(from, to);
  return for_each_line_cell(to.x - from.x, to.y - from.y, [&](Cell o) {
    const int x = from.x + o.x, y = from.y + o.y;
    return (x == to.x && y == to.y) || g.is_free(x, y);
  });
}

std::uint32_t World::in_sight_mask(int robot) const {
  std::uint32_t mask = 0;
  for (int j = 0; j < num_robots_; ++j) {
    if (line_of_sight(robot, j)) mask |= std::uint32_t{1} << j;
  }
  return mask;
}

bool World::is_explored(Cell c) const {
  const MapModel& m = map();
  if (!m.grid().in_bounds(c.x, c.y)) return false;
  const auto w = static_cast<size_t>(c.y * m.words_per_row() + c.x / 64);
  return (explored_[w] >> (c.x % 64)) & 1u;
}

void World::update_coverage() {
  const MapModel& m = map();
  const GridMap& g = m.grid();
  // Each robot's static scan and coverage, for this step's coverage and senses.
  for (int i = 0; i < num_robots_; ++i) {
    const auto ui = static_cast<size_t>(i);
    views_[ui] = m.cell(g.index(cells_[ui].x, cells_[ui].y), scratch_[ui]);
  }
  const double radius_cells = m.exploration_radius_m() / kCellSizeM;
  const double near2 = radius_cells * radius_cells + 1e-9;
  scratch_cells_.clear();

  // Phase 1: what each robot sees, and how much of it is new against the coverage before the step.
  for (int i = 0; i < num_robots_; ++i) {
    const auto ui = static_cast<size_t>(i);
    const Cell c = cells_[ui];
    bool near_robot = false;
    for (int j = 0; j < num_robots_ && !near_robot; ++j) {
      if (j == i) continue;
      const double dx = cells_[static_cast<size_t>(j)].x - c.x, dy = cells_[static_cast<size_t>(j)].y - c.y;
      near_robot = dx * dx + dy * dy <= near2;
    }
    seen_slow_[ui] = near_robot;
    int fresh = 0;
    if (!near_robot) {
      for (const MaskWord& mw : views_[ui].coverage)
        fresh += std::popcount(mw.bits & ~explored_[static_cast<size_t>(mw.word)]);
    } else {
      // Another robot is close enough to stop rays inside the radius. What the robot sees is its
      // cached coverage less what the others hide: a cell on a beam beyond a robot is hidden
      // unless another beam reaches it before any robot and before the wall.
      epoch_ += 2;  // epoch_ - 1: considered; epoch_: hidden
      seen_begin_[ui] = scratch_cells_.size();
      const auto scan = views_[ui].scan();
      for (int j = 0; j < num_robots_; ++j) {
        if (j == i) continue;
        const Cell o = cells_[static_cast<size_t>(j)];
        for (const auto& cr : m.rays().crossings(o.x - c.x, o.y - c.y)) {
          if (cut_[cr.beam] == kNoCut) cut_beams_.push_back(cr.beam);
          cut_[cr.beam] = std::min(cut_[cr.beam], cr.step);
        }
      }
      const float radius = static_cast<float>(m.exploration_radius_m());
      for (const int b : cut_beams_) {
        const auto offs = m.rays().offsets(b);
        const auto dist = m.rays().distances_m(b);
        for (size_t k = cut_[static_cast<size_t>(b)]; k < offs.size() && dist[k] <= radius; ++k) {
          const int cx = c.x + offs[k].x, cy = c.y + offs[k].y;
          if (!g.is_free(cx, cy)) break;  // the wall ends the beam for every robot
          auto& st = stamp_[static_cast<size_t>(g.index(cx, cy))];
          if (st >= epoch_ - 1) continue;
          st = epoch_ - 1;
          bool visible = false;
          for (const auto& other : m.rays().crossings(offs[k].x, offs[k].y)) {
            if (other.step < cut_[other.beam] && m.rays().distances_m(other.beam)[other.step] < scan[other.beam]) {
              visible = true;
              break;
            }
          }
          if (!visible) st = epoch_;
        }
      }
      for (const int b : cut_beams_) cut_[static_cast<size_t>(b)] = kNoCut;
      cut_beams_.clear();
      for (const MaskWord& mw : views_[ui].coverage) {
        const int row = mw.word / m.words_per_row(), x0 = (mw.word % m.words_per_row()) * 64;
        for (std::uint64_t bits = mw.bits; bits != 0; bits &= bits - 1) {
          const int idx = row * g.width + x0 + std::countr_zero(bits);
          if (stamp_[static_cast<size_t>(idx)] != epoch_) scratch_cells_.push_back(idx);
        }
      }
      seen_end_[ui] = scratch_cells_.size();
      for (size_t k = seen_begin_[ui]; k < seen_end_[ui]; ++k) {
        const int idx = scratch_cells_[k];
        const int x = idx % g.width, y = idx / g.width;
        fresh += !((explored_[static_cast<size_t>(y * m.words_per_row() + x / 64)] >> (x % 64)) & 1u);
      }
    }
    result_.robots[ui].new_cells = fresh;
  }

  // Phase 2: add everything seen to the team's coverage.
  int team_new = 0;
  for (int i = 0; i < num_robots_; ++i) {
    const auto ui = static_cast<size_t>(i);
    if (!seen_slow_[ui]) {
      for (const MaskWord& mw : views_[ui].coverage) {
        auto& word = explored_[static_cast<size_t>(mw.word)];
        team_new += std::popcount(mw.bits & ~word);
        word |= mw.bits;
      }
    } else {
      for (size_t k = seen_begin_[ui]; k < seen_end_[ui]; ++k) {
        const int idx = scratch_cells_[k];
        const int x = idx % g.width, y = idx / g.width;
        auto& word = explored_[static_cast<size_t>(y * m.words_per_row() + x / 64)];
        const std::uint64_t bit = std::uint64_t{1} << (x % 64);
        team_new += (word & bit) == 0;
        word |= bit;
      }
    }
  }
  explored_count_ += team_new;
  result_.team_new_cells = team_new;
  result_.team_exploration_rate = static_cast<double>(explored_count_) / m.num_reachable();
}

void World::sense() {
  const MapModel& m = map();
  const auto range = static_cast<float>(world_config_.laser_range_m());
  const double noise = world_config_.range_noise_std_m();
  const double dropout = world_config_.beam_dropout();
  const Cell origin = starts_[0];
  for (int i = 0; i < num_robots_; ++i) {
    RobotStep& r = result_.robots[static_cast<size_t>(i)];
    const Cell c = cells_[static_cast<size_t>(i)];
    r.cell = c;
    const Pose& d = drift_[static_cast<size_t>(i)];
    r.pose = {(c.x - origin.x) * kCellSizeM + d.x_m, (c.y - origin.y) * kCellSizeM + d.y_m, 0.0};
    const auto scan = views_[static_cast<size_t>(i)].scan();
    std::copy(scan.begin(), scan.end(), r.scan.begin());
    for (int j = 0; j < num_robots_; ++j) {
      if (j == i) continue;
      const Cell o = cells_[static_cast<size_t>(j)];
      for (const auto& crossing : m.rays().crossings(o.x - c.x, o.y - c.y)) {
        const float to_robot_m = m.rays().distances_m(crossing.beam)[crossing.step];
        if (to_robot_m < r.scan[crossing.beam]) r.scan[crossing.beam] = to_robot_m;
      }
    }
    if (noise > 0.0 || dropout > 0.0) {
      for (float& v : r.scan) {
        if (dropout > 0.0 && rng_.bernoulli(dropout)) {
          v = range;
        } else if (noise > 0.0) {
          v = std::clamp(static_cast<float>(v + noise * rng_.normal()), 0.0f, range);
        }
      }
    }
  }
}

Status World::step(std::span<const Action> actions) {
  if (result_.done) return Status::failed_precondition("episode is over; call reset()");
  if (static_cast<int>(actions.size()) != num_robots_) {
    return Status::invalid_argument(std::to_string(actions.size()) + " actions for " + std::to_string(num_robots_) +
                                    " robots");
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (static_cast<int>(actions[i]) >= kNumActions && actions[i] != Action::kStay) {
      return Status::invalid_argument("action " + std::to_string(static_cast<int>(actions[i])) + " of robot " +
                                      std::to_string(i) + " is outside [0, 4) and is not stay (255)");
    }
  }
  const GridMap& g = map().grid();
  ++result_.step;

  // Moves are decided on the cells before the step, so the outcome does not depend on robot order:
  // a robot collides if its target is blocked, is another robot's current cell (this covers
  // swaps), or is another robot's target.
  for (int i = 0; i < num_robots_; ++i) {
    const Action act = actions[static_cast<size_t>(i)];
    const Cell c = cells_[static_cast<size_t>(i)];
    if (act == Action::kStay) {
      targets_[static_cast<size_t>(i)] = c;
      continue;
    }
    const auto a = static_cast<int>(act);
    targets_[static_cast<size_t>(i)] = {c.x + kActionDx[a], c.y + kActionDy[a]};
  }
  bool any_collided = false;
  for (int i = 0; i < num_robots_; ++i) {
    const Cell t = targets_[static_cast<size_t>(i)];
    if (actions[static_cast<size_t>(i)] == Action::kStay) {
      // Staying is not a move: it cannot collide, but another robot moving here does (its target
      // is this robot's current cell).
      result_.robots[static_cast<size_t>(i)].collided = false;
      result_.robots[static_cast<size_t>(i)].hit_robot = false;
      continue;
    }
    const bool wall = !g.is_free(t.x, t.y);
    bool hit = wall;
    for (int j = 0; j < num_robots_ && !hit; ++j) {
      if (j != i) hit = t == cells_[static_cast<size_t>(j)] || t == targets_[static_cast<size_t>(j)];
    }
    result_.robots[static_cast<size_t>(i)].collided = hit;
    result_.robots[static_cast<size_t>(i)].hit_robot = hit && !wall;
    any_collided = any_collided || hit;
  }
  bool path_exhausted = false;
  for (int i = 0; i < num_robots_; ++i) {
    const auto ui = static_cast<size_t>(i);
    RobotStep& r = result_.robots[ui];
    r.new_position = false;
    if (r.collided || actions[ui] == Action::kStay) continue;
    cells_[ui] = targets_[ui];
    r.path_length_m += kCellSizeM;
    if (world_config_.pose_drift_std_m() > 0.0) {
      // A random walk per move of kCellSizeM: variance drift^2 per metre, per axis.
      const double s = world_config_.pose_drift_std_m() * std::sqrt(kCellSizeM);
      drift_[ui].x_m += s * rng_.normal();
      drift_[ui].y_m += s * rng_.normal();
    }
    auto& v = visited_[ui][static_cast<size_t>(g.index(cells_[ui].x, cells_[ui].y))];
    r.new_position = v == 0;
    v = 1;
    if (world_config_.max_path_m() > 0.0 && r.path_length_m >= world_config_.max_path_m() - 1e-9) path_exhausted = true;
  }
  update_coverage();
  sense();

  const int reachable = map().num_reachable();
  result_.success = explored_count_ >= world_config_.success_rate() * reachable - 1e-9;
  const bool out_of_steps = result_.step >= world_config_.max_episode_steps();
  result_.done = any_collided || result_.success || out_of_steps || path_exhausted;
  result_.truncated = result_.done && !any_collided && !result_.success;

  int sum_new = 0;
  for (const auto& r : result_.robots) sum_new += r.new_cells;
  for (int i = 0; i < num_robots_; ++i) {
    RobotStep& r = result_.robots[static_cast<size_t>(i)];
    RewardFacts f;
    f.collided = r.collided;
    f.success = result_.success;
    f.out_of_steps = out_of_steps;
    f.new_position = r.new_position;
    f.moved_m = r.collided || actions[static_cast<size_t>(i)] == Action::kStay ? 0.0 : kCellSizeM;
    if (r.new_position) {
      // No robot enters a cell another enters at the same step, so the others' visits are older.
      const auto cell = static_cast<size_t>(g.index(cells_[static_cast<size_t>(i)].x, cells_[static_cast<size_t>(i)].y));
      for (int j = 0; j < num_robots_ && !f.on_teammate_path; ++j) f.on_teammate_path = j != i && visited_[static_cast<size_t>(j)][cell] != 0;
    }
    f.own_new_cells = r.new_cells;
    f.team_new_cells = result_.team_new_cells;
    f.sum_new_cells = sum_new;
    r.reward = compute_reward(reward_config_, f);
  }
  return Status::ok();
}

void team_state_features(const World& world, int robot, std::span<float> out) {
  const StepResult& res = world.last();
  const int n = world.num_robots();
  const Cell me = world.cell(robot);
  double nearest_m = n > 1 ? std::numeric_limits<double>::infinity() : 0.0, sum_m = 0.0;
  for (int j = 0; j < n; ++j) {
    if (j == robot) continue;
    const Cell c = world.cell(j);
    const double d = std::hypot(c.x - me.x, c.y - me.y) * kCellSizeM;
    nearest_m = std::min(nearest_m, d);
    sum_m += d;
  }
  const int max_steps = world.world_config().max_episode_steps();
  out[0] = static_cast<float>(res.team_exploration_rate);
  out[1] = max_steps > 0 ? static_cast<float>(res.step) / static_cast<float>(max_steps) : 0.0f;
  out[2] = static_cast<float>(n) / 16.0f;
  out[3] = static_cast<float>(nearest_m / 10.0);
  out[4] = n > 1 ? static_cast<float>(sum_m / (n - 1) / 10.0) : 0.0f;
}

}  // namespace mapless
