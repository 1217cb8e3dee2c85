#pragma once
// Occupancy grids of 0.2 m cells and their loaders (ASCII grids and ROS map_server YAML).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/common/types.hpp"

namespace mapless {

/// Largest width or height accepted, in cells (a guard against absurd files).
inline constexpr int kMaxMapSideCells = 4096;
/// The pixel sizes a ROS map may have, metres.
inline constexpr double kMinMapResolutionM = 0.001;
inline constexpr double kMaxMapResolutionM = 2.0;

/// A grid of kCellSizeM cells; cell (x, y) has x the column and y the row from the bottom.
struct GridMap {
  int width = 0;
  int height = 0;
  /// 1 = obstacle, 0 = free; index y * width + x.
  std::vector<std::uint8_t> occupied;
  /// Where the map came from, for messages.
  std::string source;
  /// How the loader read it onto the grid ("an ASCII grid", a ROS map's pixels and rule), for a
  /// user's preview (`mapless map-info`).
  std::string how_read;

  bool in_bounds(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// Outside the map counts as obstacle.
  bool is_free(int x, int y) const { return in_bounds(x, y) && occupied[index(x, y)] == 0; }
  int index(int x, int y) const { return y * width + x; }
  int num_cells() const { return width * height; }
};

/// Parses an ASCII grid: '#' obstacle, '.' free, one text line per row, the first line the top.
/// Errors name `source`, the line and column, and what was expected.
Result<GridMap> parse_ascii_map(std::string_view text, const std::string& source);

/// Reads an ASCII grid file.
Result<GridMap> load_ascii_map(const std::string& path);

/// Reads a ROS map_server map: YAML (image, resolution, origin, negate, occupied_thresh,
/// free_thresh, mode: trinary, scale or raw) and its PGM or PNG image, of any pixel size in
/// [kMinMapResolutionM, kMaxMapResolutionM]. The kCellSizeM grid covers the image from its
/// top-left corner. A pixel is free when the mode's value says so (below free_thresh); any other
/// pixel (occupied, unknown, between the thresholds) blocks the cell its centre lies in and every
/// cell whose centre it holds. A cell whose centre lies past the image is an obstacle. With pixels
/// that divide the cell, that is: a cell is an obstacle if any pixel of its block is not free.
Result<GridMap> load_ros_map(const std::string& yaml_path);

/// A ROS map's image as its file holds it (grey values, row 0 at the top), for pictures.
struct MapImage {
  int width = 0, height = 0;
  double resolution_m = 0;
  std::vector<std::uint8_t> pixels;
};
/// Reads and checks a ROS map's YAML and its image, as load_ros_map does, without the grid.
Result<MapImage> load_ros_map_image(const std::string& yaml_path);

/// Loads either format, chosen by extension (.yaml/.yml: ROS map; anything else: ASCII), or
/// generates the building a "generated:KIND_WxH_SEED" name stands for (generate_named_building).
Result<GridMap> load_map(const std::string& path);

/// One of the 8 symmetries of the square applied to `map`: bit 0 mirrors x, bit 1 mirrors y,
/// bit 2 swaps x and y (applied first). 0 is the identity. The source gets a " [symmetry k]" suffix.
GridMap transformed(const GridMap& map, int symmetry);

/// Grid indices of the largest 4-connected component of free cells, in search order (not sorted);
/// ties go to the component found first from index 0. Empty when no cell is free.
std::vector<int> largest_free_component(const GridMap& map);

/// What a map gives the robots, and what a user should check before a run.
struct MapSummary {
  int free_cells = 0;
  /// Cells of the largest 4-connected free component: where robots start, what the exploration
  /// rate counts.
  int reachable_cells = 0;
  /// 4-connected free components (the reachable one and the pockets robots never reach).
  int components = 0;
  /// Reachable cells on the grid's outermost rows and columns: a building closed by its walls has
  /// none; a map whose free space runs to its edge (a SLAM map with a hole in a wall, say) may have
  /// the outside as its reachable area.
  int reachable_on_edge = 0;
};
MapSummary summarize_map(const GridMap& map);

/// The warnings a map deserves (empty when none): its reachable area touches the map's edge, or
/// fills nearly all of it (over 90 %), either of which suggests an outside rather than a building.
std::vector<std::string> map_warnings(const GridMap& map, const MapSummary& summary);

/// Renders a grid back to ASCII ('#' and '.'), top row first; the inverse of parse_ascii_map.
std::string to_ascii(const GridMap& map);

}  // namespace mapless
