#pragma once
// The best possible exploration: the fewest steps that reach a rate from a start cell, by
// breadth-first search over (cell, explored set). Exact; for maps of at most 64 reachable cells.

#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/simulator/map_model.hpp"

namespace mapless {

/// Fewest single-robot steps from `start` until the explored reachable cells reach
/// ceil(rate * reachable) (walls only stop rays; the map's exploration radius applies).
/// Fails for maps of more than 64 reachable cells or a start that is not reachable.
Result<int> optimal_exploration_steps(const MapModel& map, Cell start, double rate);

/// optimal_exploration_steps from every reachable cell, in reachable_cells() order.
Result<std::vector<int>> optimal_exploration_steps_all(const MapModel& map, double rate);

}  // namespace mapless
