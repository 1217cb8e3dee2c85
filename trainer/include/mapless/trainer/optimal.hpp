#pragma once
// The best possible exploration: the fewest steps that reach a rate from a start cell, by
// breadth-first search over (cell, explored set). Exact; for maps of at most 64 reachable cells.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/simulator/map_model.hpp"
#include "mapless/simulator/world.hpp"

namespace mapless {

/// The exact search on one map: from a cell and the cells already explored, the fewest single-robot
/// steps until the explored reachable cells reach ceil(rate * reachable), and a first move of such
/// a shortest tour (walls only stop rays; the map's exploration radius applies). Searches are
/// remembered, so that asking again from the same state costs a look-up.
class OptimalSearch {
 public:
  /// The fewest steps and a first move (-1 when the rate is reached already).
  struct Answer {
    int steps = 0;
    int move = -1;
  };
  /// Fails for maps of more than 64 reachable cells.
  static Result<OptimalSearch> make(const MapModel& map, double rate);

  /// From `at` with `explored` (bit s = reachable_cells()[s] explored) explored before it; the
  /// cells `at` covers are added. Fails for a cell that is not reachable.
  Result<Answer> from(Cell at, std::uint64_t explored);
  /// The reachable cells the world has explored, as the bits `from` takes.
  std::uint64_t explored_slots(const World& world) const;
  /// The map searched (a world on another map needs another search).
  const MapModel& map() const { return *map_; }

 private:
  OptimalSearch(const MapModel& map, int need);
  struct Key {
    std::uint64_t seen;
    int slot;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<std::uint64_t>{}(k.seen * 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(k.slot));
    }
  };
  const MapModel* map_;
  int need_;
  std::vector<int> cells_, slot_of_;
  std::vector<std::uint64_t> cover_;
  std::unordered_map<Key, Answer, KeyHash> memo_;
};

/// Fewest single-robot steps from `start` until the explored reachable cells reach
/// ceil(rate * reachable) (walls only stop rays; the map's exploration radius applies).
/// Fails for maps of more than 64 reachable cells or a start that is not reachable.
Result<int> optimal_exploration_steps(const MapModel& map, Cell start, double rate);

/// optimal_exploration_steps from every reachable cell, in reachable_cells() order.
Result<std::vector<int>> optimal_exploration_steps_all(const MapModel& map, double rate);

}  // namespace mapless
