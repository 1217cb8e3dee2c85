#include "mapless/simulator/map_model.hpp"

#include "mapless/simulator/bresenham.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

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

MapModel::MapModel(GridMap grid, std::shared_ptr<const RayTable> rays, double exploration_radius_m)
    : grid_(std::move(grid)), rays_(std::move(rays)), exploration_radius_m_(exploration_radius_m) {
  if (!rays_) throw BuildError(grid_.source + ": no ray table");
  if (!(exploration_radius_m >= 0.0 && exploration_radius_m <= rays_->range_m())) {
    throw BuildError(grid_.source + ": exploration radius " + std::to_string(exploration_radius_m) +
                     " m is outside [0, laser range " + std::to_string(rays_->range_m()) + " m]");
  }
  const int n = grid_.num_cells();
  if (n <= 0 || static_cast<int>(grid_.occupied.size()) != n) throw BuildError(grid_.source + ": malformed grid");

  // Largest 4-connected free component; ties go to the one found first (lowest index).
  std::vector<int> component(static_cast<size_t>(n), -1);
  std::vector<int> best, current, queue;
  for (int start = 0; start < n; ++start) {
    if (grid_.occupied[static_cast<size_t>(start)] || component[static_cast<size_t>(start)] >= 0) continue;
    current.clear();
    queue.assign(1, start);
    component[static_cast<size_t>(start)] = start;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int c = queue[q];
      current.push_back(c);
      const int x = c % grid_.width, y = c / grid_.width;
      for (int a = 0; a < kNumActions; ++a) {
        const int nx = x + kActionDx[a], ny = y + kActionDy[a];
        if (!grid_.is_free(nx, ny)) continue;
        const int ni = grid_.index(nx, ny);
        if (component[static_cast<size_t>(ni)] >= 0) continue;
        component[static_cast<size_t>(ni)] = start;
        queue.push_back(ni);
      }
    }
    if (current.size() > best.size()) best.swap(current);
  }
  std::sort(best.begin(), best.end());
  reachable_cells_ = std::move(best);
  slot_.assign(static_cast<size_t>(n), -1);
  for (size_t s = 0; s < reachable_cells_.size(); ++s) slot_[static_cast<size_t>(reachable_cells_[s])] = static_cast<int>(s);

  words_per_row_ = (grid_.width + 63) / 64;
  const float range = static_cast<float>(rays_->range_m());
  const float radius = static_cast<float>(exploration_radius_m_);
  scans_.assign(reachable_cells_.size() * kNumBeams, range);
  coverage_begin_.assign(reachable_cells_.size() + 1, 0);
  std::vector<std::uint64_t> bitmap(static_cast<size_t>(bitmap_words()), 0);
  std::vector<int> touched;
  for (size_t s = 0; s < reachable_cells_.size(); ++s) {
    const int c = reachable_cells_[s];
    const int x = c % grid_.width, y = c / grid_.width;
    touched.clear();
    auto mark = [&](int cx, int cy) {
      if (slot_[static_cast<size_t>(grid_.index(cx, cy))] < 0) return;  // only reachable cells count
      const int w = cy * words_per_row_ + cx / 64;
      if (bitmap[static_cast<size_t>(w)] == 0) touched.push_back(w);
      bitmap[static_cast<size_t>(w)] |= std::uint64_t{1} << (cx % 64);
    };
    mark(x, y);
    for (int b = 0; b < kNumBeams; ++b) {
      const auto offs = rays_->offsets(b);
      const auto dist = rays_->distances_m(b);
      for (size_t i = 0; i < offs.size(); ++i) {
        const int cx = x + offs[i].x, cy = y + offs[i].y;
        if (!grid_.is_free(cx, cy)) {
          scans_[s * kNumBeams + static_cast<size_t>(b)] = dist[i];
          break;
        }
        if (dist[i] <= radius) mark(cx, cy);
      }
    }
    std::sort(touched.begin(), touched.end());
    for (int w : touched) {
      coverage_.push_back({w, bitmap[static_cast<size_t>(w)]});
      bitmap[static_cast<size_t>(w)] = 0;
    }
    coverage_begin_[s + 1] = coverage_.size();
  }
}

Result<std::vector<std::shared_ptr<const MapModel>>> load_map_models(const std::vector<std::string>& paths,
                                                                      double laser_range_m,
                                                                      double exploration_radius_m, int symmetry) {
  const int copies = symmetry == config::MAP_SYMMETRY_ALL ? 8 : symmetry == config::MAP_SYMMETRY_FLIPS ? 4 : 1;
  if (paths.empty()) return Status::invalid_argument("no map given");
  std::shared_ptr<const RayTable> rays;
  std::vector<std::shared_ptr<const MapModel>> models;
  try {
    rays = std::make_shared<const RayTable>(laser_range_m);
    for (const auto& path : paths) {
      auto grid = load_map(path);
      if (!grid.ok()) return grid.status();
      std::vector<GridMap> seen;
      for (int k = 0; k < copies; ++k) {
        GridMap g = transformed(grid.value(), k);
        const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const GridMap& o) {
          return o.width == g.width && o.height == g.height && o.occupied == g.occupied;
        });
        if (duplicate) continue;
        seen.push_back(g);
        models.push_back(std::make_shared<const MapModel>(std::move(g), rays, exploration_radius_m));
      }
    }
  } catch (const BuildError& e) {
    return Status::invalid_argument(e.what());
  }
  return models;
}

Result<std::vector<std::shared_ptr<const MapModel>>> load_world_maps(const std::vector<std::string>& paths,
                                                                      const config::WorldConfig& world) {
  return load_map_models(paths, world.laser_range_m(), world.exploration_radius_m(), world.map_symmetry());
}

}  // namespace mapless
