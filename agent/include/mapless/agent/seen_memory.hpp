#pragma once
// A bounded memory of what was seen, with no map: K viewpoints (a position and the scan compressed
// to S sector ranges, a star-shaped polygon) whose union answers "was this point seen?", and the
// openings on the edge of that union where the laser saw free space go on. Every set has a fixed
// capacity, so the memory's size and its message do not depend on the building's area. Plain C++.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "mapless/agent/trajectory.hpp"
#include "mapless/common/types.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// A point past the edge of the seen region that the laser saw free: somewhere to go.
struct Opening {
  /// Where it is, team frame, metres.
  Point2 position;
  /// Where the robot stood when its laser saw it: the straight line from there to `position` is free.
  Point2 anchor;
  /// Unseen area of the disc of seen.opening_radius_m around it, square metres.
  float utility_m2 = 0.0f;
};

/// The fixed point of a memory's message, as it travels packed (the DDS Trajectory's SeenMemory):
/// positions in steps of kSeenPositionStepM as 16-bit integers (+-819 m: a 4096-cell map at
/// 0.2 m a cell), sector ranges as bytes. The message
/// of write_message() holds these values already, so a teammate merges the same numbers in one
/// process and over DDS.
inline constexpr float kSeenPositionStepM = 0.025f;
/// A position (metres) in position steps, rounded to the nearest and held within 16 bits.
std::int16_t seen_position_to_wire(float m);
/// The position (metres) of a value in position steps.
inline float seen_position_from_wire(std::int16_t steps) { return static_cast<float>(steps) * kSeenPositionStepM; }

/// The most viewpoints and openings a memory may keep (exploration.seen.viewpoints, .openings).
inline constexpr int kMaxSeenMemoryViewpoints = 1024;
inline constexpr int kMaxSeenMemoryOpenings = 256;
/// The most of a memory's viewpoints a policy's state may read (exploration.seen.state_viewpoints).
inline constexpr int kMaxStateViewpoints = 256;

/// The memory of one robot: its own viewpoints and openings and those its teammates sent.
class SeenMemory {
 public:
  /// `radius_m`: the distance within which the laser's rays count as seen (the world's
  /// exploration radius). Throws BuildError on a config outside its ranges (config.viewpoints > 0).
  SeenMemory(const config::SeenConfig& config, double radius_m);

  /// Forgets everything (a new episode).
  void reset();
  /// Takes a scan at `position` (team frame, metres): keeps it as a viewpoint by the keep rule
  /// (it adds at least min_gain_m2 of unseen area, or it covers an open opening; when full it
  /// replaces the viewpoint that the others cover most, if it adds more than that one does alone),
  /// finds the scan's openings, and drops the openings now seen or worth too little. Returns
  /// whether the scan was kept.
  bool observe(std::span<const float, kNumBeams> scan_m, Point2 position);
  /// Whether `p` lies inside the polygon of a kept viewpoint.
  bool seen(Point2 p) const;
  /// Area of the polygon that no kept viewpoint covers, m^2 (sampled): what keeping it would add.
  /// `ranges` are S bytes (seen.sectors) as compress() writes them.
  float unseen_area_m2(Point2 position, std::span<const std::uint8_t> ranges) const;

  /// Compresses a scan into S bytes: each sector's sector_quantile of its beams' ranges, cut at
  /// the radius, over the radius in 255 steps; 255 only when that quantile reaches
  /// seen.free_beyond_m past the radius (254 at most otherwise), with free_beyond_m > 0.
  void compress(std::span<const float, kNumBeams> scan_m, std::span<std::uint8_t> out) const;

  int capacity() const { return capacity_; }
  int sectors() const { return sectors_; }
  int viewpoint_count() const { return static_cast<int>(positions_.size()); }
  Point2 viewpoint(int i) const { return positions_[static_cast<size_t>(i)]; }
  /// Range of sector s of viewpoint i, metres.
  float sector_range_m(int i, int s) const;
  /// Whether sector s of viewpoint i saw free space go on past the radius: its top byte with
  /// seen.free_beyond_m > 0, a range within 5 cm of the radius with 0.
  bool free_beyond(int i, int s) const;
  /// Range of viewpoint i's polygon in the direction of `p`, metres (the sector p falls in).
  float range_towards_m(int i, Point2 p) const;
  /// Largest range of viewpoint i's polygon, metres: no range_towards_m(i, p) is larger.
  float max_range_m(int i) const { return range_m(max_range_[static_cast<size_t>(i)]); }
  std::span<const Opening> openings() const { return openings_; }
  int opening_capacity() const { return opening_capacity_; }
  float radius_m() const { return radius_m_; }

  /// Viewpoints a message carries: seen.broadcast_viewpoints, or all K.
  int broadcast_capacity() const { return broadcast_; }
  /// Floats of the message this memory broadcasts (fixed: it depends on the config only).
  int message_size() const { return 2 + broadcast_ * (2 + sectors_) + opening_capacity_ * 4; }
  /// Bytes of that message on a wire that packs it: positions as 16-bit position steps, ranges
  /// as bytes, two 16-bit counts. (A DDS Trajectory adds its sequences' lengths and alignment:
  /// `mapless bench dds` measures it.)
  int message_bytes() const { return 4 + broadcast_ * (4 + sectors_) + opening_capacity_ * 8; }
  /// Writes the next message: viewpoint count, B x (x, y, S ranges), opening count, M x (x, y,
  /// anchor x, anchor y); unused slots zero; positions on the wire's fixed point. (An opening's
  /// utility is not sent: a teammate weighs it against its own memory.) `out` holds message_size() floats. When more
  /// than B viewpoints are kept, each call sends the next B of them in turn (call it once a tick).
  void write_message(std::span<float> out);
  /// Merges a teammate's message: its viewpoints go through the keep rule (ones already kept are
  /// skipped), its openings through the opening rules. Returns false (and merges nothing) when
  /// the message is malformed: another size, counts out of range, a range over 255 or a value
  /// that is not finite.
  bool merge(std::span<const float> message);

 private:
  bool keep(Point2 position, std::span<const std::uint8_t> ranges);
  // keep() with the polygon's unseen area already known (`gain_m2`, as unseen_area_m2 gives it).
  bool keep_with_gain(Point2 position, std::span<const std::uint8_t> ranges, float gain_m2);
  void consider_opening(const Opening& o);
  // Unseen share of the disc around p (0..1) and its unseen area.
  float unseen_share(Point2 p, float* area_m2) const;
  void refresh_openings();
  int sector_of(float dx, float dy) const;
  // The kept viewpoints whose polygons (with the margin) can reach a point within extent_m of
  // `at`, nearest first, into `out`.
  void near_viewpoints(Point2 at, float extent_m, std::vector<int>& out) const;
  // How far from its position viewpoint j can answer "inside": its largest range, the margin and
  // a rounding allowance, metres.
  float reach_m(int j) const;
  bool inside(int i, Point2 p, float margin_m) const;
  bool inside_polygon(Point2 v, std::span<const std::uint8_t> ranges, Point2 p, float margin_m) const;
  // The samples of the polygon at v with these ranges into samples_ (their points and radii); with
  // outermost_only, only the last sample of each ray.
  void polygon_samples(Point2 v, std::span<const std::uint8_t> ranges, bool outermost_only = false) const;
  // Marks which of samples_' points some polygon of `candidates` holds (the test of inside());
  // returns how many none holds.
  size_t cover_samples(std::span<const int> candidates) const;
  // The sampled area of samples_' polygon that no polygon of `candidates` holds, m^2.
  float uncovered_area_m2(std::span<const int> candidates) const;
  // The other kept viewpoints whose polygons can reach into viewpoint i's, nearest first (in
  // scratch_near_).
  const std::vector<int>& others_near(int i) const;
  // Area of viewpoint i covered by no other kept viewpoint, m^2 (cached).
  float unique_area_m2(int i) const;
  // Whether unique_area_m2(i) is 0 (every sample of it covered by another), stopping at the first
  // sample that is not; cached as unique_area_m2 is.
  bool fully_covered(int i) const;
  // Marks the cached own areas of the viewpoints that can overlap a polygon at `at` whose largest
  // range is `max_range` (a byte) as stale, and logs the change (changed_near_since).
  void changed(Point2 at, std::uint8_t max_range);
  // Whether a kept viewpoint whose polygon can reach within extent_m of `p` was added or removed
  // after version `since` (true when the log no longer reaches back that far): what a polygon's
  // unseen area or an opening's share asked at `since` depends on is otherwise the same.
  bool changed_near_since(Point2 p, float extent_m, std::uint64_t since) const;
  // A sector range byte in metres (inline: asked in the loops over every kept viewpoint).
  float range_m(std::uint8_t range) const { return static_cast<float>(range) / 255.0f * radius_m_; }

  int capacity_, sectors_, opening_capacity_, broadcast_;
  int cursor_ = 0;  // the first kept viewpoint of the next message
  float quantile_, min_gain_m2_, merge_m_, opening_radius_m_, min_share_, free_beyond_m_;
  float radius_m_;
  std::vector<Point2> positions_;
  std::vector<std::uint8_t> ranges_;  // S per kept viewpoint
  // Per kept viewpoint, its smallest and largest sector range (bytes): a point nearer than the
  // one is inside its polygon and one further than the other is not, with no sector to find.
  std::vector<std::uint8_t> min_range_, max_range_;
  std::vector<Opening> openings_;
  // Each kept viewpoint's area that no other covers (unique_area_m2), cached until a viewpoint
  // near it changes.
  // kUniqueExact: unique_m2_ holds it; kUniquePositive: above 0, not computed (fully_covered).
  static constexpr std::uint8_t kUniqueStale = 0, kUniqueExact = 1, kUniquePositive = 2;
  mutable std::vector<std::uint8_t> unique_state_;
  mutable std::vector<float> unique_m2_;
  mutable std::vector<int> scratch_near_;
  mutable std::vector<std::pair<float, int>> scratch_by_distance_;
  mutable std::vector<float> scratch_d2_;              // near_viewpoints' distances, m^2
  mutable std::vector<std::int32_t> scratch_reaches_;  // and whether each reaches
  // Counts the changes of the kept viewpoints: a polygon's unseen area is the same at the same count.
  std::uint64_t version_ = 1;
  // Teammates' viewpoints refused by the keep rule, by a hash of their position (one per slot,
  // the newest), each with its ranges (S bytes a slot in rejected_ranges_), the version then and
  // its unseen area then (the openings it might cover are asked again: they change more often).
  struct Rejected {
    Point2 position;
    std::uint64_t version = 0;  // 0: empty
    float gain_m2 = 0.0f;
  };
  std::vector<Rejected> rejected_;
  std::vector<std::uint8_t> rejected_ranges_;
  // Where the kept viewpoints changed, newest last in a ring: each change's position and the
  // version it made. The version of the last reset() is where the log begins.
  struct Change {
    Point2 at;
    float reach_m = 0.0f;  // how far from `at` the polygon could answer "inside" (reach_m(j))
    std::uint64_t version = 0;
  };
  std::vector<Change> changes_;
  std::uint64_t changes_written_ = 0;
  std::uint64_t reset_version_ = 1;
  // Per kept opening, the version at which its seen test and unseen share were last taken.
  std::vector<std::uint64_t> opening_checked_;
  // Teammates' openings refused as seen or as worth too little, by a hash of their position, with
  // the version then (0: empty).
  struct RefusedOpening {
    Point2 position;
    std::uint64_t version = 0;
  };
  std::vector<RefusedOpening> refused_openings_;
  std::vector<std::uint8_t> scratch_ranges_;
  mutable std::vector<float> scratch_beams_;  // compress()'s working copy of a sector's beams
  // The points of one area question (a polygon's or an opening disc's samples) and the working
  // arrays of cover_samples: the samples still open, packed, and each one's answer.
  struct Samples {
    std::vector<float> x, y, r;
    std::vector<std::uint8_t> covered;
    std::vector<std::int32_t> in;
    std::vector<int> open;
    std::vector<float> ox, oy, range_m;
  };
  mutable Samples samples_;
  std::vector<float> sample_r_;   // the sampled radii along a ray, up to the radius, metres
  std::vector<Point2> ray_dirs_;  // the sampled rays' directions, two per sector (uncovered_area_m2)
};

}  // namespace mapless
