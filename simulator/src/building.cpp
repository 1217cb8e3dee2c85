#include "mapless/simulator/building.hpp"

#include <algorithm>
#include <vector>

#include "mapless/common/config.hpp"
#include "mapless/common/rng.hpp"

namespace mapless {
namespace {

// Room sizes of each kind, in free cells a side: the smallest a split may leave, and below which
// a region may stop being split.
struct Rooms {
  int min_side;
  int stop_below;
};

Rooms rooms_of(BuildingKind kind) {
  switch (kind) {
    case BuildingKind::kRooms:
      return {6, 16};
    case BuildingKind::kCorridors:
      return {3, 10};
    case BuildingKind::kHall:
      break;
  }
  return {1 << 20, 0};  // never split
}

class Builder {
 public:
  Builder(const BuildingSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed), rooms_(rooms_of(spec.kind)) {
    g_.width = spec.width;
    g_.height = spec.height;
    g_.occupied.assign(static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height), 1);
    for (int y = 1; y < spec.height - 1; ++y) {
      for (int x = 1; x < spec.width - 1; ++x) set(x, y, 0);
    }
  }

  GridMap build() {
    divide(1, 1, spec_.width - 1, spec_.height - 1);
    add_clutter();
    fill_pockets();
    return std::move(g_);
  }

 private:
  void set(int x, int y, std::uint8_t v) { g_.occupied[static_cast<size_t>(g_.index(x, y))] = v; }
  int uniform(int lo, int hi) {  // in [lo, hi]
    return lo + static_cast<int>(rng_.uniform_int(static_cast<std::uint32_t>(hi - lo + 1)));
  }

  // Recursive division of the free region [x0, x1) x [y0, y1): a wall across it with one door,
  // then each side on its own. Every split keeps the two sides joined by the door, so the
  // building is connected before clutter.
  void divide(int x0, int y0, int x1, int y1) {
    const int w = x1 - x0, h = y1 - y0;
    const int min = rooms_.min_side;
    const bool can_cut_x = w >= 2 * min + 1, can_cut_y = h >= 2 * min + 1;  // a wall column / row
    if (!can_cut_x && !can_cut_y) return;
    if (w < rooms_.stop_below && h < rooms_.stop_below && rng_.bernoulli(0.5)) return;
    // Across the longer side, so that rooms stay roughly square (corridors: long and narrow).
    bool cut_x = w > h ? true : h > w ? false : rng_.bernoulli(0.5);
    if (spec_.kind == BuildingKind::kCorridors && rng_.bernoulli(0.25)) cut_x = !cut_x;
    if (cut_x && !can_cut_x) cut_x = false;
    if (!cut_x && !can_cut_y) cut_x = true;
    const int span = cut_x ? h : w;
    const int door = std::min(uniform(spec_.min_door_cells, spec_.max_door_cells), span);
    if (cut_x) {
      const int wx = uniform(x0 + min, x1 - min - 1);
      const int d0 = uniform(y0, y1 - door);
      for (int y = y0; y < y1; ++y) set(wx, y, y >= d0 && y < d0 + door ? 0 : 1);
      divide(x0, y0, wx, y1);
      divide(wx + 1, y0, x1, y1);
    } else {
      const int wy = uniform(y0 + min, y1 - min - 1);
      const int d0 = uniform(x0, x1 - door);
      for (int x = x0; x < x1; ++x) set(x, wy, x >= d0 && x < d0 + door ? 0 : 1);
      divide(x0, y0, x1, wy);
      divide(x0, wy + 1, x1, y1);
    }
  }

  // Boxes of 1 x 1 to 2 x 2 cells on free cells until `clutter` of the free cells are covered.
  void add_clutter() {
    int free = 0;
    for (auto c : g_.occupied) free += c == 0;
    const int want = static_cast<int>(spec_.clutter * free);
    int placed = 0;
    for (int tries = 0; placed < want && tries < 20 * want + 100; ++tries) {
      const int bw = uniform(1, 2), bh = uniform(1, 2);
      const int x = uniform(1, spec_.width - 1 - bw), y = uniform(1, spec_.height - 1 - bh);
      bool clear = true;
      for (int dy = 0; dy < bh && clear; ++dy) {
        for (int dx = 0; dx < bw && clear; ++dx) clear = g_.is_free(x + dx, y + dy);
      }
      if (!clear) continue;
      for (int dy = 0; dy < bh; ++dy) {
        for (int dx = 0; dx < bw; ++dx) set(x + dx, y + dy, 1);
      }
      // A box that cuts a corridor or a door off is taken away again (on buildings of up to
      // kCheckedCells cells; larger ones have their pockets filled instead).
      if (g_.num_cells() <= kCheckedCells && !connected(free - placed - bw * bh)) {
        for (int dy = 0; dy < bh; ++dy) {
          for (int dx = 0; dx < bw; ++dx) set(x + dx, y + dy, 0);
        }
        continue;
      }
      placed += bw * bh;
    }
  }

  static constexpr int kCheckedCells = 40000;

  // Whether the `free` free cells are one 4-connected component.
  bool connected(int free) const { return static_cast<int>(largest_free_component(g_).size()) == free; }

  // Free cells outside the largest 4-connected component become wall: every free cell left is
  // reachable from every other.
  void fill_pockets() {
    std::vector<std::uint8_t> keep(g_.occupied.size(), 0);
    for (int c : largest_free_component(g_)) keep[static_cast<size_t>(c)] = 1;
    for (size_t c = 0; c < keep.size(); ++c) {
      if (!keep[c]) g_.occupied[c] = 1;
    }
  }

  BuildingSpec spec_;
  Rng rng_;
  Rooms rooms_;
  GridMap g_;
};

}  // namespace

const char* to_string(BuildingKind kind) {
  switch (kind) {
    case BuildingKind::kRooms:
      return "rooms";
    case BuildingKind::kCorridors:
      return "corridors";
    case BuildingKind::kHall:
      return "hall";
  }
  return "unknown";
}

Result<BuildingKind> building_kind(const std::string& name) {
  for (auto k : {BuildingKind::kRooms, BuildingKind::kCorridors, BuildingKind::kHall}) {
    if (name == to_string(k)) return k;
  }
  return Status::invalid_argument("building kind '" + name + "': expected rooms, corridors or hall");
}

Result<GridMap> generate_building(const BuildingSpec& spec, std::uint64_t seed) {
  if (spec.width < 20 || spec.width > kMaxMapSideCells)
    return Status::invalid_argument("building width " + std::to_string(spec.width) + " cells is outside [20, " +
                                    std::to_string(kMaxMapSideCells) + "]");
  if (spec.height < 15 || spec.height > kMaxMapSideCells)
    return Status::invalid_argument("building height " + std::to_string(spec.height) + " cells is outside [15, " +
                                    std::to_string(kMaxMapSideCells) + "]");
  if (spec.min_door_cells < 1 || spec.max_door_cells > 8 || spec.min_door_cells > spec.max_door_cells)
    return Status::invalid_argument("door widths " + std::to_string(spec.min_door_cells) + " to " +
                                    std::to_string(spec.max_door_cells) + " cells: expected 1 <= min <= max <= 8");
  if (!(spec.clutter >= 0.0 && spec.clutter <= 0.2))
    return Status::invalid_argument("clutter " + std::to_string(spec.clutter) + " is outside [0, 0.2]");
  GridMap g = Builder(spec, seed).build();
  g.source = std::string(to_string(spec.kind)) + " " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
             " seed " + std::to_string(seed);
  return g;
}

bool parse_building_size(const std::string& text, int& width, int& height) {
  const auto whole = [](const std::string& t) {
    return !t.empty() && t.size() <= 6 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  const auto x = text.find('x');
  if (x == std::string::npos || !whole(text.substr(0, x)) || !whole(text.substr(x + 1))) return false;
  width = std::stoi(text.substr(0, x));
  height = std::stoi(text.substr(x + 1));
  return true;
}

Result<GridMap> generate_named_building(const std::string& name) {
  const auto bad = [&name](const std::string& why) {
    return Status::invalid_argument("generated map '" + name + "': " + why +
                                    " (expected generated:KIND_WxH_SEED, e.g. generated:rooms_100x60_7)");
  };
  if (!is_generated_map_name(name)) return bad("no 'generated:' prefix");
  const std::string rest = name.substr(std::string(kGeneratedMapPrefix).size());
  const auto u1 = rest.find('_');
  const auto u2 = u1 == std::string::npos ? std::string::npos : rest.find('_', u1 + 1);
  if (u2 == std::string::npos) return bad("missing '_'");
  auto kind = building_kind(rest.substr(0, u1));
  if (!kind.ok()) return bad(kind.status().message());
  const std::string size = rest.substr(u1 + 1, u2 - u1 - 1), seed_text = rest.substr(u2 + 1);
  BuildingSpec spec;
  spec.kind = *kind;
  if (!parse_building_size(size, spec.width, spec.height)) return bad("size '" + size + "' is not WxH");
  if (seed_text.empty() || seed_text.size() > 19 || seed_text.find_first_not_of("0123456789") != std::string::npos) {
    return bad("seed '" + seed_text + "' is not a whole number");
  }
  auto grid = generate_building(spec, std::stoull(seed_text));
  if (!grid.ok()) return bad(grid.status().message());
  grid->source = name;
  return grid;
}

}  // namespace mapless
