#pragma once
// Frontier-based exploration (Yamauchi 1997), the classic map-based baseline: the team builds one
// shared occupancy grid from its scans and poses, and each robot follows a shortest 4-connected
// path through known free cells to the nearest frontier (a known free cell next to an unknown one)
// that no robot before it has claimed. With teammate avoidance (the baselines' default) a robot
// never steps into, or next to, a teammate's last heard position (mask_teammate_moves's rule, from
// what its exploration module received through the communication module).

#include <cstdint>
#include <memory>
#include <vector>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/simulator/map_model.hpp"
#include "mapless/trainer/team_env.hpp"

namespace mapless {

/// What each robot last heard of its teammates' positions, team frame, metres: heard[r] lists
/// robot r's (teammate avoidance).
using HeardPositions = std::vector<std::vector<Pose>>;

/// How a frontier team shares out its frontiers.
enum class FrontierAssignment {
  /// Yamauchi's explorer as the tables before 2026-12-24 ran it: robot by robot, the nearest
  /// frontier no robot before it has claimed (none within 1 m of a claimed one).
  kNearest,
  /// MinPos (Bautin, Simonin and Charpillet, 2012): each robot takes the frontier where it ranks
  /// best, its rank being the number of teammates nearer to it by wavefront distance through known
  /// free cells; ties go to the nearer frontier.
  kMinPos,
  /// The utility discount of Burgard, Moors, Stachniss and Schneider (2005): frontiers start at
  /// utility 1; repeatedly the robot and frontier of best utility minus travel cost (distance over
  /// the laser range) are paired, and the utility of every frontier within the laser range of the
  /// one assigned drops by 1 - d / range.
  kUtilityDiscount,
};

/// The shared occupancy grid and planner of a frontier team.
class FrontierPlanner {
 public:
  /// A grid of width x height cells (the map's size; nothing of its content), the laser range
  /// and the radius within which a scanned cell counts as known (the exploration radius).
  FrontierPlanner(int width, int height, double laser_range_m, double known_radius_m, int robots, std::uint64_t seed,
                  FrontierAssignment assignment = FrontierAssignment::kNearest);

  /// Forgets the map (at the start of an episode).
  void reset();
  /// Adds robot scans to the map and picks each robot's move. Without `heard` a robot's search
  /// goes around its teammates' true cells (the shared map's perfect knowledge); with it, around
  /// every cell within one cell (4-connected) of the positions robot r heard, `heard[r]`, so that
  /// it never steps into or next to them (a robot hemmed in walks at random among the moves they
  /// leave, as the random walk does).
  void act(const StepResult& state, std::span<Action> actions, const HeardPositions* heard = nullptr);

  // One robot's own replica of the team's planner, fed by what reaches it (FrontierMapSharing):
  /// Anchors the team frame at the episode's first tick (robot 0's start cell); later calls do
  /// nothing.
  void anchor(const StepResult& state);
  /// Anchors the team frame at grid cell `origin` (team_frame_origin of the episode's first tick),
  /// as anchor() does; for a robot that learns it from the simulator.
  void anchor_at(Cell origin);
  /// Adds one robot's scan, taken at `pose` (team frame), to the grid.
  void add_scan(const Pose& pose, const LaserScan& scan);
  /// Picks the moves of the robots `known` marks (1), from their poses and scans as last known,
  /// after marking their cells free; the others are neither planned nor searched around. act() is
  /// add_scan of every robot, then plan with all known.
  void plan(std::span<const Pose> poses, std::span<const LaserScan* const> scans, std::span<const std::uint8_t> known,
            std::span<Action> actions, const HeardPositions* heard = nullptr);
  /// Fills the cells this grid does not know from a teammate's cell states (kUnknown, kFree,
  /// kOccupied, one per cell), with the weakest evidence; returns the cells filled.
  int fill_unknown(std::span<const std::uint8_t> states);
  /// The grid's cell states, one per cell (index y * width + x).
  std::span<const std::uint8_t> states() const { return grid_; }

  enum : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };
  std::uint8_t cell(int x, int y) const { return grid_[static_cast<size_t>(y * width_ + x)]; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void integrate(const LaserScan& scan, Cell at);
  // Adds evidence (+ occupied, - free) to cell i and updates its state.
  void mark(int i, int evidence);
  static constexpr int kEvidenceMax = 20;
  static constexpr int kHitEvidence = 3;
  static constexpr float kHitMarginM = 0.1f;
  // Where a robot thinks it is: the team frame's origin plus its given pose, in cells.
  Cell believed_cell(const Pose& pose) const;
  int index(int x, int y) const { return y * width_ + x; }
  bool in(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  bool is_frontier(int i) const;
  // The first move of the path from `start` to `goal` that `parent` (per cell) holds, or with no
  // goal (-1) a random-walk move the scan and `clear` allow.
  Action first_move(const int* parent, int start, int goal, const LaserScan& scan, std::uint8_t clear);
  // Marks (seen_ == epoch_) the cells robot r's search goes around: its teammates' true cells, or
  // the cells within one cell of what it heard of them; returns the moves that keep out of those
  // (ExplorationModule::teammate_clear_moves's rule, on the planner's grid).
  std::uint8_t block_teammates(int r, int start, const HeardPositions* heard);
  // MinPos or the utility discount: a full search from every robot, then the assignment.
  void act_coordinated(std::span<const LaserScan* const> scans, std::span<Action> actions, const HeardPositions* heard);

  int width_, height_;
  RayTable rays_;
  float known_radius_m_;
  Rng rng_;
  std::vector<std::uint8_t> grid_;
  std::vector<std::int8_t> evidence_;  // per cell, see integrate()
  std::vector<int> parent_, queue_, claimed_;
  std::vector<Cell> believed_;  // per robot, this step
  Cell origin_{};
  bool origin_known_ = false;
  std::vector<std::uint32_t> seen_;
  std::uint32_t epoch_ = 0;
  FrontierAssignment assignment_;
  // act_coordinated's searches: per robot, each cell's distance in moves (-1 unreached) and parent.
  std::vector<int> distance_, parents_, frontiers_, goals_;
  std::vector<std::uint8_t> clear_;
  std::vector<double> utility_;
  std::vector<int> visits_, frontier_slot_;      // each robot's frontiers in search order; a frontier's index
  std::vector<size_t> visit_begin_;              // per robot, where its frontiers begin in visits_
  std::vector<std::uint8_t> known_, all_known_;  // plan()'s robots, and act()'s (all)
  std::vector<Pose> poses_;
  std::vector<const LaserScan*> scans_;
};

/// How frontier robots that keep their own grids share them (FrontierMapSharing).
struct MapSharingOptions {
  /// Each robot sends its map updates: off, each maps and plans alone (frontier sharing nothing).
  bool share = true;
  /// A message carries its sender's scans of this many ticks before the current one as well (each
  /// with its tick, a sequence number), so that a lost message is made good by any of the next
  /// `history_ticks`. Range [0, 16].
  int history_ticks = 2;
  /// Every this many ticks a message also carries the sender's whole grid, 2 bits a cell, which
  /// fills what the receiver does not know yet: what longer losses took heals. 0 = never. Range
  /// [0, 100000].
  int keyframe_ticks = 50;
};

/// Bytes of one map update on the wire: its tick (4), the pose it was taken at (x, y: 8) and the
/// scan (kNumBeams float32 ranges).
inline constexpr int kMapUpdateBytes = 4 + 8 + 4 * kNumBeams;
/// Bytes of a message carrying `updates` updates and, when `keyframe_cells` > 0, a keyframe of that
/// many cells (a 4-byte cell count, then 2 bits a cell): a 2-byte update count first.
int map_message_bytes(int updates, int keyframe_cells);

/// Where the team frame's origin (robot 0's start, where its pose is 0) lies on the map's grid,
/// from an episode's first tick.
Cell team_frame_origin(const StepResult& first);

/// The positions robot `module`'s exploration module last received of its teammates (the first
/// point of each heard trajectory, team frame, metres), in robot order, into `out`.
void heard_positions(const ExplorationModule& module, std::vector<Pose>& out);

/// One map update: a robot's scan, where it was taken (team frame, metres, as the 32-bit floats
/// it travels as) and its tick.
struct MapUpdate {
  std::int64_t tick = 0;
  float x_m = 0.0f, y_m = 0.0f;
  LaserScan scan{};
  Pose pose() const { return {x_m, y_m, 0.0}; }
};

/// What a frontier robot sends in a tick: its latest updates, oldest first, and on a keyframe tick
/// its grid's cell states (FrontierPlanner::states, index y * width + x) as they stood before the
/// tick. Parts are shared, not copied, between the robots a message reaches.
struct MapMessage {
  std::vector<std::shared_ptr<const MapUpdate>> updates;
  std::shared_ptr<const std::vector<std::uint8_t>> keyframe;
  /// Bytes on the wire (map_message_bytes).
  int bytes() const {
    return map_message_bytes(static_cast<int>(updates.size()), keyframe ? static_cast<int>(keyframe->size()) : 0);
  }
};

/// One robot of a frontier team that keeps its own grid, from its own scans and from the map
/// updates its teammates send; it runs its own replica of the team's planner on what it knows (its
/// teammates' last known poses and scans) and takes its own move. In a teammate's place the replica
/// plans around the poses this robot knows of the others; for itself, around what its exploration
/// module heard. The same code runs a robot of FrontierMapSharing in one process and a DDS agent's
/// robot (`mapless-agent --baseline frontier`).
class FrontierRobot {
 public:
  /// Robot `robot` of the team; throws BuildError when `options` lie outside their ranges.
  FrontierRobot(const config::WorldConfig& world, std::uint64_t seed, int robot, bool avoid_teammates,
                FrontierAssignment assignment, MapSharingOptions options);
  /// Starts an episode on a grid of width x height cells whose team-frame origin is cell `origin`,
  /// in a team of `robots`; what arrived for the last episode is dropped. The replica's random
  /// stream goes on from the last episode's (a new grid size starts it afresh from the seed).
  void begin_episode(int width, int height, Cell origin, int robots);
  /// Takes this robot's own scan of `tick`, taken at `pose`, and returns what it sends this tick:
  /// no updates when it does not share (MapSharingOptions::share off).
  const MapMessage& observe(std::int64_t tick, const Pose& pose, const LaserScan& scan);
  /// A teammate's message, taken at the first act() of a tick >= `due_tick`.
  void receive(int from, const MapMessage& message, std::uint64_t due_tick);
  /// Takes what has arrived by `tick` (with this robot's own update of observe()), in the order of
  /// (tick, sender), and picks this robot's move; `heard` is what its exploration module last
  /// received of its teammates' positions (heard_positions; used with teammate avoidance).
  Action act(std::int64_t tick, std::span<const Pose> heard);

  const FrontierPlanner& planner() const { return *planner_; }
  /// The latest tick of robot j's updates taken (-1: none this episode).
  std::int64_t taken_tick(int j) const { return taken_[static_cast<size_t>(j)]; }
  bool sharing() const { return options_.share; }

 private:
  struct Pending {
    std::uint64_t due = 0;
    int from = 0;
    MapMessage message;
  };
  double laser_range_m_, known_radius_m_;
  int team_size_;  // world.num_robots (the planner's claims)
  std::uint64_t seed_;
  int robot_;
  bool avoid_;
  FrontierAssignment assignment_;
  MapSharingOptions options_;
  std::unique_ptr<FrontierPlanner> planner_;
  int robots_ = 0;
  std::vector<std::shared_ptr<const MapUpdate>> history_;  // its own latest updates, oldest first
  MapMessage sent_;
  std::vector<Pending> inbox_;
  std::vector<std::int64_t> taken_;  // per robot, the latest tick taken
  std::vector<Pose> poses_;          // per robot, as last known
  std::vector<LaserScan> scans_;
  std::vector<std::uint8_t> known_;
  HeardPositions heard_;
  std::vector<std::pair<std::int64_t, int>> order_;  // scratch: (tick, sender) to take
  std::vector<std::shared_ptr<const MapUpdate>> taking_;
  std::vector<size_t> sorted_;
  std::vector<std::shared_ptr<const std::vector<std::uint8_t>>> keyframes_;
  std::vector<Action> actions_;
  std::vector<const LaserScan*> scan_ptrs_;
};

/// A frontier team in one process whose robots are FrontierRobots: a robot's message reaches a
/// teammate when the communication module let that tick's trajectory through (one message carries
/// both), after the module's delay. With no loss and no delay every replica is the shared grid of
/// frontier_policy, and the team moves as that team does.
class FrontierMapSharing {
 public:
  FrontierMapSharing(const config::WorldConfig& world, std::uint64_t seed, bool avoid_teammates,
                     FrontierAssignment assignment, MapSharingOptions options);
  /// The team's policy (it keeps this object's state; the object must outlive it).
  TeamPolicy policy();
  /// Bytes the robots' messages held, summed over every robot and tick so far, and those ticks
  /// times robots: their ratio is the bytes a robot sent a tick.
  std::uint64_t bytes_sent() const { return bytes_sent_; }
  std::uint64_t robot_ticks() const { return robot_ticks_; }
  /// The largest message sent so far, bytes.
  int most_bytes() const { return most_bytes_; }
  /// Robot r's replica (its grid), and the latest tick of robot j's updates it has taken (-1: none).
  const FrontierPlanner& replica(int r) const { return robots_[static_cast<size_t>(r)].planner(); }
  std::int64_t taken_tick(int r, int j) const { return robots_[static_cast<size_t>(r)].taken_tick(j); }

 private:
  void act(const TeamEnv& env, std::span<Action> actions);

  config::WorldConfig world_;
  std::uint64_t seed_;
  bool avoid_;
  FrontierAssignment assignment_;
  MapSharingOptions options_;
  std::vector<FrontierRobot> robots_;
  std::vector<Pose> heard_;
  std::uint64_t bytes_sent_ = 0, robot_ticks_ = 0;
  int most_bytes_ = 0;
};

/// A TeamPolicy running a FrontierPlanner, with a fresh grid of the map's size at each new episode;
/// `avoid_teammates` gives it what each robot's exploration module last received of its teammates.
TeamPolicy frontier_policy(const config::WorldConfig& world, std::uint64_t seed, bool avoid_teammates = false,
                           FrontierAssignment assignment = FrontierAssignment::kNearest);

}  // namespace mapless
