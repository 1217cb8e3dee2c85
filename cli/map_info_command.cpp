// `mapless map-info MAP [--png OUT.png]`: what the robots will see of a map before a run: how it
// was read onto the 0.2 m grid, its size, its free and reachable area, the warnings it deserves,
// and a picture of the grid.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/simulator/grid_map.hpp"
#include "mapless/trainer/render.hpp"

namespace mapless::cli {
namespace {

// The grid, `cell_px` pixels a cell, top row first: obstacles dark, the reachable area white, the
// free pockets robots never reach light grey, reachable cells on the map's edge red, and the cells
// the reading's cleaning changed blue (made obstacle) or green (made free). Over a
// ROS map's image (`source`, when given), each cell's colour is laid half over the source pixels it
// covers, so that what was read shows against what was drawn.
Image grid_picture(const GridMap& map, int cell_px, const MapImage* source) {
  Image img;
  img.width = map.width * cell_px;
  img.height = map.height * cell_px;
  img.rgb.assign(static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 3, 0);
  std::vector<std::uint8_t> reachable(map.occupied.size(), 0), cleaned(map.occupied.size(), 0);
  for (const int c : largest_free_component(map)) reachable[static_cast<size_t>(c)] = 1;
  for (const int c : map.cleaned_cells) cleaned[static_cast<size_t>(c)] = 1;
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const size_t c = static_cast<size_t>(map.index(x, y));
      const bool edge = x == 0 || y == 0 || x == map.width - 1 || y == map.height - 1;
      std::uint8_t r = 60, g = 60, b = 66;  // obstacle
      if (cleaned[c] && map.occupied[c] != 0) {
        r = 40, g = 90, b = 230;
      } else if (cleaned[c]) {
        r = 60, g = 200, b = 90;
      } else if (reachable[c] && edge) {
        r = 220, g = 40, b = 40;
      } else if (reachable[c]) {
        r = g = b = 250;
      } else if (map.occupied[c] == 0) {
        r = g = b = 185;
      }
      for (int py = 0; py < cell_px; ++py) {
        const int row = (map.height - 1 - y) * cell_px + py;
        for (int px = 0; px < cell_px; ++px) {
          const int col = x * cell_px + px;
          const size_t at = (static_cast<size_t>(row) * static_cast<size_t>(img.width) + static_cast<size_t>(col)) * 3;
          img.rgb[at] = r;
          img.rgb[at + 1] = g;
          img.rgb[at + 2] = b;
          if (source == nullptr) continue;
          // The source pixel under this picture pixel (the grid covers the image from its top-left).
          const double m_per_px = kCellSizeM / cell_px;
          const auto sx = static_cast<long>((col + 0.5) * m_per_px / source->resolution_m);
          const auto sy = static_cast<long>((row + 0.5) * m_per_px / source->resolution_m);
          const int grey = sx < source->width && sy < source->height
                               ? source->pixels[static_cast<size_t>(sy * source->width + sx)]
                               : 128;  // past the image
          img.rgb[at] = static_cast<std::uint8_t>((r + grey) / 2);
          img.rgb[at + 1] = static_cast<std::uint8_t>((g + grey) / 2);
          img.rgb[at + 2] = static_cast<std::uint8_t>((b + grey) / 2);
        }
      }
    }
  }
  return img;
}

}  // namespace

int map_info_command(const std::vector<std::string>& argv) {
  CLI::App cli(
      "What the robots will see of a map (an ASCII grid, a ROS map_server YAML, or a generated:KIND_WxH_SEED "
      "name): how it was read onto the 0.2 m grid, its size, free and reachable area, and warnings, with a "
      "picture of the grid.",
      "mapless map-info");
  std::string path, png;
  int cell_px = 4;
  cli.add_option("map", path, "the map")->required()->type_name("MAP");
  cli.add_option("--png", png, "also write the grid as a picture: obstacles dark, the reachable area white, "
                               "free pockets grey, reachable cells on the map's edge red; a ROS map's image "
                               "shows through, half and half")
      ->type_name("OUT.png");
  cli.add_option("--cell-px", cell_px, "pixels per 0.2 m cell of the picture")->check(integer_in(1, 64))->capture_default_str();
  MapReading reading;
  cli.add_flag("--unknown-free", reading.unknown_is_free,
               "read a ROS map's unknown pixels as free (world.map_reading.unknown_is_free)");
  cli.add_option("--remove-specks", reading.remove_specks_below_m2,
                 "free groups of non-free pixels smaller than this, m^2 (world.map_reading.remove_specks_below_m2)")
      ->check(CLI::Range(0.0, kMaxSpeckAreaM2))
      ->type_name("M2");
  cli.add_option("--close-gaps", reading.close_gaps_up_to_m,
                 "close gaps in walls up to this wide, metres (world.map_reading.close_gaps_up_to_m)")
      ->check(CLI::Range(0.0, kMaxClosedGapM))
      ->type_name("M");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto map = load_map(path, reading);
  if (!map.ok()) {
    std::cerr << "mapless map-info: " << map.status().message() << "\n";
    return 1;
  }
  const MapSummary s = summarize_map(*map);
  const double cell_m2 = kCellSizeM * kCellSizeM;
  std::printf("%s: %s\n", map->source.c_str(), map->how_read.empty() ? "a generated building" : map->how_read.c_str());
  std::printf("grid: %d x %d cells (%.1f m x %.1f m)\n", map->width, map->height, map->width * kCellSizeM,
              map->height * kCellSizeM);
  std::printf("free: %d cells (%.1f m^2) in %d part(s); reachable: %d cells (%.1f m^2, %.0f %% of the map), where "
              "robots start and what the exploration rate counts\n",
              s.free_cells, s.free_cells * cell_m2, s.components, s.reachable_cells, s.reachable_cells * cell_m2,
              100.0 * s.reachable_cells / map->num_cells());
  if (map->origin_x_m != 0 || map->origin_y_m != 0 || map->origin_yaw_rad != 0) {
    const MapFramePoint c0 = cell_centre_in_map_frame(*map, {0, 0});
    std::printf("map frame: the grid's bottom-left corner at (%.3f, %.3f) m, turned %.4f rad; cell (0, 0)'s centre at "
                "(%.3f, %.3f) m\n",
                map->origin_x_m, map->origin_y_m, map->origin_yaw_rad, c0.x_m, c0.y_m);
  }
  for (const auto& c : map->cleaning) std::printf("reading: %s\n", c.c_str());
  const auto ext = std::filesystem::path(path).extension();
  const bool ros_map = ext == ".yaml" || ext == ".yml";
  if (reading.any() && !ros_map) {
    std::printf("reading: not applied (it reads ROS maps only)\n");
  }
  const auto warnings = map_warnings(*map, s);
  for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
  if (warnings.empty()) std::printf("no warning: the reachable area is closed by walls inside the map\n");
  if (!png.empty()) {
    std::optional<MapImage> source;
    if (ros_map) {
      auto image = load_ros_map_image(path);
      if (!image.ok()) {
        std::cerr << "mapless map-info: " << image.status().message() << "\n";
        return 1;
      }
      source = std::move(image).value();
    }
    if (auto st = write_png(grid_picture(*map, cell_px, source ? &*source : nullptr), png); !st.is_ok()) {
      std::cerr << "mapless map-info: " << st.message() << "\n";
      return 1;
    }
    std::printf("wrote %s\n", png.c_str());
  }
  return 0;
}

}  // namespace mapless::cli
