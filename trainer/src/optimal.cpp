#include "mapless/trainer/optimal.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_set>

namespace mapless {
namespace {

// Coverage of each reachable cell as a bit set over reachable slots.
std::vector<std::uint64_t> slot_coverage(const MapModel& m) {
  const auto cells = m.reachable_cells();
  std::vector<int> slot_of(static_cast<size_t>(m.grid().num_cells()), -1);
  for (size_t s = 0; s < cells.size(); ++s) slot_of[static_cast<size_t>(cells[s])] = static_cast<int>(s);
  std::vector<std::uint64_t> out(cells.size(), 0);
  for (size_t s = 0; s < cells.size(); ++s) {
    for (const MaskWord& w : m.coverage(cells[s])) {
      const int row = w.word / m.words_per_row(), base = (w.word % m.words_per_row()) * 64;
      for (std::uint64_t bits = w.bits; bits; bits &= bits - 1) {
        const int x = base + std::countr_zero(bits);
        out[s] |= std::uint64_t{1} << slot_of[static_cast<size_t>(m.grid().index(x, row))];
      }
    }
  }
  return out;
}

}  // namespace

Result<int> optimal_exploration_steps(const MapModel& m, Cell start, double rate) {
  if (m.num_reachable() > 64) {
    return Status::invalid_argument(m.grid().source + ": " + std::to_string(m.num_reachable()) +
                                    " reachable cells; the exact search handles at most 64");
  }
  if (!m.grid().in_bounds(start.x, start.y) || !m.is_reachable(m.grid().index(start.x, start.y))) {
    return Status::invalid_argument("start cell is not reachable");
  }
  const auto cells = m.reachable_cells();
  const auto cover = slot_coverage(m);
  std::vector<int> slot_of(static_cast<size_t>(m.grid().num_cells()), -1);
  for (size_t s = 0; s < cells.size(); ++s) slot_of[static_cast<size_t>(cells[s])] = static_cast<int>(s);
  const int need = static_cast<int>(std::ceil(rate * m.num_reachable() - 1e-9));
  struct Node {
    int slot;
    std::uint64_t seen;
    int steps;
  };
  auto key = [](int slot, std::uint64_t seen) { return seen * 131 + static_cast<std::uint64_t>(slot); };
  const int s0 = slot_of[static_cast<size_t>(m.grid().index(start.x, start.y))];
  std::deque<Node> queue{{s0, cover[static_cast<size_t>(s0)], 0}};
  std::unordered_set<std::uint64_t> visited{key(s0, cover[static_cast<size_t>(s0)])};
  while (!queue.empty()) {
    const Node n = queue.front();
    queue.pop_front();
    if (std::popcount(n.seen) >= need) return n.steps;
    const int c = cells[static_cast<size_t>(n.slot)];
    const int x = c % m.grid().width, y = c / m.grid().width;
    for (int a = 0; a < kNumActions; ++a) {
      const int nx = x + kActionDx[a], ny = y + kActionDy[a];
      if (!m.grid().is_free(nx, ny)) continue;
      const int ns = slot_of[static_cast<size_t>(m.grid().index(nx, ny))];
      if (ns < 0) continue;
      const std::uint64_t seen = n.seen | cover[static_cast<size_t>(ns)];
      if (visited.insert(key(ns, seen)).second) queue.push_back({ns, seen, n.steps + 1});
    }
  }
  return Status::internal("rate not reachable");
}

Result<std::vector<int>> optimal_exploration_steps_all(const MapModel& m, double rate) {
  std::vector<int> out;
  for (int c : m.reachable_cells()) {
    auto r = optimal_exploration_steps(m, {c % m.grid().width, c / m.grid().width}, rate);
    if (!r.ok()) return r.status();
    out.push_back(r.value());
  }
  return out;
}

}  // namespace mapless
