#include "mapless/simulator/map_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <system_error>
#include <thread>

#include "mapless/simulator/bresenham.hpp"

namespace mapless {
namespace {

// Cells of the Bresenham line from (0, 0) to (x1, y1), the start excluded.
std::vector<Cell> bresenham(int x1, int y1) {
  std::vector<Cell> cells;
  for_each_line_cell(x1, y1, [&](Cell c) {
    cells.push_back(c);
    return true;
  });
  return cells;
}

}  // namespace

RayTable::RayTable(double range_m) : range_m_(range_m) {
  if (!(range_m > 0.0 && range_m <= 20.0)) {
    throw BuildError("laser range " + std::to_string(range_m) + " m is outside (0, 20]");
  }
  const double range_cells = range_m / kCellSizeM;
  std::array<std::vector<Cell>, kNumBeams> rays;
  for (int b = 0; b < kNumBeams; ++b) {
    const double a = b * std::numbers::pi / 180.0;
    // Aim one cell past the range so the ray covers every cell within it, then cut.
    const int ex = static_cast<int>(std::lround((range_cells + 1.0) * std::cos(a)));
    const int ey = static_cast<int>(std::lround((range_cells + 1.0) * std::sin(a)));
    for (const Cell& c : bresenham(ex, ey)) {
      if (std::hypot(c.x, c.y) > range_cells + 1e-9) break;
      rays[b].push_back(c);
    }
    steps_[b] = static_cast<int>(rays[b].size());
    max_steps_ = std::max(max_steps_, steps_[b]);
  }
  offsets_.assign(static_cast<size_t>(kNumBeams) * max_steps_, Cell{});
  dist_m_.assign(static_cast<size_t>(kNumBeams) * max_steps_, 0.0f);
  for (int b = 0; b < kNumBeams; ++b) {
    for (int s = 0; s < steps_[b]; ++s) {
      const Cell c = rays[b][s];
      offsets_[static_cast<size_t>(b) * max_steps_ + s] = c;
      dist_m_[static_cast<size_t>(b) * max_steps_ + s] = static_cast<float>(std::hypot(c.x, c.y) * kCellSizeM);
      reach_ = std::max({reach_, std::abs(c.x), std::abs(c.y)});
    }
  }
  const int side = 2 * reach_ + 1;
  std::vector<std::vector<Crossing>> by_offset(static_cast<size_t>(side * side));
  for (int b = 0; b < kNumBeams; ++b) {
    for (int s = 0; s < steps_[b]; ++s) {
      const Cell c = rays[b][s];
      by_offset[static_cast<size_t>((c.y + reach_) * side + (c.x + reach_))].push_back(
          {static_cast<std::uint16_t>(b), static_cast<std::uint16_t>(s)});
    }
  }
  crossing_begin_.assign(by_offset.size() + 1, 0);
  for (size_t i = 0; i < by_offset.size(); ++i) {
    crossing_begin_[i + 1] = crossing_begin_[i] + static_cast<int>(by_offset[i].size());
    crossings_.insert(crossings_.end(), by_offset[i].begin(), by_offset[i].end());
  }
}

std::span<const RayTable::Crossing> RayTable::crossings(int dx, int dy) const {
  if (std::abs(dx) > reach_ || std::abs(dy) > reach_) return {};
  const int side = 2 * reach_ + 1;
  const auto i = static_cast<size_t>((dy + reach_) * side + (dx + reach_));
  return {crossings_.data() + crossing_begin_[i], static_cast<size_t>(crossing_begin_[i + 1] - crossing_begin_[i])};
}

struct MapModel::Tile {
  // Cell (x % kTileSide, y % kTileSide) of the tile, row by row -> entry; -1: not reachable.
  std::array<std::int16_t, kTileSide * kTileSide> entry{};
  std::vector<float> scans;  // entry * kNumBeams
  std::vector<std::uint32_t> coverage_begin;
  std::vector<MaskWord> coverage;

  std::size_t bytes() const {
    return sizeof(Tile) + scans.capacity() * sizeof(float) + coverage_begin.capacity() * sizeof(std::uint32_t) +
           coverage.capacity() * sizeof(MaskWord);
  }
};

namespace {

std::string mib(std::size_t bytes) {
  const double m = static_cast<double>(bytes) / (1024.0 * 1024.0);
  char buf[32];
  std::snprintf(buf, sizeof buf, m < 10 ? "%.1f" : "%.0f", m);
  return buf;
}

}  // namespace

MapModel::MapModel(GridMap grid, std::shared_ptr<const RayTable> rays, double exploration_radius_m,
                   std::size_t cache_bytes)
    : grid_(std::move(grid)),
      rays_(std::move(rays)),
      exploration_radius_m_(exploration_radius_m),
      budget_bytes_(cache_bytes) {
  if (!rays_) throw BuildError(grid_.source + ": no ray table");
  if (!(exploration_radius_m >= 0.0 && exploration_radius_m <= rays_->range_m())) {
    throw BuildError(grid_.source + ": exploration radius " + std::to_string(exploration_radius_m) +
                     " m is outside [0, laser range " + std::to_string(rays_->range_m()) + " m]");
  }
  const int n = grid_.num_cells();
  if (n <= 0 || static_cast<int>(grid_.occupied.size()) != n) throw BuildError(grid_.source + ": malformed grid");
  tiles_x_ = (grid_.width + kTileSide - 1) / kTileSide;
  tiles_y_ = (grid_.height + kTileSide - 1) / kTileSide;
  const auto num_tiles = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  // Refused before anything of the map's size is allocated: grid, slots, reachable cells (at most
  // every cell) and the tile table.
  const std::size_t indexes = static_cast<std::size_t>(n) * (1 + 2 * sizeof(int)) + num_tiles * sizeof(void*);
  if (indexes > budget_bytes_) {
    throw BuildError(grid_.source + ": a grid of " + std::to_string(grid_.width) + " x " +
                     std::to_string(grid_.height) + " cells needs " + mib(indexes) +
                     " MiB for its indexes, more than world.cache_mb = " + mib(budget_bytes_) +
                     " MiB allows; raise world.cache_mb (at most 65536) or use a smaller map");
  }

  std::vector<int> best = largest_free_component(grid_);
  std::sort(best.begin(), best.end());
  reachable_cells_ = std::move(best);
  reachable_cells_.shrink_to_fit();
  slot_.assign(static_cast<size_t>(n), -1);
  for (size_t s = 0; s < reachable_cells_.size(); ++s)
    slot_[static_cast<size_t>(reachable_cells_[s])] = static_cast<int>(s);

  words_per_row_ = (grid_.width + 63) / 64;
  radius_cells_ = static_cast<int>(std::ceil(exploration_radius_m_ / kCellSizeM)) + 1;
  tiles_ = std::make_unique<std::atomic<const Tile*>[]>(num_tiles);
  for (std::size_t t = 0; t < num_tiles; ++t) tiles_[t].store(nullptr, std::memory_order_relaxed);
  index_bytes_ = grid_.occupied.capacity() + slot_.capacity() * sizeof(int) +
                 reachable_cells_.capacity() * sizeof(int) + num_tiles * sizeof(void*);
  budget_bytes_ -= std::min(budget_bytes_, index_bytes_);
  if (num_reachable() <= kEagerCells) {
    for (int c : reachable_cells_) {
      const int t = (c / grid_.width / kTileSide) * tiles_x_ + (c % grid_.width) / kTileSide;
      if (tiles_[static_cast<size_t>(t)].load(std::memory_order_relaxed) == nullptr && tile_for(t) == nullptr) break;
    }
  }
}

MapModel::~MapModel() {
  if (!tiles_) return;
  const auto num_tiles = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  for (std::size_t t = 0; t < num_tiles; ++t) delete tiles_[t].load(std::memory_order_relaxed);
}

void MapModel::compute_cell(int x, int y, float* scan, std::vector<MaskWord>& out,
                            std::vector<std::uint64_t>& window) const {
  // Every cell within the radius lies in the window of rows y +- radius and of the words that
  // hold columns x +- radius; its words come out row by row, so in ascending word order.
  const int ylo = std::max(0, y - radius_cells_), yhi = std::min(grid_.height - 1, y + radius_cells_);
  const int w0 = std::max(0, x - radius_cells_) / 64, w1 = std::min(grid_.width - 1, x + radius_cells_) / 64;
  const int cols = w1 - w0 + 1;
  window.assign(static_cast<size_t>((yhi - ylo + 1) * cols), 0);
  auto mark = [&](int cx, int cy) {
    if (slot_[static_cast<size_t>(grid_.index(cx, cy))] < 0) return;  // only reachable cells count
    window[static_cast<size_t>((cy - ylo) * cols + (cx / 64 - w0))] |= std::uint64_t{1} << (cx % 64);
  };
  const float range = static_cast<float>(rays_->range_m());
  const float radius = static_cast<float>(exploration_radius_m_);
  mark(x, y);
  for (int b = 0; b < kNumBeams; ++b) {
    scan[b] = range;
    const auto offs = rays_->offsets(b);
    const auto dist = rays_->distances_m(b);
    for (size_t i = 0; i < offs.size(); ++i) {
      const int cx = x + offs[i].x, cy = y + offs[i].y;
      if (!grid_.is_free(cx, cy)) {
        scan[b] = dist[i];
        break;
      }
      if (dist[i] <= radius) mark(cx, cy);
    }
  }
  for (int r = 0; r <= yhi - ylo; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::uint64_t bits = window[static_cast<size_t>(r * cols + c)];
      if (bits != 0) out.push_back({(ylo + r) * words_per_row_ + w0 + c, bits});
    }
  }
}

std::unique_ptr<MapModel::Tile> MapModel::build_tile(int tile_index) const {
  auto tile = std::make_unique<Tile>();
  tile->entry.fill(-1);
  const int tx = tile_index % tiles_x_ * kTileSide, ty = tile_index / tiles_x_ * kTileSide;
  int entries = 0;
  for (int dy = 0; dy < kTileSide; ++dy) {
    for (int dx = 0; dx < kTileSide; ++dx) {
      if (grid_.in_bounds(tx + dx, ty + dy) && is_reachable(grid_.index(tx + dx, ty + dy))) {
        tile->entry[static_cast<size_t>(dy * kTileSide + dx)] = static_cast<std::int16_t>(entries++);
      }
    }
  }
  tile->scans.resize(static_cast<size_t>(entries) * kNumBeams);
  tile->coverage_begin.reserve(static_cast<size_t>(entries) + 1);
  tile->coverage_begin.push_back(0);
  std::vector<std::uint64_t> window;
  for (int dy = 0; dy < kTileSide; ++dy) {
    for (int dx = 0; dx < kTileSide; ++dx) {
      const int e = tile->entry[static_cast<size_t>(dy * kTileSide + dx)];
      if (e < 0) continue;
      compute_cell(tx + dx, ty + dy, tile->scans.data() + static_cast<size_t>(e) * kNumBeams, tile->coverage, window);
      tile->coverage_begin.push_back(static_cast<std::uint32_t>(tile->coverage.size()));
    }
  }
  tile->coverage.shrink_to_fit();
  return tile;
}

const MapModel::Tile* MapModel::tile_for(int tile_index) const {
  if (budget_spent_.load(std::memory_order_relaxed)) return nullptr;
  std::lock_guard<std::mutex> lock(build_locks_[static_cast<size_t>(tile_index) % build_locks_.size()]);
  if (const Tile* tile = tiles_[static_cast<size_t>(tile_index)].load(std::memory_order_acquire)) return tile;
  if (budget_spent_.load(std::memory_order_relaxed)) return nullptr;
  auto built = build_tile(tile_index);
  const std::size_t bytes = built->bytes();
  if (cached_bytes_.fetch_add(bytes, std::memory_order_relaxed) + bytes > budget_bytes_) {
    cached_bytes_.fetch_sub(bytes, std::memory_order_relaxed);
    budget_spent_.store(true, std::memory_order_relaxed);
    return nullptr;
  }
  tiles_cached_.fetch_add(1, std::memory_order_relaxed);
  const Tile* tile = built.release();
  tiles_[static_cast<size_t>(tile_index)].store(tile, std::memory_order_release);
  return tile;
}

CellView MapModel::cell(int cell_index, CellScratch& scratch) const {
  const int x = cell_index % grid_.width, y = cell_index / grid_.width;
  const int t = (y / kTileSide) * tiles_x_ + x / kTileSide;
  const Tile* tile = tiles_[static_cast<size_t>(t)].load(std::memory_order_acquire);
  if (tile == nullptr) tile = tile_for(t);
  if (tile != nullptr) {
    const auto e = static_cast<size_t>(tile->entry[static_cast<size_t>((y % kTileSide) * kTileSide + x % kTileSide)]);
    const std::uint32_t begin = tile->coverage_begin[e], end = tile->coverage_begin[e + 1];
    return {tile->scans.data() + e * kNumBeams, {tile->coverage.data() + begin, end - begin}};
  }
  uncached_lookups_.fetch_add(1, std::memory_order_relaxed);
  scratch.coverage.clear();
  compute_cell(x, y, scratch.scan.data(), scratch.coverage, scratch.window);
  return {scratch.scan.data(), scratch.coverage};
}

std::array<float, kNumBeams> MapModel::static_scan(int cell_index) const {
  CellScratch scratch;
  const CellView v = cell(cell_index, scratch);
  std::array<float, kNumBeams> out;
  std::copy(v.scan_m, v.scan_m + kNumBeams, out.begin());
  return out;
}

std::vector<MaskWord> MapModel::coverage(int cell_index) const {
  CellScratch scratch;
  const CellView v = cell(cell_index, scratch);
  return {v.coverage.begin(), v.coverage.end()};
}

CacheStats MapModel::cache_stats() const {
  CacheStats s;
  s.budget_bytes = budget_bytes_ + index_bytes_;
  s.index_bytes = index_bytes_;
  s.cached_bytes = cached_bytes_.load(std::memory_order_relaxed);
  s.tiles_cached = tiles_cached_.load(std::memory_order_relaxed);
  s.tiles_total = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  s.uncached_lookups = uncached_lookups_.load(std::memory_order_relaxed);
  return s;
}

Result<std::vector<std::shared_ptr<const MapModel>>> load_map_models(const std::vector<std::string>& paths,
                                                                     double laser_range_m, double exploration_radius_m,
                                                                     int symmetry, int cache_mb,
                                                                     const MapReading& reading,
                                                                     std::vector<std::string>* notes) {
  const int copies = symmetry == config::MAP_SYMMETRY_ALL ? 8 : symmetry == config::MAP_SYMMETRY_FLIPS ? 4 : 1;
  if (paths.empty()) return Status::invalid_argument("no map given");
  if (cache_mb < 1) return Status::invalid_argument("map cache budget " + std::to_string(cache_mb) + " MiB is below 1");
  const std::size_t cache_bytes = static_cast<std::size_t>(cache_mb) << 20;
  std::shared_ptr<const RayTable> rays;
  try {
    rays = std::make_shared<const RayTable>(laser_range_m);
  } catch (const BuildError& e) {
    return Status::invalid_argument(e.what());
  }
  // A path listed again is drawn as often again; it shares the models (and caches) of its first.
  std::vector<std::string> unique;
  std::map<std::string, std::size_t> first;  // path -> index in `unique`
  for (const auto& path : paths) {
    if (first.emplace(path, unique.size()).second) unique.push_back(path);
  }
  // Each map is read and its caches built on its own, on every core: the 1,088 maps of the
  // general explorer took 29 s on one. The results are put together in the paths' order, so the
  // models, the notes and the first error are those of a loop over the paths.
  struct Loaded {
    std::vector<std::shared_ptr<const MapModel>> models;
    std::vector<std::string> notes;
    Status status = Status::ok();
  };
  std::vector<Loaded> loaded(unique.size());
  auto load_one = [&](std::size_t i) {
    Loaded& out = loaded[i];
    try {
      auto grid = load_map(unique[i], reading);
      if (!grid.ok()) {
        out.status = grid.status();
        return;
      }
      for (const auto& c : grid->cleaning) out.notes.push_back(grid->source + ": " + c);
      for (auto& w : map_warnings(*grid, summarize_map(*grid))) out.notes.push_back("warning: " + std::move(w));
      std::vector<GridMap> seen;
      for (int k = 0; k < copies; ++k) {
        GridMap g = transformed(grid.value(), k);
        const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const GridMap& o) {
          return o.width == g.width && o.height == g.height && o.occupied == g.occupied;
        });
        if (duplicate) continue;
        seen.push_back(g);
        out.models.push_back(std::make_shared<const MapModel>(std::move(g), rays, exploration_radius_m, cache_bytes));
      }
    } catch (const BuildError& e) {
      out.status = Status::invalid_argument(e.what());
    } catch (const std::bad_alloc&) {
      out.status = Status::internal(unique[i] + ": out of memory building its model");
    } catch (const std::exception& e) {  // on a worker thread, an exception would end the process
      out.status = Status::internal(unique[i] + ": " + e.what());
    }
  };
  const std::size_t workers =
      std::min<std::size_t>(unique.size(), std::max(1u, std::min(std::thread::hardware_concurrency(), 16u)));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  auto work = [&] {
    // Every index taken is loaded, so a failure stops only the maps after it.
    while (!failed.load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= unique.size()) break;
      load_one(i);
      if (!loaded[i].status.is_ok()) failed.store(true);
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w) {
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the ones running share the maps
    }
  }
  work();
  for (auto& t : threads) t.join();
  // The first failure in the paths' order: every map before it was loaded.
  for (std::size_t i = 0; i < unique.size(); ++i) {
    if (!loaded[i].status.is_ok()) return loaded[i].status;
  }
  std::vector<std::shared_ptr<const MapModel>> models;
  for (const auto& path : paths) {
    const Loaded& l = loaded[first.at(path)];
    models.insert(models.end(), l.models.begin(), l.models.end());
  }
  if (notes != nullptr) {
    for (const auto& l : loaded) notes->insert(notes->end(), l.notes.begin(), l.notes.end());
  }
  return models;
}

Result<std::vector<std::shared_ptr<const MapModel>>> load_world_maps(const std::vector<std::string>& paths,
                                                                     const config::WorldConfig& world,
                                                                     bool with_symmetry,
                                                                     std::vector<std::string>* notes) {
  return load_map_models(paths, world.laser_range_m(), world.exploration_radius_m(),
                         with_symmetry ? world.map_symmetry() : config::MAP_SYMMETRY_NONE, world.cache_mb(),
                         map_reading_of(world), notes);
}

MapReading map_reading_of(const config::WorldConfig& world) {
  MapReading r;
  r.unknown_is_free = world.map_reading().unknown_is_free();
  r.remove_specks_below_m2 = world.map_reading().remove_specks_below_m2();
  r.close_gaps_up_to_m = world.map_reading().close_gaps_up_to_m();
  return r;
}

}  // namespace mapless
