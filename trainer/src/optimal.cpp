#include "mapless/trainer/optimal.hpp"

#include <bit>
#include <cmath>
#include <deque>
#include <unordered_set>

namespace mapless {

Result<OptimalSearch> OptimalSearch::make(const MapModel& m, double rate) {
  if (m.num_reachable() > 64) {
    return Status::invalid_argument(m.grid().source + ": " + std::to_string(m.num_reachable()) +
                                    " reachable cells; the exact search handles at most 64");
  }
  return OptimalSearch(m, static_cast<int>(std::ceil(rate * m.num_reachable() - 1e-9)));
}

OptimalSearch::OptimalSearch(const MapModel& m, int need) : map_(&m), need_(need), cells_(m.reachable_cells().begin(), m.reachable_cells().end()) {
  slot_of_.assign(static_cast<size_t>(m.grid().num_cells()), -1);
  for (size_t s = 0; s < cells_.size(); ++s) slot_of_[static_cast<size_t>(cells_[s])] = static_cast<int>(s);
  // Coverage of each reachable cell as a bit set over reachable slots.
  cover_.assign(cells_.size(), 0);
  for (size_t s = 0; s < cells_.size(); ++s) {
    for (const MaskWord& w : m.coverage(cells_[s])) {
      const int row = w.word / m.words_per_row(), base = (w.word % m.words_per_row()) * 64;
      for (std::uint64_t bits = w.bits; bits; bits &= bits - 1) {
        const int x = base + std::countr_zero(bits);
        cover_[s] |= std::uint64_t{1} << slot_of_[static_cast<size_t>(m.grid().index(x, row))];
      }
    }
  }
}

std::uint64_t OptimalSearch::explored_slots(const World& world) const {
  std::uint64_t out = 0;
  const int w = map_->grid().width;
  for (size_t s = 0; s < cells_.size(); ++s) {
    if (world.is_explored({cells_[s] % w, cells_[s] / w})) out |= std::uint64_t{1} << s;
  }
  return out;
}

Result<OptimalSearch::Answer> OptimalSearch::from(Cell at, std::uint64_t explored) {
  const GridMap& g = map_->grid();
  if (!g.in_bounds(at.x, at.y) || !map_->is_reachable(g.index(at.x, at.y))) {
    return Status::invalid_argument("start cell is not reachable");
  }
  const int s0 = slot_of_[static_cast<size_t>(g.index(at.x, at.y))];
  const std::uint64_t seen0 = explored | cover_[static_cast<size_t>(s0)];
  if (const auto it = memo_.find({seen0, s0}); it != memo_.end()) return it->second;
  struct Node {
    int slot;
    std::uint64_t seen;
    int steps, first;
  };
  std::deque<Node> queue{{s0, seen0, 0, -1}};
  std::unordered_set<Key, KeyHash> visited{{seen0, s0}};
  while (!queue.empty()) {
    const Node n = queue.front();
    queue.pop_front();
    if (std::popcount(n.seen) >= need_) {
      const Answer a{n.steps, n.first};
      memo_.emplace(Key{seen0, s0}, a);
      return a;
    }
    const int c = cells_[static_cast<size_t>(n.slot)];
    const int x = c % g.width, y = c / g.width;
    for (int a = 0; a < kNumActions; ++a) {
      const int nx = x + kActionDx[a], ny = y + kActionDy[a];
      if (!g.is_free(nx, ny)) continue;
      const int ns = slot_of_[static_cast<size_t>(g.index(nx, ny))];
      if (ns < 0) continue;
      const std::uint64_t seen = n.seen | cover_[static_cast<size_t>(ns)];
      if (visited.insert({seen, ns}).second) queue.push_back({ns, seen, n.steps + 1, n.first < 0 ? a : n.first});
    }
  }
  return Status::internal("rate not reachable");
}

Result<int> optimal_exploration_steps(const MapModel& m, Cell start, double rate) {
  auto search = OptimalSearch::make(m, rate);
  if (!search.ok()) return search.status();
  auto a = search->from(start, 0);
  if (!a.ok()) return a.status();
  return a->steps;
}

Result<std::vector<int>> optimal_exploration_steps_all(const MapModel& m, double rate) {
  auto search = OptimalSearch::make(m, rate);
  if (!search.ok()) return search.status();
  std::vector<int> out;
  for (int c : m.reachable_cells()) {
    auto r = search->from({c % m.grid().width, c / m.grid().width}, 0);
    if (!r.ok()) return r.status();
    out.push_back(r->steps);
  }
  return out;
}

}  // namespace mapless
