#include "mapless/agent/openings_explorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mapless/common/status.hpp"

namespace mapless {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kLocalMarginM = 0.1f;  // how far past a window cell its beams must reach
constexpr float kSightMarginM = 0.1f;  // the router's line of sight: in_line_of_sight's default

float distance(Point2 a, Point2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The beam that points from `here` at p.
int beam_towards(Point2 here, Point2 p) {
  float deg = std::atan2(p.y - here.y, p.x - here.x) * (180.0f / std::numbers::pi_v<float>);
  if (deg < 0.0f) deg += 360.0f;
  return static_cast<int>(std::lround(deg)) % kNumBeams;
}

// Whether the beam b and its two neighbours all reach past d + margin_m.
bool beams_reach(std::span<const float, kNumBeams> scan_m, int b, float d, float margin_m) {
  for (int k = -1; k <= 1; ++k) {
    const float r = scan_m[static_cast<size_t>((b + k + kNumBeams) % kNumBeams)];
    // A beam with no return (NaN) says nothing about what lies past its range.
    if (!(r >= d + margin_m)) return false;
  }
  return true;
}

// Whether b lies farther than reach_m from a for certain: by the squared distance, with a
// centimetre to spare for its rounding against distance()'s (true for any b when reach_m < 0).
bool beyond(Point2 a, Point2 b, float reach_m) {
  const float r = reach_m + 0.01f;
  const float dx = b.x - a.x, dy = b.y - a.y;
  return r < 0.0f || dx * dx + dy * dy > r * r;
}

}  // namespace

bool in_line_of_sight(std::span<const float, kNumBeams> scan_m, Point2 here, Point2 p, float margin_m) {
  const float d = distance(here, p);
  if (d < 1e-3f) return true;
  return beams_reach(scan_m, beam_towards(here, p), d, margin_m);
}

ViewpointRouter::ViewpointRouter(float clearance_m) : clearance_m_(clearance_m) {
  // Nodes: at most every viewpoint and opening a memory may keep.
  constexpr size_t kNodes = kMaxSeenMemoryViewpoints + kMaxSeenMemoryOpenings;
  dist_.reserve(kNodes);
  reach_m_.reserve(kMaxSeenMemoryViewpoints);
  by_x_.reserve(kMaxSeenMemoryViewpoints);
  heap_.reserve(kMaxSeenMemoryViewpoints);
  heap_at_.reserve(kMaxSeenMemoryViewpoints);
  parent_.reserve(kNodes);
  done_.reserve(kNodes);
}

void ViewpointRouter::plan(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m,
                           std::span<const Point2> walked) {
  viewpoints_ = memory.viewpoint_count();
  const auto openings = memory.openings();
  const size_t n = static_cast<size_t>(viewpoints_) + openings.size();
  dist_.assign(n, kInf);
  parent_.assign(n, -1);
  done_.assign(n, false);
  // Whether p, d metres from viewpoint i, lies well inside its polygon. The largest range first:
  // the same answer, without the sector's angle for the many far apart (range_towards_m(i, p) is
  // never above max_range_m(i), and subtracting the clearance keeps the order).
  reach_m_.resize(static_cast<size_t>(viewpoints_));
  for (int i = 0; i < viewpoints_; ++i) reach_m_[static_cast<size_t>(i)] = memory.max_range_m(i) - clearance_m_;
  const auto holds = [&](int i, Point2 p, float d) {
    return d <= reach_m_[static_cast<size_t>(i)] && d <= memory.range_towards_m(i, p) - clearance_m_;
  };
  // A viewpoint is reachable from `here` when here lies well inside its polygon (the line between
  // them was seen free from there) or the current scan sees it; an opening when the scan does.
  // (No beam sees farther than the longest: past it and past the polygon's reach, neither holds.)
  float sight_m = 0.0f;
  for (const float r : scan_m) {
    if (!std::isnan(r)) sight_m = std::max(sight_m, r);
  }
  // (Nor when within a millimetre, which in_line_of_sight always accepts.)
  sight_m = std::max(sight_m - kSightMarginM, 0.0f);
  for (int i = 0; i < viewpoints_; ++i) {
    const Point2 v = memory.viewpoint(i);
    if (beyond(here, v, std::max(reach_m_[static_cast<size_t>(i)], sight_m))) continue;
    const float d = distance(here, v);
    if (holds(i, here, d) || in_line_of_sight(scan_m, here, v, kSightMarginM)) dist_[static_cast<size_t>(i)] = d;
  }
  // And from where the robot stood a few decisions ago (walked[k], k + 1 moves back along a path
  // it walked): near a doorway, the polygons that hold here may lead nowhere while those holding
  // the cell behind it lead on, and the goal would flicker from one decision to the next.
  walked_.assign(walked.begin(), walked.end());
  for (size_t k = 0; k < walked_.size(); ++k) {
    const float back = static_cast<float>(static_cast<double>(k + 1) * kCellSizeM);
    for (int i = 0; i < viewpoints_; ++i) {
      const Point2 v = memory.viewpoint(i);
      if (beyond(walked_[k], v, reach_m_[static_cast<size_t>(i)])) continue;
      const float d = back + distance(walked_[k], v);
      if (d < dist_[static_cast<size_t>(i)] && holds(i, walked_[k], distance(walked_[k], v))) {
        dist_[static_cast<size_t>(i)] = d;
        parent_[static_cast<size_t>(i)] = -2 - static_cast<int>(k);
      }
    }
  }
  for (size_t o = 0; o < openings.size(); ++o) {
    if (in_line_of_sight(scan_m, here, openings[o].position)) {
      dist_[static_cast<size_t>(viewpoints_) + o] = distance(here, openings[o].position);
    }
  }
  // Dijkstra over the viewpoints, the nearest unsettled one first (the lowest index among equals),
  // each settled one relaxing the viewpoints within its reach or theirs (by x, then exactly).
  float reach_max = -kInf;
  by_x_.clear();
  heap_.clear();
  heap_at_.assign(static_cast<size_t>(viewpoints_), -1);
  for (int i = 0; i < viewpoints_; ++i) {
    reach_max = std::max(reach_max, reach_m_[static_cast<size_t>(i)]);
    by_x_.emplace_back(memory.viewpoint(i).x, i);
    if (dist_[static_cast<size_t>(i)] < kInf) heap_update(i);
  }
  std::sort(by_x_.begin(), by_x_.end());
  // Every viewpoint that may be linked to one lies within this of it along x (and a little more,
  // for the rounding of the differences below).
  const float window = reach_max + 0.02f;
  while (!heap_.empty()) {
    const int best = heap_pop();
    done_[static_cast<size_t>(best)] = true;
    const Point2 vb = memory.viewpoint(best);
    const float db = dist_[static_cast<size_t>(best)];
    const float reach_b = reach_m_[static_cast<size_t>(best)];
    if (window < 0.0f) continue;
    auto first = std::lower_bound(by_x_.begin(), by_x_.end(), std::pair<float, int>(vb.x - window, -1));
    for (auto it = first; it != by_x_.end() && it->first <= vb.x + window; ++it) {
      const int j = it->second;
      if (done_[static_cast<size_t>(j)]) continue;
      const Point2 vj = memory.viewpoint(j);
      // Too far apart for either polygon to hold the other's position, by the squared distance
      // (a centimetre to spare for its rounding against distance()'s): no edge.
      if (beyond(vb, vj, std::max(reach_b, reach_m_[static_cast<size_t>(j)]))) continue;
      const float d = distance(vb, vj);
      if (db + d >= dist_[static_cast<size_t>(j)]) continue;
      if (holds(best, vj, d) || holds(j, vb, d)) {
        dist_[static_cast<size_t>(j)] = db + d;
        parent_[static_cast<size_t>(j)] = best;
        heap_update(j);
      }
    }
    for (size_t o = 0; o < openings.size(); ++o) {
      // From the viewpoint to the opening's anchor, then along the beam that saw the opening.
      const Point2 a = openings[o].anchor;
      if (beyond(vb, a, reach_b + 1e-3f)) continue;
      const float da = distance(vb, a);
      const float d = db + da + distance(a, openings[o].position);
      const size_t k = static_cast<size_t>(viewpoints_) + o;
      if (d < dist_[k] && da <= reach_b + 1e-3f && da <= memory.range_towards_m(best, a) - clearance_m_ + 1e-3f) {
        dist_[k] = d;
        parent_[k] = best;
      }
    }
  }
}

void ViewpointRouter::heap_update(int i) {
  // Inserted if absent, then moved up: its distance only ever falls.
  int at = heap_at_[static_cast<size_t>(i)];
  if (at < 0) {
    at = static_cast<int>(heap_.size());
    heap_.push_back(i);
  }
  while (at > 0) {
    const int up = (at - 1) / 2;
    if (!heap_before(i, heap_[static_cast<size_t>(up)])) break;
    heap_[static_cast<size_t>(at)] = heap_[static_cast<size_t>(up)];
    heap_at_[static_cast<size_t>(heap_[static_cast<size_t>(at)])] = at;
    at = up;
  }
  heap_[static_cast<size_t>(at)] = i;
  heap_at_[static_cast<size_t>(i)] = at;
}

int ViewpointRouter::heap_pop() {
  const int top = heap_.front();
  heap_at_[static_cast<size_t>(top)] = -1;
  const int last = heap_.back();
  heap_.pop_back();
  if (heap_.empty()) return top;
  const int size = static_cast<int>(heap_.size());
  int at = 0;
  for (;;) {
    int child = 2 * at + 1;
    if (child >= size) break;
    if (child + 1 < size && heap_before(heap_[static_cast<size_t>(child + 1)], heap_[static_cast<size_t>(child)]))
      ++child;
    if (!heap_before(heap_[static_cast<size_t>(child)], last)) break;
    heap_[static_cast<size_t>(at)] = heap_[static_cast<size_t>(child)];
    heap_at_[static_cast<size_t>(heap_[static_cast<size_t>(at)])] = at;
    at = child;
  }
  heap_[static_cast<size_t>(at)] = last;
  heap_at_[static_cast<size_t>(last)] = at;
  return top;
}

Route ViewpointRouter::route_to_opening(const SeenMemory& memory, int o) const {
  Route route;
  route_to_opening(memory, o, route);
  return route;
}

void ViewpointRouter::route_to_opening(const SeenMemory& memory, int o, Route& route) const {
  route.points.clear();
  route.length_m = 0.0f;
  const size_t k = static_cast<size_t>(viewpoints_ + o);
  if (k >= dist_.size() || !(dist_[k] < kInf)) return;
  const Opening& target = memory.openings()[static_cast<size_t>(o)];
  route.length_m = dist_[k];
  route.points.push_back(target.position);
  if (parent_[k] >= 0) route.points.push_back(target.anchor);
  push_chain(memory, parent_[k], route);
}

void ViewpointRouter::route_to_viewpoint(const SeenMemory& memory, int i, Point2 beyond, Route& route) const {
  route.points.clear();
  route.length_m = 0.0f;
  if (i < 0 || i >= viewpoints_ || !(dist_[static_cast<size_t>(i)] < kInf)) return;
  route.length_m = dist_[static_cast<size_t>(i)] + distance(memory.viewpoint(i), beyond);
  route.points.push_back(beyond);
  push_chain(memory, i, route);
}

void ViewpointRouter::push_chain(const SeenMemory& memory, int v, Route& route) const {
  for (; v >= 0; v = parent_[static_cast<size_t>(v)]) route.points.push_back(memory.viewpoint(v));
  if (v <= -2) route.points.push_back(walked_[static_cast<size_t>(-2 - v)]);
  std::reverse(route.points.begin(), route.points.end());
}

Action move_towards(Point2 here, Point2 target, std::uint8_t allowed) {
  const float dx = target.x - here.x, dy = target.y - here.y;
  const Action x_move = dx >= 0 ? Action::kPlusX : Action::kMinusX;
  const Action y_move = dy >= 0 ? Action::kPlusY : Action::kMinusY;
  const Action x_back = dx >= 0 ? Action::kMinusX : Action::kPlusX;
  const Action y_back = dy >= 0 ? Action::kMinusY : Action::kPlusY;
  // Along the larger axis first; then the other; then sideways away from the target.
  const bool x_first = std::abs(dx) >= std::abs(dy);
  const Action order[kNumActions] = {x_first ? x_move : y_move, x_first ? y_move : x_move, x_first ? y_back : x_back,
                                     x_first ? x_back : y_back};
  for (const Action a : order) {
    if ((allowed >> static_cast<unsigned>(a)) & 1u) return a;
  }
  return order[0];
}

OpeningsExplorer::OpeningsExplorer(OpeningsExplorerConfig config) : config_(config) {
  // Sized ahead, so that decisions do not allocate (a route holds at most every viewpoint, the
  // anchor and the opening; bans last a few hundred decisions).
  route_.points.reserve(kMaxSeenMemoryViewpoints + 2);
  bans_.reserve(64);
  blocked_.reserve(64);
  // An edge is given up at most once a decision, for ban_steps decisions.
  edge_bans_.reserve(static_cast<size_t>(std::max(config_.ban_steps, 0)) + 1);
  candidates_.reserve(kMaxSeenMemoryOpenings);
}

void OpeningsExplorer::reset() {
  has_goal_ = false;
  committed_ = false;
  stalled_ = 0;
  tracking_ = false;
  step_ = 0;
  bans_.clear();
  blocked_.clear();
  edge_bans_.clear();
  candidates_.clear();
  past_ = {};
  has_edge_ = false;
  edge_viewpoint_ = -1;
  edge_stalled_ = 0;
  recent_.clear();
}

Action OpeningsExplorer::act(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m,
                             std::uint8_t allowed, std::span<const Point2> teammates, Rng& rng) {
  candidates(memory, here, scan_m, teammates);
  return walk(memory, here, scan_m, allowed, cheapest(), rng);
}

int OpeningsExplorer::cheapest() const {
  int best = -1;
  float best_cost = kInf;
  for (size_t c = 0; c < candidates_.size(); ++c) {
    if (candidates_[c].cost_m < best_cost) {
      best_cost = candidates_[c].cost_m;
      best = static_cast<int>(c);
    }
  }
  return best;
}

std::span<const OpeningCandidate> OpeningsExplorer::candidates(const SeenMemory& memory, Point2 here,
                                                               std::span<const float, kNumBeams> scan_m,
                                                               std::span<const Point2> teammates) {
  ++step_;
  std::erase_if(bans_, [&](const Ban& b) { return b.until <= step_; });
  std::erase_if(blocked_, [&](const Ban& b) { return b.until <= step_; });
  std::erase_if(edge_bans_, [&](const Ban& b) { return b.until <= step_; });
  if (config_.stuck_decisions > 0) give_up_when_stuck(here);
  // Where it stood the decisions before, the latest first.
  const int back = config_.walked_seeds ? std::min(step_ - 1, kHeadingDecisions - 1) : 0;
  std::array<Point2, kHeadingDecisions> walked{};
  for (int k = 0; k < back; ++k)
    walked[static_cast<size_t>(k)] = past_[static_cast<size_t>((step_ - 1 - k) % kHeadingDecisions)];
  router_.plan(memory, here, scan_m, std::span<const Point2>(walked.data(), static_cast<size_t>(back)));
  // The recent heading: from where the robot stood kHeadingDecisions decisions ago.
  const Point2 before = step_ > kHeadingDecisions ? past_[static_cast<size_t>(step_ % kHeadingDecisions)] : here;
  past_[static_cast<size_t>(step_ % kHeadingDecisions)] = here;
  const float hx = here.x - before.x, hy = here.y - before.y, hn = std::hypot(hx, hy);
  const auto openings = memory.openings();
  candidates_.clear();
  for (size_t o = 0; o < openings.size(); ++o) {
    const Point2 p = openings[o].position;
    const float d = router_.opening_distance_m(static_cast<int>(o));
    if (near_any(bans_, p, 0.5f) || !(d < kInf)) continue;
    OpeningCandidate c;
    c.opening = static_cast<int>(o);
    const float mine = distance(here, p);
    bool mate_nearer = false;
    float mate_m = 10.0f;
    for (const Point2 t : teammates) {
      const float dt = distance(t, p);
      mate_nearer = mate_nearer || dt < mine;
      mate_m = std::min(mate_m, dt);
    }
    // Keep to the goal in hand unless another is clearly cheaper: no dithering between two.
    const bool goal = has_goal_ && distance(goal_, p) < 0.5f;
    c.cost_m = d - config_.utility_weight_m_per_m2 * openings[o].utility_m2;
    if (mate_nearer) c.cost_m += config_.teammate_penalty_m;
    if (goal) c.cost_m -= config_.goal_bonus_m;
    int near = 0;
    for (size_t k = 0; k < openings.size(); ++k) {
      const float dx = openings[k].position.x - p.x, dy = openings[k].position.y - p.y;
      near += k != o && dx * dx + dy * dy < 4.0f ? 1 : 0;
    }
    const float align = hn > 1e-3f && mine > 1e-3f ? ((p.x - here.x) * hx + (p.y - here.y) * hy) / (hn * mine) : 0.0f;
    c.features = {d / 10.0f,
                  openings[o].utility_m2,
                  mate_nearer ? 1.0f : 0.0f,
                  goal ? 1.0f : 0.0f,
                  mine / 10.0f,
                  mate_m / 10.0f,
                  align,
                  static_cast<float>(near) / 8.0f};
    candidates_.push_back(c);
  }
  return candidates_;
}

Action OpeningsExplorer::walk(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m,
                              std::uint8_t allowed, int choice, Rng& rng) {
  const auto openings = memory.openings();
  if (choice < 0 || choice >= static_cast<int>(candidates_.size())) {
    if (has_goal_) committed_ = false;
    has_goal_ = false;
    if (config_.edge_fallback && (has_edge_ || pick_edge(memory))) {
      const float d =
          router_.viewpoint_distance_m(edge_viewpoint_) + distance(memory.viewpoint(edge_viewpoint_), edge_);
      if (d < edge_best_m_ - 0.05f) {
        edge_best_m_ = d;
        edge_stalled_ = 0;
      }
      if (!(d < kInf) || memory.seen(edge_tip_) || ++edge_stalled_ > config_.patience ||
          distance(here, edge_) < 0.15f) {
        // Reached, seen on the way, or no progress: this edge is done; the next one next time.
        edge_bans_.push_back({edge_tip_, step_ + config_.ban_steps});
        has_edge_ = false;
        committed_ = false;
      } else {
        if (!committed_) {
          router_.route_to_viewpoint(memory, edge_viewpoint_, edge_, route_);
          start_route(here, scan_m, false);
        }
        return walk_route(here, scan_m, allowed);
      }
    }
    std::array<Action, kNumActions> open{};
    std::uint32_t n = 0;
    for (int a = 0; a < kNumActions; ++a) {
      if ((allowed >> a) & 1u) open[n++] = static_cast<Action>(a);
    }
    return n > 0 ? open[rng.uniform_int(n)] : static_cast<Action>(rng.uniform_int(kNumActions));
  }
  if (has_edge_) committed_ = false;
  has_edge_ = false;
  const int best = candidates_[static_cast<size_t>(choice)].opening;
  const Point2 goal = openings[static_cast<size_t>(best)].position;
  const float d = router_.opening_distance_m(best);
  // The count of decisions without progress goes on while the goal is the same, even across a
  // decision with no opening to go to (where a route is lost for a step and found again).
  if (!tracking_ || distance(goal, goal_) > 0.5f) {
    tracking_ = true;
    best_distance_m_ = d;
    stalled_ = 0;
  } else if (d < best_distance_m_ - 0.05f) {
    best_distance_m_ = d;
    stalled_ = 0;
  } else if (++stalled_ > config_.patience) {
    // No progress: the route is not what the memory says (a gap too narrow, a teammate in the way).
    bans_.push_back({goal, step_ + config_.ban_steps});
    has_goal_ = false;
    tracking_ = false;
    return move_towards(here, goal, allowed);
  }
  if (!has_goal_ || distance(goal, goal_) > 0.5f) committed_ = false;
  has_goal_ = true;
  goal_ = goal;
  if (committed_ && distance(here, waypoint_) < 0.15f) {
    // The next leg of the route: from this point to the next, a line the memory knows is free.
    if (++leg_ < route_.points.size()) {
      waypoint_ = route_.points[leg_];
    } else {
      committed_ = false;
    }
  }
  if (!committed_) {
    router_.route_to_opening(memory, best, route_);
    start_route(here, scan_m, true);
  }
  // Through the cells the current scan shows free, towards the free cell nearest the waypoint.
  const Action a = local_.toward(scan_m, here, waypoint_, allowed);
  if (a == Action::kStay) {
    // The line the laser saw is not one a robot can walk (a corner it cannot cut): no shortcut to
    // this point for a while; the route's own legs remain.
    blocked_.push_back({waypoint_, step_ + config_.ban_steps / 6});
    committed_ = false;
    return move_towards(here, waypoint_, allowed);
  }
  return a;
}

bool OpeningsExplorer::near_any(const std::vector<Ban>& bans, Point2 p, float within_m) {
  for (const Ban& b : bans) {
    if (distance(b.at, p) < within_m) return true;
  }
  return false;
}

void OpeningsExplorer::start_route(Point2 here, std::span<const float, kNumBeams> scan_m, bool skip_blocked) {
  // The furthest point of the route that the current scan sees straight ahead (string pulling),
  // else the first, which lies inside a polygon that holds here (its line was seen free).
  leg_ = 0;
  for (size_t i = route_.points.size(); i-- > 0;) {
    const bool blocked = skip_blocked && near_any(blocked_, route_.points[i], 0.1f);
    if (!blocked && in_line_of_sight(scan_m, here, route_.points[i])) {
      leg_ = i;
      break;
    }
  }
  // A route point where the robot already stands is passed.
  while (leg_ + 1 < route_.points.size() && distance(here, route_.points[leg_]) < 0.15f) ++leg_;
  waypoint_ = route_.points[leg_];
  committed_ = true;
}

void OpeningsExplorer::give_up_when_stuck(Point2 here) {
  // Four moves and no stay: a robot that stood on at most three cells over the last
  // stuck_decisions decisions is going back and forth (between two goals whose routes each look
  // shorter from where the other leads, between a goal and an edge, or against a wall), whatever
  // each goal's distance says. Every target it held in that time is given up.
  const size_t window = static_cast<size_t>(config_.stuck_decisions);
  if (recent_.size() != window) recent_.assign(window, Recent{});
  recent_[static_cast<size_t>(step_) % window] = {true, here, has_goal_, goal_, has_edge_, edge_tip_};
  std::array<Point2, 4> cells{};
  size_t distinct = 0;
  for (const Recent& r : recent_) {
    if (!r.full) return;  // not a full window yet
    bool known = false;
    for (size_t k = 0; k < distinct; ++k) known = known || distance(cells[k], r.at) < 0.05f;
    if (known) continue;
    if (distinct == cells.size()) return;
    cells[distinct++] = r.at;
  }
  const auto ban = [&](std::vector<Ban>& bans, Point2 p) {
    if (!near_any(bans, p, 0.05f)) bans.push_back({p, step_ + config_.ban_steps});
  };
  for (const Recent& r : recent_) {
    if (r.goal) ban(bans_, r.goal_at);
    if (r.edge) ban(edge_bans_, r.edge_at);
  }
  has_goal_ = has_edge_ = tracking_ = committed_ = false;
  recent_.assign(window, Recent{});
}

bool OpeningsExplorer::pick_edge(const SeenMemory& memory) {
  // The nearest tip, along the graph, of a sector that the laser saw free up to the radius and
  // that no kept polygon holds: where the seen region ends in free space.
  const float radius = memory.radius_m();
  const int sectors = memory.sectors();
  float best = kInf;
  for (int i = 0; i < memory.viewpoint_count(); ++i) {
    const float di = router_.viewpoint_distance_m(i);
    if (!(di < kInf)) continue;
    const Point2 v = memory.viewpoint(i);
    for (int s = 0; s < sectors; ++s) {
      if (!memory.free_beyond(i, s)) continue;
      const float ang = 2.0f * std::numbers::pi_v<float> * static_cast<float>(s) / static_cast<float>(sectors);
      const float r = radius + 0.3f;
      const Point2 tip{v.x + r * std::cos(ang), v.y + r * std::sin(ang)};
      const float d = di + r;
      if (d >= best) continue;
      if (near_any(edge_bans_, tip, 0.5f) || memory.seen(tip)) continue;
      best = d;
      // Walked to: radius short of the tip, inside what the sector saw free.
      edge_ = {v.x + (radius - 0.2f) * std::cos(ang), v.y + (radius - 0.2f) * std::sin(ang)};
      edge_tip_ = tip;
      edge_viewpoint_ = i;
    }
  }
  if (!(best < kInf) && config_.bridge_fallback) {
    // No edge either: an opening the graph does not reach (the team's memory holds it, but no
    // chain of polygons leads there from here, say through a doorway the sectors' minima hide).
    // Walked to from the reachable viewpoint nearest it, the last stretch by the local planner on
    // the current scan; given up, like an edge, when no progress is made.
    const auto openings = memory.openings();
    for (size_t o = 0; o < openings.size(); ++o) {
      const Point2 p = openings[o].position;
      if (router_.opening_distance_m(static_cast<int>(o)) < kInf) continue;
      if (near_any(bans_, p, 0.5f) || near_any(edge_bans_, p, 0.5f)) continue;
      for (int i = 0; i < memory.viewpoint_count(); ++i) {
        const float d = router_.viewpoint_distance_m(i) + distance(memory.viewpoint(i), p);
        if (d < best) {
          best = d;
          edge_ = edge_tip_ = p;
          edge_viewpoint_ = i;
        }
      }
    }
  }
  if (!(best < kInf)) return false;
  has_edge_ = true;
  edge_best_m_ = kInf;
  edge_stalled_ = 0;
  committed_ = false;
  return true;
}

Action OpeningsExplorer::walk_route(Point2 here, std::span<const float, kNumBeams> scan_m, std::uint8_t allowed) {
  if (committed_ && distance(here, waypoint_) < 0.15f) {
    if (++leg_ < route_.points.size()) {
      waypoint_ = route_.points[leg_];
    }
  }
  const Action a = local_.toward(scan_m, here, waypoint_, allowed);
  if (a == Action::kStay) return move_towards(here, waypoint_, allowed);
  return a;
}

LocalPlanner::LocalPlanner(int half_cells) : half_(half_cells), side_(2 * half_cells + 1) {
  beam_.resize(static_cast<size_t>(side_ * side_));
  distance_m_.resize(static_cast<size_t>(side_ * side_));
  for (int y = -half_; y <= half_; ++y) {
    for (int x = -half_; x <= half_; ++x) {
      const Point2 c{static_cast<float>(x * kCellSizeM), static_cast<float>(y * kCellSizeM)};
      beam_[static_cast<size_t>(index(x, y))] = beam_towards({0.0f, 0.0f}, c);
      distance_m_[static_cast<size_t>(index(x, y))] = distance({0.0f, 0.0f}, c);
    }
  }
  free_.resize(static_cast<size_t>(side_ * side_));
  parent_.resize(static_cast<size_t>(side_ * side_));
  queue_.reserve(static_cast<size_t>(side_ * side_));
}

Action LocalPlanner::toward(std::span<const float, kNumBeams> scan_m, Point2 here, Point2 target,
                            std::uint8_t allowed) {
  // A cell is free when the beams towards its centre (and their neighbours) reach past it: what
  // the current scan shows, nothing remembered.
  // (in_line_of_sight() from the robot's cell, with each cell's beam and distance looked up.)
  for (int i = 0; i < side_ * side_; ++i) {
    const auto u = static_cast<size_t>(i);
    free_[u] = i == index(0, 0) || beams_reach(scan_m, beam_[u], distance_m_[u], kLocalMarginM);
  }
  std::fill(parent_.begin(), parent_.end(), -1);
  queue_.clear();
  const int start = index(0, 0);
  parent_[static_cast<size_t>(start)] = start;
  queue_.push_back(start);
  const Point2 goal{target.x - here.x, target.y - here.y};
  int best = start;
  float best_d = std::hypot(goal.x, goal.y);
  for (size_t q = 0; q < queue_.size(); ++q) {
    const int i = queue_[q];
    const int x = i % side_ - half_, y = i / side_ - half_;
    const float d =
        std::hypot(static_cast<float>(x * kCellSizeM) - goal.x, static_cast<float>(y * kCellSizeM) - goal.y);
    if (d < best_d - 1e-4f) {
      best_d = d;
      best = i;
    }
    for (int a = 0; a < kNumActions; ++a) {
      // The first move must be one the mask allows; after it, any free cell.
      if (i == start && !((allowed >> a) & 1u)) continue;
      const int nx = x + kActionDx[a], ny = y + kActionDy[a];
      if (nx < -half_ || ny < -half_ || nx > half_ || ny > half_) continue;
      const int n = index(nx, ny);
      if (parent_[static_cast<size_t>(n)] >= 0 || !free_[static_cast<size_t>(n)]) continue;
      parent_[static_cast<size_t>(n)] = i;
      queue_.push_back(n);
    }
  }
  if (best == start) return Action::kStay;
  int step = best;
  while (parent_[static_cast<size_t>(step)] != start) step = parent_[static_cast<size_t>(step)];
  const int dx = step % side_ - half_, dy = step / side_ - half_;
  for (int a = 0; a < kNumActions; ++a) {
    if (kActionDx[a] == dx && kActionDy[a] == dy) return static_cast<Action>(a);
  }
  return Action::kStay;
}

void prepare_openings_experiment(config::Experiment& experiment) {
  auto* x = experiment.mutable_exploration();
  if (x->seen().viewpoints() == 0) {
    x->mutable_seen()->set_viewpoints(kOpeningsDefaultViewpoints);
    x->mutable_seen()->set_broadcast_viewpoints(kOpeningsDefaultBroadcast);
  }
  x->set_mask_collision_moves(true);
  x->set_mask_teammate_moves(true);
}

OpeningsRobot::OpeningsRobot(std::uint64_t seed, int robot, OpeningsExplorerConfig config)
    : explorer(config), rng(hash_seed(seed, 0x4f50454eULL, static_cast<std::uint64_t>(robot))) {
  mates.reserve(16);
}

void OpeningsRobot::reset(std::uint64_t seed, int robot) {
  explorer.reset();
  rng = Rng(hash_seed(seed, 0x4f50454eULL, static_cast<std::uint64_t>(robot)));
}

namespace {

const SeenMemory& memory_of(const ExplorationModule& module) {
  const SeenMemory* memory = module.seen_memory();
  if (memory == nullptr) throw BuildError("the openings explorer needs exploration.seen.viewpoints > 0");
  return *memory;
}

}  // namespace

std::span<const OpeningCandidate> OpeningsRobot::candidates(const ExplorationModule& module,
                                                            std::span<const float, kNumBeams> scan_m) {
  const SeenMemory& memory = memory_of(module);
  mates.clear();
  for (int j = 0; j < module.num_robots(); ++j) {
    if (const auto got = module.received(j); got.size() >= 2) mates.push_back({got[0], got[1]});
  }
  return explorer.candidates(memory, module.trajectory().point(0), scan_m, mates);
}

Action OpeningsRobot::walk(const ExplorationModule& module, std::span<const float, kNumBeams> scan_m, int choice) {
  return explorer.walk(memory_of(module), module.trajectory().point(0), scan_m, module.action_mask(), choice, rng);
}

Action OpeningsRobot::act(const ExplorationModule& module, std::span<const float, kNumBeams> scan_m) {
  candidates(module, scan_m);
  return walk(module, scan_m, explorer.cheapest());
}

}  // namespace mapless
