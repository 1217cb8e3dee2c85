#pragma once
// Everything about a map that does not change during an episode, computed once and shared by
// every world on that map: Bresenham rays, the scan against walls of every free cell, and the
// cells each free cell sees within the exploration radius (as bit masks).

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/common/types.hpp"
#include "mapless/simulator/grid_map.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// The cells that each of the kNumBeams beams crosses from a cell centre, as offsets, up to a
/// maximum range. Bresenham rays are translation-invariant on the grid, so one table serves
/// every cell of every map.
class RayTable {
 public:
  /// Builds the rays for `range_m` (> 0, at most 20 m); throws BuildError otherwise.
  explicit RayTable(double range_m);

  double range_m() const { return range_m_; }
  /// Cells crossed by `beam` within range, nearest first (the start cell excluded).
  std::span<const Cell> offsets(int beam) const {
    return {offsets_.data() + static_cast<size_t>(beam) * max_steps_, static_cast<size_t>(steps_[beam])};
  }
  /// Distance in metres from the start cell's centre to the centre of each cell of offsets(beam).
  std::span<const float> distances_m(int beam) const {
    return {dist_m_.data() + static_cast<size_t>(beam) * max_steps_, static_cast<size_t>(steps_[beam])};
  }

  /// A beam that crosses a given offset, and at which step of its ray.
  struct Crossing {
    std::uint16_t beam;
    std::uint16_t step;
  };
  /// Largest |dx| or |dy| of any offset.
  int reach() const { return reach_; }
  /// Every (beam, step) whose ray crosses the offset (dx, dy); empty beyond reach().
  std::span<const Crossing> crossings(int dx, int dy) const;

 private:
  double range_m_;
  int max_steps_ = 0;
  int reach_ = 0;
  std::array<int, kNumBeams> steps_{};
  std::vector<Cell> offsets_;
  std::vector<float> dist_m_;
  std::vector<int> crossing_begin_;  // (2*reach+1)^2 + 1 prefix offsets into crossings_
  std::vector<Crossing> crossings_;
};

/// One 64-bit word of a coverage mask: bit b of word `word` stands for cell
/// (word % words_per_row) * 64 + b of row word / words_per_row.
struct MaskWord {
  std::int32_t word;
  std::uint64_t bits;
};

/// A map with its static caches. Robots live in the largest 4-connected free component
/// (the reachable area): spawns are drawn from it and exploration rate counts its cells.
class MapModel {
 public:
  /// Precomputes scans and coverage for every reachable cell. `rays` sets the laser range;
  /// `exploration_radius_m` is in [0, rays->range_m()]. Throws BuildError on bad arguments.
  MapModel(GridMap grid, std::shared_ptr<const RayTable> rays, double exploration_radius_m);

  const GridMap& grid() const { return grid_; }
  const RayTable& rays() const { return *rays_; }
  double exploration_radius_m() const { return exploration_radius_m_; }

  /// Free cells reachable from each other (the largest component): the rate's denominator.
  int num_reachable() const { return static_cast<int>(reachable_cells_.size()); }
  /// Grid indices of the reachable cells, ascending.
  std::span<const int> reachable_cells() const { return reachable_cells_; }
  bool is_reachable(int cell_index) const { return slot_[static_cast<size_t>(cell_index)] >= 0; }

  /// Scan against the walls only from a reachable cell, in metres (laser range where nothing is hit).
  std::span<const float, kNumBeams> static_scan(int cell_index) const {
    return std::span<const float, kNumBeams>(scans_.data() + static_cast<size_t>(slot(cell_index)) * kNumBeams,
                                             kNumBeams);
  }
  /// Reachable cells seen from a reachable cell within the exploration radius, walls only, as masks.
  std::span<const MaskWord> coverage(int cell_index) const {
    const auto s = static_cast<size_t>(slot(cell_index));
    return {coverage_.data() + coverage_begin_[s], coverage_begin_[s + 1] - coverage_begin_[s]};
  }
  /// 64-bit words per map row in coverage bitmaps.
  int words_per_row() const { return words_per_row_; }
  /// Words in a whole-map coverage bitmap.
  int bitmap_words() const { return words_per_row_ * grid_.height; }

 private:
  int slot(int cell_index) const { return slot_[static_cast<size_t>(cell_index)]; }

  GridMap grid_;
  std::shared_ptr<const RayTable> rays_;
  double exploration_radius_m_;
  int words_per_row_ = 0;
  std::vector<int> slot_;             // grid index -> reachable slot, -1 elsewhere
  std::vector<int> reachable_cells_;  // slot -> grid index
  std::vector<float> scans_;          // slot * kNumBeams
  std::vector<size_t> coverage_begin_;
  std::vector<MaskWord> coverage_;
};

/// Loads every map and builds its model with one shared ray table; `symmetry` adds each map's
/// mirror images (and rotations), identical copies once.
Result<std::vector<std::shared_ptr<const MapModel>>> load_map_models(const std::vector<std::string>& paths,
                                                                      double laser_range_m,
                                                                      double exploration_radius_m,
                                                                      int symmetry = 0);

/// Loads the maps of an experiment's world config (range, radius, symmetry) from `paths`.
Result<std::vector<std::shared_ptr<const MapModel>>> load_world_maps(const std::vector<std::string>& paths,
                                                                      const config::WorldConfig& world);

}  // namespace mapless
