#pragma once
// The Bresenham line on the grid, shared by the laser's ray table and line-of-sight checks.

#include <cstdlib>

#include "mapless/common/types.hpp"

namespace mapless {

/// Calls `visit(offset)` for each cell of the Bresenham line from (0, 0) to (x1, y1), the start
/// excluded and the end included, nearest first, until `visit` returns false. Allocates nothing.
/// Returns whether the whole line was visited.
template <class Visit>
bool for_each_line_cell(int x1, int y1, Visit&& visit) {
  int x = 0, y = 0;
  const int dx = std::abs(x1), dy = -std::abs(y1);
  const int sx = x1 >= 0 ? 1 : -1, sy = y1 >= 0 ? 1 : -1;
  int err = dx + dy;
  while (x != x1 || y != y1) {
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
    if (!visit(Cell{x, y})) return false;
  }
  return true;
}

}  // namespace mapless
