#pragma once
// Generated buildings: seeded, deterministic floor plans of rooms, corridors and open halls, for
// training and testing on maps no one drew. Plain C++, no middleware.

#include <cstdint>
#include <string>

#include "mapless/common/status.hpp"
#include "mapless/simulator/grid_map.hpp"

namespace mapless {

/// What kind of floor plan to generate.
enum class BuildingKind : std::uint8_t {
  kRooms,      // rooms of 6 to 16 cells a side, split by walls with one door each
  kCorridors,  // narrow rooms along long walls: corridors with rooms off them
  kHall,       // one open hall with clutter
};

/// The building's name in files and on command lines ("rooms", "corridors", "hall").
const char* to_string(BuildingKind kind);
/// Parses a name of to_string(); kInvalidArgument names the allowed ones.
Result<BuildingKind> building_kind(const std::string& name);

/// A building to generate. Sizes in cells (0.2 m), the outer wall included.
struct BuildingSpec {
  int width = 40;   // [20, 4096]
  int height = 30;  // [15, 4096]
  BuildingKind kind = BuildingKind::kRooms;
  /// Doors are this many cells wide, each drawn in [min, max]; within [1, 8], min <= max.
  int min_door_cells = 2;
  int max_door_cells = 4;
  /// Share of the free cells covered by clutter (boxes of 1 x 1 to 2 x 2 cells), in [0, 0.2].
  double clutter = 0.02;
};

/// Generates `spec` from `seed`: the same spec and seed give the same grid on any platform. The
/// border is wall; every free cell is reachable from every other (4-connected): pockets that walls
/// or clutter closed off are filled. kInvalidArgument names the field that is out of its range.
Result<GridMap> generate_building(const BuildingSpec& spec, std::uint64_t seed);

/// Parses "WxH" (whole numbers of up to 6 digits, nothing else) into width and height in cells;
/// false if `text` is not of that form (the ranges are generate_building's to check).
bool parse_building_size(const std::string& text, int& width, int& height);

/// The building a map name "generated:KIND_WxH_SEED" stands for (default doors and clutter), its
/// source set to the name: what `mapless generate-maps --kind KIND --size WxH --seed SEED` writes.
/// kInvalidArgument names the name and what in it is wrong.
Result<GridMap> generate_named_building(const std::string& name);

}  // namespace mapless
