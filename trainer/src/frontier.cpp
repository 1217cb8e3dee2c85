#include "mapless/trainer/frontier.hpp"

#include <algorithm>
#include <cmath>

#include "mapless/agent/zones.hpp"

namespace mapless {

FrontierPlanner::FrontierPlanner(int width, int height, double laser_range_m, double known_radius_m, int robots,
                                 std::uint64_t seed, FrontierAssignment assignment)
    : width_(width),
      height_(height),
      rays_(laser_range_m),
      known_radius_m_(static_cast<float>(known_radius_m)),
      rng_(seed),
      grid_(static_cast<size_t>(width * height), kUnknown),
      evidence_(static_cast<size_t>(width * height), 0),
      parent_(static_cast<size_t>(width * height), -1),
      claimed_(static_cast<size_t>(robots), -1),
      seen_(static_cast<size_t>(width * height), 0),
      assignment_(assignment) {
  queue_.reserve(static_cast<size_t>(width * height));
}

void FrontierPlanner::reset() {
  std::fill(grid_.begin(), grid_.end(), kUnknown);
  std::fill(evidence_.begin(), evidence_.end(), std::int8_t{0});
  origin_known_ = false;
}

Cell FrontierPlanner::believed_cell(const RobotStep& robot) const {
  // The planner localises by the pose it is given, as the agents do; with pose drift its map and
  // its moves are those of a robot that thinks it is elsewhere.
  const int x = origin_.x + static_cast<int>(std::lround(robot.pose.x_m / kCellSizeM));
  const int y = origin_.y + static_cast<int>(std::lround(robot.pose.y_m / kCellSizeM));
  return {std::clamp(x, 0, width_ - 1), std::clamp(y, 0, height_ - 1)};
}

void FrontierPlanner::mark(int i, int evidence) {
  auto& e = evidence_[static_cast<size_t>(i)];
  e = static_cast<std::int8_t>(std::clamp(e + evidence, -kEvidenceMax, kEvidenceMax));
  grid_[static_cast<size_t>(i)] = e > 0 ? kOccupied : kFree;
}

void FrontierPlanner::integrate(const RobotStep& robot, Cell c) {
  // An occupancy grid by evidence, as a frontier explorer on a real laser keeps one: a beam's end
  // adds kHitEvidence to its cell, each cell it crossed loses 1; a cell is occupied while its
  // evidence is positive. A noisy or dropped beam that seems to pass a wall clears it by 1 only,
  // while the beams that hit it keep it occupied; the cells within kHitMarginM before a hit are
  // left alone (the hit may be short). Another robot stops beams too: its cell is cleared by the
  // beams that cross it once it has moved on.
  mark(index(c.x, c.y), -kEvidenceMax);
  for (int b = 0; b < kNumBeams; ++b) {
    const float range = robot.scan[static_cast<size_t>(b)];
    // A reading within kHitMarginM of the maximum is no hit: noise pulls "nothing there" below it.
    const bool hit = range < static_cast<float>(rays_.range_m()) - kHitMarginM;
    const auto offs = rays_.offsets(b);
    const auto dist = rays_.distances_m(b);
    for (size_t k = 0; k < offs.size(); ++k) {
      const int x = c.x + offs[k].x, y = c.y + offs[k].y;
      if (!in(x, y)) break;
      if (hit && dist[k] >= range - 1e-4f) {
        mark(index(x, y), kHitEvidence);
        break;
      }
      if (dist[k] > known_radius_m_) break;
      if (hit && dist[k] >= range - kHitMarginM) continue;
      mark(index(x, y), -1);
    }
  }
}

bool FrontierPlanner::is_frontier(int i) const {
  if (grid_[static_cast<size_t>(i)] != kFree) return false;
  const int x = i % width_, y = i / width_;
  for (int a = 0; a < kNumActions; ++a) {
    const int nx = x + kActionDx[a], ny = y + kActionDy[a];
    if (in(nx, ny) && grid_[static_cast<size_t>(index(nx, ny))] == kUnknown) return true;
  }
  return false;
}

std::uint8_t FrontierPlanner::block_teammates(int r, int start, const HeardPositions* heard) {
  const int n = static_cast<int>(believed_.size());
  std::uint8_t clear = 0xF;  // the moves that keep out of what robot r heard of its teammates
  if (heard == nullptr) {
    for (int o = 0; o < n; ++o) {
      if (o != r) seen_[static_cast<size_t>(index(believed_[static_cast<size_t>(o)].x, believed_[static_cast<size_t>(o)].y))] = epoch_;
    }
    return clear;
  }
  for (const Pose& p : (*heard)[static_cast<size_t>(r)]) {
    const int hx = origin_.x + static_cast<int>(std::lround(p.x_m / kCellSizeM));
    const int hy = origin_.y + static_cast<int>(std::lround(p.y_m / kCellSizeM));
    for (int a = -1; a < kNumActions; ++a) {
      const int x = hx + (a < 0 ? 0 : kActionDx[static_cast<size_t>(a)]);
      const int y = hy + (a < 0 ? 0 : kActionDy[static_cast<size_t>(a)]);
      if (in(x, y) && index(x, y) != start) seen_[static_cast<size_t>(index(x, y))] = epoch_;
    }
  }
  const int cx = start % width_, cy = start / width_;
  for (int a = 0; a < kNumActions; ++a) {
    const int x = cx + kActionDx[static_cast<size_t>(a)], y = cy + kActionDy[static_cast<size_t>(a)];
    if (in(x, y) && seen_[static_cast<size_t>(index(x, y))] == epoch_) clear = static_cast<std::uint8_t>(clear & ~(1u << a));
  }
  return clear;
}

void FrontierPlanner::act(const StepResult& state, std::span<Action> actions, const HeardPositions* heard) {
  const int n = static_cast<int>(state.robots.size());
  if (!origin_known_) {
    // The team frame's origin: robot 0's cell at the start, where its pose is 0 (no drift yet).
    const RobotStep& r0 = state.robots.front();
    origin_ = {r0.cell.x - static_cast<int>(std::lround(r0.pose.x_m / kCellSizeM)),
               r0.cell.y - static_cast<int>(std::lround(r0.pose.y_m / kCellSizeM))};
    origin_known_ = true;
  }
  believed_.resize(static_cast<size_t>(n));
  for (int r = 0; r < n; ++r) believed_[static_cast<size_t>(r)] = believed_cell(state.robots[static_cast<size_t>(r)]);
  for (int r = 0; r < n; ++r) integrate(state.robots[static_cast<size_t>(r)], believed_[static_cast<size_t>(r)]);
  for (const Cell& b : believed_) mark(index(b.x, b.y), -kEvidenceMax);
  if (assignment_ != FrontierAssignment::kNearest) return act_coordinated(state, actions, heard);
  std::fill(claimed_.begin(), claimed_.end(), -1);
  for (int r = 0; r < n; ++r) {
    const Cell c = believed_[static_cast<size_t>(r)];
    const int start = index(c.x, c.y);
    // Breadth-first search through known free cells, around the other robots.
    ++epoch_;
    queue_.clear();
    queue_.push_back(start);
    seen_[static_cast<size_t>(start)] = epoch_;
    parent_[static_cast<size_t>(start)] = -1;
    const std::uint8_t clear = block_teammates(r, start, heard);
    int goal = -1;
    for (size_t q = 0; q < queue_.size() && goal < 0; ++q) {
      const int i = queue_[q];
      if (i != start && is_frontier(i)) {
        bool taken = false;
        for (int o = 0; o < r; ++o) {
          const int t = claimed_[static_cast<size_t>(o)];
          if (t < 0) continue;
          const int dx = t % width_ - i % width_, dy = t / width_ - i / width_;
          taken = taken || dx * dx + dy * dy <= 25;  // within 1 m of a frontier another robot took
        }
        if (!taken) {
          goal = i;
          break;
        }
      }
      const int x = i % width_, y = i / width_;
      for (int a = 0; a < kNumActions; ++a) {
        const int nx = x + kActionDx[a], ny = y + kActionDy[a];
        if (!in(nx, ny)) continue;
        const int ni = index(nx, ny);
        if (seen_[static_cast<size_t>(ni)] == epoch_ || grid_[static_cast<size_t>(ni)] != kFree) continue;
        seen_[static_cast<size_t>(ni)] = epoch_;
        parent_[static_cast<size_t>(ni)] = i;
        queue_.push_back(ni);
      }
    }
    claimed_[static_cast<size_t>(r)] = goal;
    if (goal < 0) {
      // Nothing left to reach: a move that does not hit anything the scan shows.
      const ZoneEncoder enc(config::ZoneConfig{});
      actions[static_cast<size_t>(r)] = random_walk_action(enc.encode(state.robots[static_cast<size_t>(r)].scan), rng_, clear);
      continue;
    }
    int step = goal;
    while (parent_[static_cast<size_t>(step)] != start) step = parent_[static_cast<size_t>(step)];
    const int dx = step % width_ - c.x, dy = step / width_ - c.y;
    for (int a = 0; a < kNumActions; ++a) {
      if (kActionDx[a] == dx && kActionDy[a] == dy) actions[static_cast<size_t>(r)] = static_cast<Action>(a);
    }
  }
}

void FrontierPlanner::act_coordinated(const StepResult& state, std::span<Action> actions, const HeardPositions* heard) {
  const int n = static_cast<int>(state.robots.size());
  const auto cells = static_cast<size_t>(width_ * height_);
  distance_.assign(cells * static_cast<size_t>(n), -1);
  parents_.resize(cells * static_cast<size_t>(n));
  clear_.assign(static_cast<size_t>(n), 0xF);
  // A full breadth-first search from each robot through known free cells, around its teammates.
  for (int r = 0; r < n; ++r) {
    int* dist = &distance_[cells * static_cast<size_t>(r)];
    int* parent = &parents_[cells * static_cast<size_t>(r)];
    const Cell c = believed_[static_cast<size_t>(r)];
    const int start = index(c.x, c.y);
    ++epoch_;
    queue_.clear();
    queue_.push_back(start);
    seen_[static_cast<size_t>(start)] = epoch_;
    parent[start] = -1;
    dist[start] = 0;
    clear_[static_cast<size_t>(r)] = block_teammates(r, start, heard);
    for (size_t q = 0; q < queue_.size(); ++q) {
      const int i = queue_[q], x = i % width_, y = i / width_;
      for (int a = 0; a < kNumActions; ++a) {
        const int nx = x + kActionDx[static_cast<size_t>(a)], ny = y + kActionDy[static_cast<size_t>(a)];
        if (!in(nx, ny)) continue;
        const int ni = index(nx, ny);
        if (seen_[static_cast<size_t>(ni)] == epoch_ || grid_[static_cast<size_t>(ni)] != kFree) continue;
        seen_[static_cast<size_t>(ni)] = epoch_;
        parent[ni] = i;
        dist[ni] = dist[i] + 1;
        queue_.push_back(ni);
      }
    }
  }
  frontiers_.clear();
  for (int i = 0; i < width_ * height_; ++i) {
    if (is_frontier(i)) frontiers_.push_back(i);
  }
  const auto d = [&](int r, int f) { return distance_[cells * static_cast<size_t>(r) + static_cast<size_t>(f)]; };
  goals_.assign(static_cast<size_t>(n), -1);
  if (assignment_ == FrontierAssignment::kMinPos) {
    for (int r = 0; r < n; ++r) {
      int best_rank = n, best_distance = 0;
      for (const int f : frontiers_) {
        const int mine = d(r, f);
        if (mine <= 0) continue;  // unreachable, or where it stands
        int rank = 0;
        for (int o = 0; o < n; ++o) {
          const int theirs = d(o, f);
          if (o != r && theirs >= 0 && (theirs < mine || (theirs == mine && o < r))) ++rank;
        }
        if (rank < best_rank || (rank == best_rank && mine < best_distance)) {
          best_rank = rank;
          best_distance = mine;
          goals_[static_cast<size_t>(r)] = f;
        }
      }
    }
  } else {
    utility_.assign(frontiers_.size(), 1.0);
    const double range_cells = rays_.range_m() / kCellSizeM;
    for (int assigned = 0; assigned < n; ++assigned) {
      int best_r = -1;
      size_t best_k = 0;
      double best = -1e300;
      for (int r = 0; r < n; ++r) {
        if (goals_[static_cast<size_t>(r)] >= 0) continue;
        for (size_t k = 0; k < frontiers_.size(); ++k) {
          const int dist = d(r, frontiers_[k]);
          if (dist <= 0) continue;
          const double value = utility_[k] - dist / range_cells;
          if (value > best) {
            best = value;
            best_r = r;
            best_k = k;
          }
        }
      }
      if (best_r < 0) break;
      const int g = frontiers_[best_k];
      goals_[static_cast<size_t>(best_r)] = g;
      for (size_t k = 0; k < frontiers_.size(); ++k) {
        const double dx = frontiers_[k] % width_ - g % width_, dy = frontiers_[k] / width_ - g / width_;
        const double near = std::sqrt(dx * dx + dy * dy);
        if (near < range_cells) utility_[k] = std::max(0.0, utility_[k] - (1.0 - near / range_cells));
      }
    }
  }
  for (int r = 0; r < n; ++r) {
    const int goal = goals_[static_cast<size_t>(r)];
    if (goal < 0) {
      const ZoneEncoder enc(config::ZoneConfig{});
      actions[static_cast<size_t>(r)] =
          random_walk_action(enc.encode(state.robots[static_cast<size_t>(r)].scan), rng_, clear_[static_cast<size_t>(r)]);
      continue;
    }
    const int* parent = &parents_[cells * static_cast<size_t>(r)];
    const Cell c = believed_[static_cast<size_t>(r)];
    const int start = index(c.x, c.y);
    int step = goal;
    while (parent[step] != start) step = parent[step];
    const int dx = step % width_ - c.x, dy = step / width_ - c.y;
    for (int a = 0; a < kNumActions; ++a) {
      if (kActionDx[static_cast<size_t>(a)] == dx && kActionDy[static_cast<size_t>(a)] == dy) actions[static_cast<size_t>(r)] = static_cast<Action>(a);
    }
  }
}

TeamPolicy frontier_policy(const config::WorldConfig& world, std::uint64_t seed, bool avoid_teammates,
                           FrontierAssignment assignment) {
  auto planner = std::make_shared<std::unique_ptr<FrontierPlanner>>();
  auto heard = std::make_shared<HeardPositions>();
  return [planner, heard, world, seed, avoid_teammates, assignment](const TeamEnv& env, std::span<Action> actions) {
    auto& p = *planner;
    if (env.last().step == 0) {
      // A new episode, perhaps on another map: a fresh grid of that map's size.
      const GridMap& g = env.world().map().grid();
      if (!p || p->width() != g.width || p->height() != g.height) {
        p = std::make_unique<FrontierPlanner>(g.width, g.height, world.laser_range_m(), world.exploration_radius_m(),
                                              world.num_robots(), seed, assignment);
      }
      p->reset();
    }
    if (!avoid_teammates) return p->act(env.last(), actions);
    const int n = env.num_robots();
    heard->resize(static_cast<size_t>(n));
    for (int r = 0; r < n; ++r) {
      auto& mine = (*heard)[static_cast<size_t>(r)];
      mine.clear();
      for (int j = 0; j < n; ++j) {
        const auto v = env.module(r).received(j);
        if (v.size() >= 2) mine.push_back({v[0], v[1], 0.0});
      }
    }
    p->act(env.last(), actions, heard.get());
  };
}

}  // namespace mapless
