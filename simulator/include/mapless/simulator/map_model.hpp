#pragma once
// Everything about a map that does not change during an episode, shared by every world on that
// map: Bresenham rays, the scan against walls of free cells, and the cells each free cell sees
// within the exploration radius (as bit masks), cached as robots first need them.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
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

/// The static scan and the coverage of one reachable cell, as MapModel::cell() gives them. The
/// spans point into the map's cache, or into the caller's CellScratch.
struct CellView {
  const float* scan_m = nullptr;  // kNumBeams ranges, metres
  std::span<const MaskWord> coverage;
  std::span<const float, kNumBeams> scan() const { return std::span<const float, kNumBeams>(scan_m, kNumBeams); }
};

/// Room for one cell's scan and coverage when the map's cache has no room for it. One per robot
/// of a world; never shared between threads.
struct CellScratch {
  std::array<float, kNumBeams> scan{};
  std::vector<MaskWord> coverage;
  std::vector<std::uint64_t> window;  // coverage bits around the cell while it is computed
};

/// What a map's cache holds and has done; the counts are read without stopping other threads.
struct CacheStats {
  std::size_t budget_bytes = 0;
  std::size_t index_bytes = 0;   // grid, reachable cells and the tile table
  std::size_t cached_bytes = 0;  // tiles of scans and coverage
  std::size_t tiles_cached = 0;
  std::size_t tiles_total = 0;
  /// Cells computed at a step because the budget was spent.
  std::size_t uncached_lookups = 0;
};

/// A map with its static caches. Robots live in the largest 4-connected free component
/// (the reachable area): spawns are drawn from it and exploration rate counts its cells.
///
/// Scans against walls and coverage masks are cached per tile of kTileSide x kTileSide cells,
/// built the first time any world asks for a cell of the tile, until the memory budget is spent;
/// small maps are cached whole when built. Many threads may ask for cells at once.
class MapModel {
 public:
  static constexpr int kTileSide = 8;
  /// Maps with at most this many reachable cells are cached whole when built (well under a second).
  static constexpr int kEagerCells = 20000;
  static constexpr std::size_t kDefaultCacheBytes = std::size_t{256} << 20;

  /// Builds the grid's indexes. `rays` sets the laser range; `exploration_radius_m` is in
  /// [0, rays->range_m()]; `cache_bytes` bounds indexes and cache. Throws BuildError on bad
  /// arguments, naming the map, and before allocating when the indexes would exceed the budget.
  MapModel(GridMap grid, std::shared_ptr<const RayTable> rays, double exploration_radius_m,
           std::size_t cache_bytes = kDefaultCacheBytes);
  ~MapModel();
  MapModel(const MapModel&) = delete;
  MapModel& operator=(const MapModel&) = delete;

  const GridMap& grid() const { return grid_; }
  const RayTable& rays() const { return *rays_; }
  double exploration_radius_m() const { return exploration_radius_m_; }

  /// Free cells reachable from each other (the largest component): the rate's denominator.
  int num_reachable() const { return static_cast<int>(reachable_cells_.size()); }
  /// Grid indices of the reachable cells, ascending.
  std::span<const int> reachable_cells() const { return reachable_cells_; }
  bool is_reachable(int cell_index) const { return slot_[static_cast<size_t>(cell_index)] >= 0; }

  /// Scan (walls only, metres, laser range where nothing is hit) and coverage (reachable cells
  /// seen within the exploration radius, walls only) of a reachable cell: from the cache, or
  /// computed into `scratch` when the budget is spent. Valid while the model and `scratch` live.
  CellView cell(int cell_index, CellScratch& scratch) const;

  /// A copy of cell(cell_index).scan(), for tools and tests.
  std::array<float, kNumBeams> static_scan(int cell_index) const;
  /// A copy of cell(cell_index).coverage, for tools and tests.
  std::vector<MaskWord> coverage(int cell_index) const;

  /// 64-bit words per map row in coverage bitmaps.
  int words_per_row() const { return words_per_row_; }
  /// Words in a whole-map coverage bitmap.
  int bitmap_words() const { return words_per_row_ * grid_.height; }

  CacheStats cache_stats() const;

 private:
  struct Tile;
  const Tile* tile_for(int tile_index) const;
  std::unique_ptr<Tile> build_tile(int tile_index) const;
  // Scan and coverage of cell (x, y) into scan[kNumBeams] and appended to `out`.
  void compute_cell(int x, int y, float* scan, std::vector<MaskWord>& out, std::vector<std::uint64_t>& window) const;

  GridMap grid_;
  std::shared_ptr<const RayTable> rays_;
  double exploration_radius_m_;
  int radius_cells_ = 0;
  int words_per_row_ = 0;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<int> slot_;             // grid index -> reachable slot, -1 elsewhere
  std::vector<int> reachable_cells_;  // slot -> grid index
  std::size_t budget_bytes_ = 0;
  std::size_t index_bytes_ = 0;
  std::unique_ptr<std::atomic<const Tile*>[]> tiles_;
  mutable std::array<std::mutex, 64> build_locks_;  // by tile index
  mutable std::atomic<std::size_t> cached_bytes_{0};
  mutable std::atomic<std::size_t> tiles_cached_{0};
  mutable std::atomic<std::size_t> uncached_lookups_{0};
  mutable std::atomic<bool> budget_spent_{false};
};

/// Loads every map and builds its model with one shared ray table; `symmetry` adds each map's
/// mirror images (and rotations), identical copies once. `cache_mb` is each map's budget (MiB).
/// A path given k times gives its models k times (drawn k times as often), built and cached once.
/// `reading` applies to ROS maps; `notes`, when given, gains each map's warnings (map_warnings) and
/// what its reading changed, one line each, for the caller to show.
Result<std::vector<std::shared_ptr<const MapModel>>> load_map_models(const std::vector<std::string>& paths,
                                                                     double laser_range_m, double exploration_radius_m,
                                                                     int symmetry = 0, int cache_mb = 256,
                                                                     const MapReading& reading = {},
                                                                     std::vector<std::string>* notes = nullptr);

/// The MapReading an experiment's world.map_reading asks for.
MapReading map_reading_of(const config::WorldConfig& world);

/// Loads the maps of an experiment's world config (range, radius, symmetry, cache, reading) from
/// `paths`; `with_symmetry` false leaves the maps as they are (evaluation). `notes` as for
/// load_map_models.
Result<std::vector<std::shared_ptr<const MapModel>>> load_world_maps(const std::vector<std::string>& paths,
                                                                     const config::WorldConfig& world,
                                                                     bool with_symmetry = true,
                                                                     std::vector<std::string>* notes = nullptr);

}  // namespace mapless
