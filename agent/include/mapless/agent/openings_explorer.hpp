#pragma once
// The hand-made map-free explorer: it reads a robot's memory of what was seen (SeenMemory), picks
// an opening to go to, and walks there along the graph of viewpoints (a route known to be free)
// and, locally, through the cells its current scan shows free towards the next point of that
// route, with the moves the mask allows. No grid is kept. It calibrates what the memory holds: the learned explorer has
// the same information.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/seen_memory.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/common/types.hpp"

namespace mapless {

/// A route through the memory: the points to walk through, in order, ending at the goal.
struct Route {
  std::vector<Point2> points;
  float length_m = 0.0f;
};

/// Routes without a map: the viewpoints of a memory are places, and two are connected when one's
/// polygon holds the other's position (the straight line between them was seen free); an opening
/// is reached from its anchor. Shortest routes by Dijkstra over those few nodes.
class ViewpointRouter {
 public:
  /// `clearance_m`: a position must lie this far inside a polygon to count as reachable from it.
  explicit ViewpointRouter(float clearance_m = 0.2f);
  /// Shortest distances from `here` to every viewpoint and opening of `memory`; `scan_m` (the
  /// current scan at `here`) links `here` to what is in its line of sight.
  /// `walked` (optional): where the robot stood before, walked[k] k + 1 moves back along its path;
  /// the viewpoints whose polygons hold those points are reached through them.
  void plan(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m,
            std::span<const Point2> walked = {});
  /// Distance along the graph to opening o (infinity when no route is known).
  float opening_distance_m(int o) const { return dist_[static_cast<size_t>(viewpoints_ + o)]; }
  /// The route to opening o: the nodes to walk through after `here`, the opening last (empty when
  /// none is known).
  Route route_to_opening(const SeenMemory& memory, int o) const;
  /// The same into `route` (its capacity reused: no allocation once it has held a long route).
  void route_to_opening(const SeenMemory& memory, int o, Route& route) const;
  /// Distance along the graph to viewpoint i (infinity when no route is known).
  float viewpoint_distance_m(int i) const { return dist_[static_cast<size_t>(i)]; }
  /// The route to viewpoint i and on to `beyond` (a point its polygon saw the way to), into
  /// `route`: empty when no route to i is known.
  void route_to_viewpoint(const SeenMemory& memory, int i, Point2 beyond, Route& route) const;

 private:
  float clearance_m_;
  int viewpoints_ = 0;
  std::vector<float> dist_;
  std::vector<float> reach_m_;  // per viewpoint: its largest range less the clearance
  std::vector<int> parent_;     // -1: from here; -2 - k: from walked_[k]
  std::vector<Point2> walked_;
  std::vector<bool> done_;
  // The viewpoints by x (then index), for the neighbours within reach; Dijkstra's queue, a binary
  // heap of viewpoints by (distance, index), and each one's place in it (-1: not in it).
  std::vector<std::pair<float, int>> by_x_;
  std::vector<int> heap_, heap_at_;
  void heap_update(int i);
  int heap_pop();
  bool heap_before(int a, int b) const {
    const float da = dist_[static_cast<size_t>(a)], db = dist_[static_cast<size_t>(b)];
    return da < db || (da == db && a < b);
  }
  // Appends viewpoint v and its parents back to where the route starts (here or a walked
  // point), then turns route.points round: the route from its start to what was pushed first.
  void push_chain(const SeenMemory& memory, int v, Route& route) const;
};

/// Whether the straight line from `here` to `p` is free by the scan taken at `here`: the beam
/// towards p and its two neighbours reach past p (by `margin_m`).
bool in_line_of_sight(std::span<const float, kNumBeams> scan_m, Point2 here, Point2 p, float margin_m = 0.1f);

/// Moves without a map: a breadth-first search over the cells that the current scan shows free
/// (the beams towards a cell's centre reach past it), in a window of (2 half + 1)^2 cells around
/// the robot, rebuilt at every decision and then forgotten.
class LocalPlanner {
 public:
  explicit LocalPlanner(int half_cells = 18);
  /// The first move of a shortest 4-connected path to the free cell nearest `target` (team
  /// frame, metres; the robot at `here`), its first move among `allowed`; kStay when no reachable
  /// cell is nearer than where the robot stands.
  Action toward(std::span<const float, kNumBeams> scan_m, Point2 here, Point2 target, std::uint8_t allowed);

 private:
  int index(int x, int y) const { return (y + half_) * side_ + (x + half_); }
  int half_, side_;
  // Per cell of the window: the beam that points at its centre and the distance to it, as
  // in_line_of_sight() computes them from the robot's cell (the same for every scan).
  std::vector<int> beam_;
  std::vector<float> distance_m_;
  std::vector<bool> free_;
  std::vector<int> parent_, queue_;
};

/// Settings of the hand-made explorer.
struct OpeningsExplorerConfig {
  /// An opening nearer to a teammate's last heard position than to this robot costs this much
  /// more, metres (so robots spread over the openings).
  float teammate_penalty_m = 6.0f;
  /// The opening being walked to costs this much less, metres (so it does not dither between two).
  float goal_bonus_m = 3.0f;
  /// Each square metre of an opening's utility is worth this many metres of route.
  float utility_weight_m_per_m2 = 1.0f;
  /// A target whose distance has not shrunk for this many decisions is given up for a while.
  int patience = 10;
  /// Decisions for which a given-up opening is not chosen again.
  int ban_steps = 300;
  /// With no opening to go to: walk to the nearest edge of the seen region that the laser saw
  /// free up to the radius (a sector of a kept viewpoint that reaches it, its tip unseen), instead
  /// of a random walk.
  bool edge_fallback = true;
  /// A robot that stood on at most three cells over this many decisions (back and forth) gives up
  /// its goal (opening or edge) for ban_steps; 0: never.
  int stuck_decisions = 20;
  /// With no opening the graph reaches and no edge: walk towards the opening nearest a reachable
  /// viewpoint (straight from there), instead of a random walk.
  bool bridge_fallback = true;
  /// Routes start from where the robot stood at its last few decisions too, not only from here.
  bool walked_seeds = true;
};

/// Numbers a learned choice reads of each opening (OpeningCandidate::features): route length / 10 m,
/// utility (m^2), 1 when a teammate is nearer it, 1 when it is the goal in hand, straight distance
/// / 10 m, the nearest teammate's distance to it / 10 m (1 past 10 m or none heard), the cosine
/// between the way to it and the robot's recent heading (0 when it has not moved), and the other
/// openings within 2 m of it / 8.
inline constexpr int kOpeningFeatures = 8;

/// An opening the explorer may go to now: reachable along the router's graph and not given up.
struct OpeningCandidate {
  /// Its index in the memory's openings().
  int opening = 0;
  /// The hand rule's cost, metres: route length, plus the teammate penalty, less the utility's
  /// worth and the goal bonus.
  float cost_m = 0.0f;
  std::array<float, kOpeningFeatures> features{};
};

/// One robot's hand-made explorer.
class OpeningsExplorer {
 public:
  explicit OpeningsExplorer(OpeningsExplorerConfig config = {});
  /// Forgets its target (a new episode).
  void reset();
  /// The next move: towards the cheapest opening of `memory` (route length, plus the teammate
  /// penalty, less the utility's worth) along its route; `allowed` is the action mask (bit a set:
  /// move a allowed), `teammates` the teammates' last heard positions. With no opening to go to,
  /// towards the nearest edge of the seen region (edge_fallback), else towards the opening no
  /// route reaches nearest a viewpoint one does (bridge_fallback); a random allowed move when none
  /// is left either.
  Action act(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m, std::uint8_t allowed,
             std::span<const Point2> teammates, Rng& rng);
  /// act() in two halves, for a choice made elsewhere (a learned one). First: plans the routes from
  /// `here` and lists the openings that may be chosen now, in the memory's order. Once a decision.
  std::span<const OpeningCandidate> candidates(const SeenMemory& memory, Point2 here,
                                               std::span<const float, kNumBeams> scan_m,
                                               std::span<const Point2> teammates);
  /// Then: the next move towards candidates()[choice] along its route, or when `choice` < 0 (no
  /// candidate) towards the nearest edge of the seen region or an opening no route reaches (as
  /// act()), else a random allowed move.
  Action walk(const SeenMemory& memory, Point2 here, std::span<const float, kNumBeams> scan_m, std::uint8_t allowed,
              int choice, Rng& rng);
  /// The hand rule's choice among candidates(): the cheapest (the first on ties), -1 when none.
  int cheapest() const;
  /// The current goal (an opening's position) and whether there is one, for pictures and tests.
  bool has_goal() const { return has_goal_; }
  Point2 goal() const { return goal_; }

 private:
  OpeningsExplorerConfig config_;
  ViewpointRouter router_;
  LocalPlanner local_;
  bool has_goal_ = false;
  Point2 goal_{};
  // The route point being walked to (by the local planner), kept until reached.
  bool committed_ = false;
  Point2 waypoint_{};
  Route route_;     // the route being walked
  size_t leg_ = 0;  // the index of waypoint_ in route_
  float best_distance_m_ = 0.0f;
  int stalled_ = 0;
  bool tracking_ = false;  // stalled_ counts for goal_ (kept across a decision with no candidate)
  int step_ = 0;
  struct Ban {
    Point2 at;
    int until;
  };
  // Whether a ban lies within within_m of p.
  static bool near_any(const std::vector<Ban>& bans, Point2 p, float within_m);
  std::vector<Ban> bans_;     // goals given up
  std::vector<Ban> blocked_;  // route points whose straight line from where the robot stood was blocked
  std::vector<OpeningCandidate> candidates_;
  // With no opening: the edge of the seen region being walked to (edge_fallback).
  bool has_edge_ = false;
  Point2 edge_{}, edge_tip_{};
  int edge_viewpoint_ = -1;
  float edge_best_m_ = 0.0f;
  int edge_stalled_ = 0;
  std::vector<Ban> edge_bans_;  // edges reached, seen or given up
  // Picks the edge to walk to (the router planned from here); false when none is left.
  bool pick_edge(const SeenMemory& memory);
  // Starts walking route_ (not empty): its first leg from here, waypoint_ and leg_ set; with
  // skip_blocked, past the points whose straight line was found blocked.
  void start_route(Point2 here, std::span<const float, kNumBeams> scan_m, bool skip_blocked);
  // The next move along route_ (from waypoint_ at leg_ on), by the local planner.
  Action walk_route(Point2 here, std::span<const float, kNumBeams> scan_m, std::uint8_t allowed);
  // Where the robot stood at the last kHeadingDecisions decisions (a ring), for its heading.
  static constexpr int kHeadingDecisions = 8;
  std::array<Point2, kHeadingDecisions> past_{};
  // Where it stood at the last stuck_decisions decisions and what it was going to (a ring).
  struct Recent {
    bool full = false;  // false: not yet a decision
    Point2 at{};
    bool goal = false;
    Point2 goal_at{};
    bool edge = false;
    Point2 edge_at{};
  };
  std::vector<Recent> recent_;
  // Gives up the goal in hand when the robot has been going back and forth.
  void give_up_when_stuck(Point2 here);
};

/// The memory the hand-made explorer gets when the experiment sets none: this many viewpoints,
/// kOpeningsDefaultBroadcast of them in each tick's message (2,004 bytes with the trajectory, packed).
inline constexpr int kOpeningsDefaultViewpoints = 128;
inline constexpr int kOpeningsDefaultBroadcast = 48;

/// Readies an experiment for the hand-made explorer: a memory of what was seen of
/// kOpeningsDefaultViewpoints viewpoints (kOpeningsDefaultBroadcast a message) where
/// exploration.seen has none, and moves into a zone that reads collision or next to a teammate's
/// last heard position masked (its rule, whatever the experiment's policy does).
void prepare_openings_experiment(config::Experiment& experiment);

/// The explorer's rule in an episode for robot `robot`: a fresh explorer and its random stream of
/// `seed`, in one process (`mapless eval --baseline openings`) and in a DDS agent alike.
struct OpeningsRobot {
  OpeningsExplorer explorer;
  Rng rng;
  std::vector<Point2> mates;  // scratch: the teammates' last heard positions
  OpeningsRobot(std::uint64_t seed, int robot, OpeningsExplorerConfig config = {});
  /// Starts an episode as a fresh OpeningsRobot(seed, robot) would, reusing what it has allocated.
  void reset(std::uint64_t seed, int robot);
  /// The next move of the robot whose exploration module is `module` (it must keep a memory:
  /// prepare_openings_experiment) and whose current scan is `scan_m`.
  Action act(const ExplorationModule& module, std::span<const float, kNumBeams> scan_m);
  /// act() in two halves, for a choice made elsewhere (OpeningsExplorer::candidates and walk).
  std::span<const OpeningCandidate> candidates(const ExplorationModule& module,
                                               std::span<const float, kNumBeams> scan_m);
  Action walk(const ExplorationModule& module, std::span<const float, kNumBeams> scan_m, int choice);
};

/// The move among `allowed` that goes most directly towards `target` from `here` (the larger axis
/// first); ties to the lower action index.
Action move_towards(Point2 here, Point2 target, std::uint8_t allowed);

}  // namespace mapless
