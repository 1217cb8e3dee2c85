#include "mapless/agent/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "mapless/common/status.hpp"

namespace mapless {

Trajectory::Trajectory(int k, config::TrajectoryMethod method) : k_(k), method_(method) {
  if (k < 2) throw BuildError("trajectory: k = " + std::to_string(k) + " points, at least 2 are needed");
  if (method != config::DROP_RANDOM && method != config::FIFO && method != config::MERGE_LAST) {
    throw BuildError("trajectory: unknown method " + std::to_string(static_cast<int>(method)));
  }
  values_.assign(2 * static_cast<size_t>(k), 0.0f);
  fresh_ = std::clamp(static_cast<int>(std::ceil(0.2 * k)), 1, k - 1);
}

void Trajectory::reset(Point2 start) {
  std::fill(values_.begin(), values_.end(), 0.0f);
  set(0, start);
  size_ = 1;
  middle_ = 0;
}

void Trajectory::remove_and_push_front(int i, Point2 p) {
  // Points 0 .. i-1 move one slot older, overwriting point i.
  std::copy_backward(values_.begin(), values_.begin() + 2 * i, values_.begin() + 2 * (i + 1));
  set(0, p);
}

void Trajectory::push(Point2 p, Rng& rng) {
  if (size_ < k_) {
    remove_and_push_front(size_, p);
    ++size_;
    if (size_ == k_) middle_ = k_ - 1 - fresh_;
    return;
  }
  switch (method_) {
    case config::FIFO:
      remove_and_push_front(k_ - 1, p);
      return;
    case config::DROP_RANDOM:
      remove_and_push_front(static_cast<int>(rng.uniform_int(static_cast<std::uint32_t>(k_ - 1))), p);
      return;
    case config::MERGE_LAST:
    default: {
      const int capacity = k_ - 1 - fresh_;
      if (capacity == 0) {
        remove_and_push_front(fresh_ - 1, p);
        return;
      }
      if (middle_ == capacity) {
        const int merged = (capacity + 1) / 2;
        for (int m = 0; m < merged; ++m) {
          const Point2 a = point(fresh_ + 2 * m);
          const Point2 b = 2 * m + 1 < capacity ? point(fresh_ + 2 * m + 1) : a;
          set(fresh_ + m, {(a.x + b.x) * 0.5f, (a.y + b.y) * 0.5f});
        }
        for (int m = merged; m < capacity; ++m) set(fresh_ + m, {0.0f, 0.0f});
        middle_ = merged;
      }
      // The oldest fresh point enters the middle region; everything newer moves one slot older.
      remove_and_push_front(fresh_ + middle_, p);
      ++middle_;
      return;
    }
  }
}

void merge_others(std::span<const std::span<const float>> others, int k_out, Rng& rng, std::span<float> out,
                  MergeScratch& scratch) {
  std::fill(out.begin(), out.end(), 0.0f);
  const size_t want = std::min(out.size(), 2 * static_cast<size_t>(k_out));
  if (others.size() == 1) {
    const auto& v = others[0];
    std::copy_n(v.begin(), std::min(v.size(), want), out.begin());
    return;
  }
  // Duplicates are found with an open-addressing table of the points' keys, at most half full:
  // linear in the points, where comparing each with those kept was quadratic (4 % of all CPU
  // time with 8 agents).
  size_t total = 0;
  for (const auto& v : others) total += v.size() / 2;
  size_t slots = 16;
  while (slots < 2 * total) slots *= 2;
  auto& table = scratch.table;
  if (table.size() < slots) table.assign(slots, {});
  if (++scratch.call == 0) {  // wrapped: stamps of 4 billion calls back would look current
    for (auto& slot : table) slot.stamp = 0;
    scratch.call = 1;
  }
  const std::uint32_t now = scratch.call;
  auto& points = scratch.points;
  points.clear();
  for (const auto& v : others) {
    for (size_t i = 0; i + 1 < v.size(); i += 2) {
      const Point2 p{v[i], v[i + 1]};
      if (p.x == 0.0f && p.y == 0.0f) continue;  // empty slot
      if (std::isnan(p.x) || std::isnan(p.y)) {  // equal to nothing, as with ==
        points.push_back(p);
        continue;
      }
      // -0 and +0 have one key, so equal keys are exactly equal points.
      const std::uint64_t key = point_key(p);
      for (size_t h = point_hash(p) & (slots - 1);; h = (h + 1) & (slots - 1)) {
        MergeScratch::Slot& slot = table[h];
        if (slot.stamp != now) {
          points.push_back(p);
          slot = {key, now};
          break;
        }
        if (slot.key == key) break;
      }
    }
  }
  // Keep a uniform random subset of k_out points in their order (selection sampling). The draws
  // come from a copy of the generator, handed back after: with `rng` itself the compiler stored
  // its state to memory as one vector after each draw and read it back as four words before the
  // next, a store-forwarding stall per point that was three quarters of this function's time.
  const size_t n = points.size();
  size_t needed = std::min(n, static_cast<size_t>(k_out));
  size_t written = 0;
  Rng draws = rng;
  // Each point is written at the next free place and kept by counting it, without a branch: the
  // draws are random, and a mispredicted branch per point was a fifth of this function's time. A
  // point not kept is overwritten by the next one kept; the loop ends with the last one kept.
  for (size_t i = 0; i < n && needed > 0; ++i) {
    const size_t remaining = n - i;
    const size_t keep = draws.uniform_int(static_cast<std::uint32_t>(remaining)) < needed ? 1 : 0;
    out[2 * written] = points[i].x;
    out[2 * written + 1] = points[i].y;
    written += keep;
    needed -= keep;
  }
  rng = draws;
}

}  // namespace mapless
