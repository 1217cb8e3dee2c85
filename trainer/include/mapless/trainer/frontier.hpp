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

  enum : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };
  std::uint8_t cell(int x, int y) const { return grid_[static_cast<size_t>(y * width_ + x)]; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void integrate(const RobotStep& robot, Cell at);
  // Adds evidence (+ occupied, - free) to cell i and updates its state.
  void mark(int i, int evidence);
  static constexpr int kEvidenceMax = 20;
  static constexpr int kHitEvidence = 3;
  static constexpr float kHitMarginM = 0.1f;
  // Where a robot thinks it is: the team frame's origin plus its given pose, in cells.
  Cell believed_cell(const RobotStep& robot) const;
  int index(int x, int y) const { return y * width_ + x; }
  bool in(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  bool is_frontier(int i) const;
  // Marks (seen_ == epoch_) the cells robot r's search goes around: its teammates' true cells, or
  // the cells within one cell of what it heard of them; returns the moves that keep out of those.
  std::uint8_t block_teammates(int r, int start, const HeardPositions* heard);
  // MinPos or the utility discount: a full search from every robot, then the assignment.
  void act_coordinated(const StepResult& state, std::span<Action> actions, const HeardPositions* heard);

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
};

/// A TeamPolicy running a FrontierPlanner, with a fresh grid of the map's size at each new episode;
/// `avoid_teammates` gives it what each robot's exploration module last received of its teammates.
TeamPolicy frontier_policy(const config::WorldConfig& world, std::uint64_t seed, bool avoid_teammates = false,
                           FrontierAssignment assignment = FrontierAssignment::kNearest);

}  // namespace mapless
