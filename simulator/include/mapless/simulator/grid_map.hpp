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
  /// Read from an image (a ROS map), whose outside may be free space, rather than drawn cell by cell.
  bool from_image = false;
  /// What the reading's cleaning changed (MapReading), one line each, for the user: empty when
  /// nothing was asked or nothing changed.
  std::vector<std::string> cleaning;
  /// Cells whose value the cleaning changed (grid indices), for a preview.
  std::vector<int> cleaned_cells;
  /// Where the grid lies in the map's own frame (a ROS map's `origin`): the map-frame position of
  /// the grid's bottom-left corner, metres, and the grid's rotation there, radians counterclockwise.
  /// Zero for ASCII grids and generated buildings.
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  double origin_yaw_rad = 0.0;

  bool in_bounds(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// Outside the map counts as obstacle.
  bool is_free(int x, int y) const { return in_bounds(x, y) && occupied[index(x, y)] == 0; }
  int index(int x, int y) const { return y * width + x; }
  int num_cells() const { return width * height; }
};

/// How a ROS map's pixels are read beyond what its YAML says: what a user sets for a noisy SLAM map.
/// Every field off by default; the experiment's world.map_reading fills it.
struct MapReading {
  /// Unknown pixels (between free_thresh and occupied_thresh; raw values over 100) read as free
  /// instead of obstacle.
  bool unknown_is_free = false;
  /// Groups of pixels that are not free (8-connected) with an area below this, m^2, read as free:
  /// the specks of a SLAM map. 0 = off.
  double remove_specks_below_m2 = 0.0;
  /// Gaps up to this wide between pixels that are not free, metres, are closed (a morphological
  /// closing by a square): the holes in a SLAM map's walls. It closes doors as narrow too. 0 = off.
  double close_gaps_up_to_m = 0.0;
  bool any() const { return unknown_is_free || remove_specks_below_m2 > 0 || close_gaps_up_to_m > 0; }
};
/// Largest values a MapReading takes.
inline constexpr double kMaxSpeckAreaM2 = 10.0;
inline constexpr double kMaxClosedGapM = 2.0;

/// A position in a map's own frame, metres.
struct MapFramePoint {
  double x_m = 0.0;
  double y_m = 0.0;
};
/// The map-frame position of a cell's centre, by the grid's origin.
MapFramePoint cell_centre_in_map_frame(const GridMap& map, Cell cell);
/// The cell holding a map-frame position (metres); it may lie outside the grid (check in_bounds).
Cell map_frame_to_cell(const GridMap& map, double x_m, double y_m);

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
/// `origin` [x, y, yaw] is the map-frame pose of the image's bottom-left corner, as map_server
/// means it; the grid's bottom-left corner lies below it by what the last row of cells reaches past
/// the image, turned by yaw. `reading` may read unknown space as free and clean the image (specks,
/// gaps in walls) before it is put on the grid; each change is reported in `cleaning`.
Result<GridMap> load_ros_map(const std::string& yaml_path, const MapReading& reading = {});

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
/// `reading` applies to ROS maps only.
Result<GridMap> load_map(const std::string& path, const MapReading& reading = {});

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

/// The warnings a map deserves (empty when none): its reachable area touches the map's edge, or,
/// for a map read from an image, fills nearly all of it (over 90 %), either of which suggests an
/// outside rather than a building (an open hall drawn cell by cell may fill 93 %).
std::vector<std::string> map_warnings(const GridMap& map, const MapSummary& summary);

/// Renders a grid back to ASCII ('#' and '.'), top row first; the inverse of parse_ascii_map.
std::string to_ascii(const GridMap& map);

}  // namespace mapless
