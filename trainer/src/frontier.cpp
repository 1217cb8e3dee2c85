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

Cell FrontierPlanner::believed_cell(const Pose& pose) const {
  // The planner localises by the pose it is given, as the agents do; with pose drift its map and
  // its moves are those of a robot that thinks it is elsewhere.
  const int x = origin_.x + static_cast<int>(std::lround(pose.x_m / kCellSizeM));
  const int y = origin_.y + static_cast<int>(std::lround(pose.y_m / kCellSizeM));
  return {std::clamp(x, 0, width_ - 1), std::clamp(y, 0, height_ - 1)};
}

void FrontierPlanner::mark(int i, int evidence) {
  auto& e = evidence_[static_cast<size_t>(i)];
  e = static_cast<std::int8_t>(std::clamp(e + evidence, -kEvidenceMax, kEvidenceMax));
  grid_[static_cast<size_t>(i)] = e > 0 ? kOccupied : kFree;
}

void FrontierPlanner::integrate(const LaserScan& scan, Cell c) {
  // An occupancy grid by evidence, as a frontier explorer on a real laser keeps one: a beam's end
  // adds kHitEvidence to its cell, each cell it crossed loses 1; a cell is occupied while its
  // evidence is positive. A noisy or dropped beam that seems to pass a wall clears it by 1 only,
  // while the beams that hit it keep it occupied; the cells within kHitMarginM before a hit are
  // left alone (the hit may be short). Another robot stops beams too: its cell is cleared by the
  // beams that cross it once it has moved on.
  mark(index(c.x, c.y), -kEvidenceMax);
  for (int b = 0; b < kNumBeams; ++b) {
    const float range = scan[static_cast<size_t>(b)];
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
      if (o != r && known_[static_cast<size_t>(o)]) seen_[static_cast<size_t>(index(believed_[static_cast<size_t>(o)].x, believed_[static_cast<size_t>(o)].y))] = epoch_;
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

void FrontierPlanner::anchor(const StepResult& state) {
  if (!origin_known_) anchor_at(team_frame_origin(state));
}

void FrontierPlanner::anchor_at(Cell origin) {
  origin_ = origin;
  origin_known_ = true;
}

void FrontierPlanner::add_scan(const Pose& pose, const LaserScan& scan) { integrate(scan, believed_cell(pose)); }

void FrontierPlanner::act(const StepResult& state, std::span<Action> actions, const HeardPositions* heard) {
  const auto n = state.robots.size();
  anchor(state);
  poses_.resize(n);
  scans_.resize(n);
  for (size_t r = 0; r < n; ++r) {
    poses_[r] = state.robots[r].pose;
    scans_[r] = &state.robots[r].scan;
  }
  for (size_t r = 0; r < n; ++r) add_scan(poses_[r], *scans_[r]);
  all_known_.assign(n, 1);
  plan(poses_, scans_, all_known_, actions, heard);
}

void FrontierPlanner::plan(std::span<const Pose> poses, std::span<const LaserScan* const> scans,
                           std::span<const std::uint8_t> known, std::span<Action> actions, const HeardPositions* heard) {
  const int n = static_cast<int>(poses.size());
  known_.assign(known.begin(), known.end());
  believed_.resize(static_cast<size_t>(n));
  for (int r = 0; r < n; ++r) believed_[static_cast<size_t>(r)] = believed_cell(poses[static_cast<size_t>(r)]);
  for (int r = 0; r < n; ++r) {
    if (known_[static_cast<size_t>(r)]) mark(index(believed_[static_cast<size_t>(r)].x, believed_[static_cast<size_t>(r)].y), -kEvidenceMax);
  }
  if (assignment_ != FrontierAssignment::kNearest) return act_coordinated(scans, actions, heard);
  std::fill(claimed_.begin(), claimed_.end(), -1);
  for (int r = 0; r < n; ++r) {
    if (!known_[static_cast<size_t>(r)]) continue;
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
    actions[static_cast<size_t>(r)] = first_move(parent_.data(), start, goal, *scans[static_cast<size_t>(r)], clear);
  }
}

Action FrontierPlanner::first_move(const int* parent, int start, int goal, const LaserScan& scan, std::uint8_t clear) {
  if (goal < 0) {
    // Nothing left to reach: a move that does not hit anything the scan shows.
    const ZoneEncoder enc(config::ZoneConfig{});
    return random_walk_action(enc.encode(scan), rng_, clear);
  }
  int step = goal;
  while (parent[step] != start) step = parent[step];
  const int dx = step % width_ - start % width_, dy = step / width_ - start / width_;
  for (int a = 0; a < kNumActions; ++a) {
    if (kActionDx[static_cast<size_t>(a)] == dx && kActionDy[static_cast<size_t>(a)] == dy) return static_cast<Action>(a);
  }
  return Action{};  // unreachable: a parent chain's first cell is next to its start
}

void FrontierPlanner::act_coordinated(std::span<const LaserScan* const> scans, std::span<Action> actions,
                                      const HeardPositions* heard) {
  const int n = static_cast<int>(scans.size());
  const auto cells = static_cast<size_t>(width_ * height_);
  distance_.assign(cells * static_cast<size_t>(n), -1);
  parents_.resize(cells * static_cast<size_t>(n));
  clear_.assign(static_cast<size_t>(n), 0xF);
  visits_.clear();
  visit_begin_.assign(static_cast<size_t>(n) + 1, 0);
  // The frontier cells, found once: the robots' searches below look them up.
  frontiers_.clear();
  for (int i = 0; i < width_ * height_; ++i) {
    if (is_frontier(i)) frontiers_.push_back(i);
  }
  frontier_slot_.assign(cells, -1);
  for (size_t k = 0; k < frontiers_.size(); ++k) frontier_slot_[static_cast<size_t>(frontiers_[k])] = static_cast<int>(k);
  // A full breadth-first search from each robot through known free cells, around its teammates;
  // its frontiers are then taken in the order the search reached them, so that a robot alone goes
  // where the nearest rule sends it.
  for (int r = 0; r < n; ++r) {
    visit_begin_[static_cast<size_t>(r)] = visits_.size();
    if (!known_[static_cast<size_t>(r)]) continue;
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
    for (size_t q = 1; q < queue_.size(); ++q) {
      if (frontier_slot_[static_cast<size_t>(queue_[q])] >= 0) visits_.push_back(queue_[q]);
    }
  }
  visit_begin_[static_cast<size_t>(n)] = visits_.size();
  const auto frontiers_of = [&](int r) {
    return std::span<const int>(visits_.data() + visit_begin_[static_cast<size_t>(r)],
                                visit_begin_[static_cast<size_t>(r) + 1] - visit_begin_[static_cast<size_t>(r)]);
  };
  const auto d = [&](int r, int f) { return distance_[cells * static_cast<size_t>(r) + static_cast<size_t>(f)]; };
  goals_.assign(static_cast<size_t>(n), -1);
  if (assignment_ == FrontierAssignment::kMinPos) {
    for (int r = 0; r < n; ++r) {
      if (!known_[static_cast<size_t>(r)]) continue;
      int best_rank = n, best_distance = 0;
      for (const int f : frontiers_of(r)) {
        const int mine = d(r, f);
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
        if (goals_[static_cast<size_t>(r)] >= 0 || !known_[static_cast<size_t>(r)]) continue;
        for (const int f : frontiers_of(r)) {
          const auto k = static_cast<size_t>(frontier_slot_[static_cast<size_t>(f)]);
          const int dist = d(r, f);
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
    if (!known_[static_cast<size_t>(r)]) continue;
    const Cell c = believed_[static_cast<size_t>(r)];
    actions[static_cast<size_t>(r)] = first_move(&parents_[cells * static_cast<size_t>(r)], index(c.x, c.y),
                                                 goals_[static_cast<size_t>(r)], *scans[static_cast<size_t>(r)],
                                                 clear_[static_cast<size_t>(r)]);
  }
}

int FrontierPlanner::fill_unknown(std::span<const std::uint8_t> states) {
  int filled = 0;
  for (size_t i = 0; i < grid_.size() && i < states.size(); ++i) {
    if (grid_[i] != kUnknown || states[i] == kUnknown) continue;
    evidence_[i] = states[i] == kOccupied ? std::int8_t{1} : std::int8_t{-1};
    grid_[i] = states[i];
    ++filled;
  }
  return filled;
}

int map_message_bytes(int updates, int keyframe_cells) {
  return 2 + updates * kMapUpdateBytes + (keyframe_cells > 0 ? 4 + (keyframe_cells + 3) / 4 : 0);
}

Cell team_frame_origin(const StepResult& first) {
  const RobotStep& r0 = first.robots.front();
  return {r0.cell.x - static_cast<int>(std::lround(r0.pose.x_m / kCellSizeM)),
          r0.cell.y - static_cast<int>(std::lround(r0.pose.y_m / kCellSizeM))};
}

void heard_positions(const ExplorationModule& module, std::vector<Pose>& out) {
  out.clear();
  for (int j = 0; j < module.num_robots(); ++j) {
    const auto v = module.received(j);
    if (v.size() >= 2) out.push_back({v[0], v[1], 0.0});
  }
}

namespace {
void check_sharing_options(const MapSharingOptions& o) {
  if (o.history_ticks < 0 || o.history_ticks > 16) {
    throw BuildError("frontier map sharing: history_ticks " + std::to_string(o.history_ticks) + " outside [0, 16]");
  }
  if (o.keyframe_ticks < 0 || o.keyframe_ticks > 100000) {
    throw BuildError("frontier map sharing: keyframe_ticks " + std::to_string(o.keyframe_ticks) + " outside [0, 100000]");
  }
}
}  // namespace

FrontierRobot::FrontierRobot(const config::WorldConfig& world, std::uint64_t seed, int robot, bool avoid_teammates,
                             FrontierAssignment assignment, MapSharingOptions options)
    : laser_range_m_(world.laser_range_m()),
      known_radius_m_(world.exploration_radius_m()),
      team_size_(world.num_robots()),
      seed_(seed),
      robot_(robot),
      avoid_(avoid_teammates),
      assignment_(assignment),
      options_(options) {
  check_sharing_options(options_);
}

void FrontierRobot::begin_episode(int width, int height, Cell origin, int robots) {
  // Every replica draws as the shared planner does (the same seed), so that with nothing lost
  // their random moves agree too.
  if (!planner_ || planner_->width() != width || planner_->height() != height) {
    planner_ = std::make_unique<FrontierPlanner>(width, height, laser_range_m_, known_radius_m_, team_size_, seed_, assignment_);
  }
  planner_->reset();
  planner_->anchor_at(origin);
  robots_ = robots;
  history_.clear();
  inbox_.clear();
  taken_.assign(static_cast<size_t>(robots), -1);
  poses_.assign(static_cast<size_t>(robots), Pose{});
  scans_.assign(static_cast<size_t>(robots), LaserScan{});
  known_.assign(static_cast<size_t>(robots), 0);
  heard_.assign(static_cast<size_t>(robots), {});
}

const MapMessage& FrontierRobot::observe(std::int64_t tick, const Pose& pose, const LaserScan& scan) {
  auto u = std::make_shared<MapUpdate>();
  u->tick = tick;
  u->x_m = static_cast<float>(pose.x_m);
  u->y_m = static_cast<float>(pose.y_m);
  u->scan = scan;
  history_.push_back(std::move(u));
  if (static_cast<int>(history_.size()) > options_.history_ticks + 1) history_.erase(history_.begin());
  sent_.updates.clear();
  sent_.keyframe.reset();
  if (!options_.share || robots_ < 2) return sent_;
  sent_.updates = history_;
  if (options_.keyframe_ticks > 0 && tick > 0 && tick % options_.keyframe_ticks == 0) {
    const auto st = planner_->states();  // before this tick's scans: act() takes them
    sent_.keyframe = std::make_shared<const std::vector<std::uint8_t>>(st.begin(), st.end());
  }
  return sent_;
}

void FrontierRobot::receive(int from, const MapMessage& message, std::uint64_t due_tick) {
  inbox_.push_back({due_tick, from, message});
}

Action FrontierRobot::act(std::int64_t tick, std::span<const Pose> heard) {
  // What reaches this robot by this tick, taken in the order of (tick, sender): its own update and
  // every teammate's it has not taken yet. With nothing lost or late that is this tick's scans in
  // robot order, as the shared grid takes them.
  order_.clear();
  taking_.clear();
  const auto take = [&](int from, const std::shared_ptr<const MapUpdate>& u) {
    if (u->tick <= taken_[static_cast<size_t>(from)]) return;
    for (const auto& [t, f] : order_) {
      if (t == u->tick && f == from) return;  // already in this tick's list
    }
    order_.emplace_back(u->tick, from);
    taking_.push_back(u);
  };
  if (!history_.empty()) take(robot_, history_.back());
  size_t kept = 0;
  for (size_t m = 0; m < inbox_.size(); ++m) {
    Pending& p = inbox_[m];
    if (p.due > static_cast<std::uint64_t>(tick)) {
      if (kept != m) inbox_[kept] = std::move(p);
      ++kept;
      continue;
    }
    for (const auto& u : p.message.updates) take(p.from, u);
    if (p.message.keyframe) keyframes_.push_back(p.message.keyframe);
  }
  inbox_.resize(kept);
  sorted_.resize(order_.size());
  for (size_t k = 0; k < sorted_.size(); ++k) sorted_[k] = k;
  std::sort(sorted_.begin(), sorted_.end(), [&](size_t a, size_t b) { return order_[a] < order_[b]; });
  for (const size_t k : sorted_) {
    const auto [t, from] = order_[k];
    const MapUpdate& u = *taking_[k];
    planner_->add_scan(u.pose(), u.scan);
    auto& taken = taken_[static_cast<size_t>(from)];
    if (t > taken) {
      taken = t;
      poses_[static_cast<size_t>(from)] = u.pose();
      scans_[static_cast<size_t>(from)] = u.scan;
      known_[static_cast<size_t>(from)] = 1;
    }
  }
  taking_.clear();
  for (const auto& k : keyframes_) planner_->fill_unknown(*k);
  keyframes_.clear();
  const int n = robots_;
  if (avoid_) {
    // For itself, what its module heard; in a teammate's place, the others as this robot knows them.
    for (int r = 0; r < n; ++r) {
      auto& h = heard_[static_cast<size_t>(r)];
      h.clear();
      if (r == robot_) {
        h.assign(heard.begin(), heard.end());
        continue;
      }
      for (int j = 0; j < n; ++j) {
        if (j != r && known_[static_cast<size_t>(j)]) h.push_back(poses_[static_cast<size_t>(j)]);
      }
    }
  }
  scan_ptrs_.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) scan_ptrs_[static_cast<size_t>(j)] = &scans_[static_cast<size_t>(j)];
  actions_.assign(static_cast<size_t>(n), Action{});
  planner_->plan(poses_, scan_ptrs_, known_, actions_, avoid_ ? &heard_ : nullptr);
  return actions_[static_cast<size_t>(robot_)];
}

FrontierMapSharing::FrontierMapSharing(const config::WorldConfig& world, std::uint64_t seed, bool avoid_teammates,
                                       FrontierAssignment assignment, MapSharingOptions options)
    : world_(world), seed_(seed), avoid_(avoid_teammates), assignment_(assignment), options_(options) {
  check_sharing_options(options_);
}

TeamPolicy FrontierMapSharing::policy() {
  return [this](const TeamEnv& env, std::span<Action> actions) { act(env, actions); };
}

void FrontierMapSharing::act(const TeamEnv& env, std::span<Action> actions) {
  const int n = env.num_robots();
  const auto tick = static_cast<std::int64_t>(env.last().step);
  if (tick == 0 || static_cast<int>(robots_.size()) != n) {
    const GridMap& g = env.world().map().grid();
    while (static_cast<int>(robots_.size()) < n) {
      robots_.emplace_back(world_, seed_, static_cast<int>(robots_.size()), avoid_, assignment_, options_);
    }
    robots_.erase(robots_.begin() + n, robots_.end());
    const Cell origin = team_frame_origin(env.last());
    for (auto& r : robots_) r.begin_episode(g.width, g.height, origin, n);
  }
  // Every robot's message of this tick first (a keyframe is its grid before this tick), then the
  // deliveries, then the moves.
  for (int j = 0; j < n; ++j) {
    const RobotStep& rs = env.last().robots[static_cast<size_t>(j)];
    const MapMessage& m = robots_[static_cast<size_t>(j)].observe(tick, rs.pose, rs.scan);
    if (m.updates.empty()) continue;
    const int bytes = m.bytes();
    bytes_sent_ += static_cast<std::uint64_t>(bytes);
    most_bytes_ = std::max(most_bytes_, bytes);
    for (int to = 0; to < n; ++to) {
      if (to == j || !env.delivered(to, j)) continue;
      robots_[static_cast<size_t>(to)].receive(
          j, m, static_cast<std::uint64_t>(tick) + static_cast<std::uint64_t>(env.comm(to).delay_ticks()));
    }
  }
  robot_ticks_ += static_cast<std::uint64_t>(n);
  for (int r = 0; r < n; ++r) {
    if (avoid_) heard_positions(env.module(r), heard_);
    actions[static_cast<size_t>(r)] = robots_[static_cast<size_t>(r)].act(tick, heard_);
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
    for (int r = 0; r < n; ++r) heard_positions(env.module(r), (*heard)[static_cast<size_t>(r)]);
    p->act(env.last(), actions, heard.get());
  };
}

}  // namespace mapless
