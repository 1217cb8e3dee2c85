#pragma once
// Fixed-size trajectory vectors (section 5.2.1): the robot's own path and the others' combined.

#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "mapless/common/rng.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// A point of a trajectory in the team frame, metres.
struct Point2 {
  float x = 0.0f;
  float y = 0.0f;
  friend bool operator==(const Point2&, const Point2&) = default;
};

/// The point's coordinate bits as one 64-bit key: equal points (-0 and +0 alike), equal keys, and
/// for points that are not NaN the converse too. (Inline: the state assembly asks it for every
/// point, and a library's exported function is not inlined.)
inline std::uint64_t point_key(Point2 p) {
  const auto x = std::bit_cast<std::uint32_t>(p.x + 0.0f), y = std::bit_cast<std::uint32_t>(p.y + 0.0f);  // -0 as +0
  return (static_cast<std::uint64_t>(x) << 32) | y;
}
/// A hash of point_key(p), for tables of points.
inline std::uint32_t point_hash(Point2 p) {
  std::uint64_t h = point_key(p);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

/// The robot's own trajectory as k points, newest first, flattened to 2k numbers with zeros where
/// empty. Once more than k positions are known it is kept at k points by one of three methods:
/// - DROP_RANDOM: a uniformly drawn point is dropped, never the newest (current) nor the start;
/// - FIFO: the oldest point is dropped (the start is lost);
/// - MERGE_LAST: the newest ceil(0.2 k) slots hold the latest positions as they are, the last slot
///   keeps the start, and the slots between hold older positions; when they are full they are
///   merged pairwise (each pair replaced by its mean, oldest pair kept last), halving their count.
class Trajectory {
 public:
  /// k >= 2 points; throws BuildError otherwise.
  Trajectory(int k, config::TrajectoryMethod method);

  /// Starts a new trajectory at `start` (the first point; the rest zeros).
  void reset(Point2 start);
  /// Adds the robot's position after a step; `rng` is used by DROP_RANDOM only.
  void push(Point2 position, Rng& rng);

  int capacity() const { return k_; }
  /// Points held, newest first.
  int size() const { return size_; }
  Point2 point(int i) const { return {values_[2 * static_cast<size_t>(i)], values_[2 * static_cast<size_t>(i) + 1]}; }
  /// The 2k numbers x0, y0, x1, y1, ... newest first, zeros where empty.
  std::span<const float> values() const { return values_; }
  /// Slot i holds a point (rather than an empty zero slot).
  bool filled(int i) const {
    if (i < 0 || i >= k_) return false;
    if (size_ < k_) return i < size_;
    if (method_ != config::MERGE_LAST || i < fresh_ || i == k_ - 1) return true;
    return i < fresh_ + middle_;
  }

 private:
  void set(int i, Point2 p) {
    values_[2 * static_cast<size_t>(i)] = p.x;
    values_[2 * static_cast<size_t>(i) + 1] = p.y;
  }
  // Removes point i (shifting older points up) and puts `p` first.
  void remove_and_push_front(int i, Point2 p);

  int k_;
  config::TrajectoryMethod method_;
  int size_ = 0;
  int fresh_ = 0;   // MERGE_LAST: slots kept as they are
  int middle_ = 0;  // MERGE_LAST: points currently in the middle region
  std::vector<float> values_;
};

/// Working memory of merge_others(), kept between calls so that merging allocates nothing once warm.
struct MergeScratch {
  std::vector<Point2> points;  // the distinct points, in order
  // Open-addressing hash table of the points' coordinate bits: a slot is taken when its stamp is
  // the call's, so that a call empties the table by counting instead of clearing it (4 kB per
  // call with 8 robots, 5 % of an agent's CPU). Key and stamp share a slot: one cache line a probe.
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t stamp = 0;
  };
  std::vector<Slot> table;
  std::uint32_t call = 0;
};

/// Combines the other robots' trajectory vectors into one of `k_out` points (2 k_out numbers):
/// with one other robot its vector as is (cut or zero-padded to size); with more, the non-zero
/// points of all of them in robot order, duplicates removed, then uniformly drawn points dropped
/// until k_out remain. A robot not yet heard from is an empty span. Writes `out` (2 k_out numbers).
/// `scratch` is reused to avoid allocation. Linear in the number of points.
void merge_others(std::span<const std::span<const float>> others, int k_out, Rng& rng, std::span<float> out,
                  MergeScratch& scratch);

}  // namespace mapless
