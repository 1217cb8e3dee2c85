#include "mapless/agent/trajectory.hpp"

#include <algorithm>
#include <cmath>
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
                  std::vector<Point2>& scratch) {
  std::fill(out.begin(), out.end(), 0.0f);
  const size_t want = std::min(out.size(), 2 * static_cast<size_t>(k_out));
  if (others.size() == 1) {
    const auto& v = others[0];
    std::copy_n(v.begin(), std::min(v.size(), want), out.begin());
    return;
  }
  scratch.clear();
  for (const auto& v : others) {
    for (size_t i = 0; i + 1 < v.size(); i += 2) {
      const Point2 p{v[i], v[i + 1]};
      if (p.x == 0.0f && p.y == 0.0f) continue;  // empty slot
      if (std::find(scratch.begin(), scratch.end(), p) == scratch.end()) scratch.push_back(p);
    }
  }
  // Keep a uniform random subset of k_out points in their order (selection sampling).
  const size_t n = scratch.size();
  size_t needed = std::min(n, static_cast<size_t>(k_out));
  size_t written = 0;
  for (size_t i = 0; i < n && needed > 0; ++i) {
    const size_t remaining = n - i;
    if (rng.uniform_int(static_cast<std::uint32_t>(remaining)) < needed) {
      out[2 * written] = scratch[i].x;
      out[2 * written + 1] = scratch[i].y;
      ++written;
      --needed;
    }
  }
}

}  // namespace mapless
