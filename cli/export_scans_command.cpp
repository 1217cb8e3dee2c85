// `mapless export-scans`: the laser of mapless's world, cell by cell, for a simulator of another
// implementation that must see what ours sees (the ROS 2 test robot on Cyclone DDS).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/simulator/map_model.hpp"

namespace mapless::cli {

int export_scans_command(const std::vector<std::string>& argv) {
  CLI::App cli("Writes the scan mapless's world gives a lone robot in every reachable cell of a map (walls only, the "
               "experiment's laser range), so that another simulator can mirror its laser exactly. Format: 8 bytes "
               "\"MLSCANS1\", width and height (int32), then per cell, rows from the bottom: 1 byte reachable, and "
               "if reachable 360 float32 ranges in metres, beam b at b degrees from +x; little-endian.",
               "mapless export-scans");
  std::string config, map, out;
  cli.add_option("--config", config, "experiment file (its world's laser range and exploration radius)")->required()->type_name("FILE");
  cli.add_option("--map", map, "map file (default: the experiment's first)")->type_name("PATH");
  cli.add_option("--out", out, "file to write")->required()->type_name("OUT");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless export-scans: " << experiment.status().message() << "\n";
    return 1;
  }
  std::vector<std::string> files = experiment->map_files;
  if (!map.empty()) files = {map};
  if (files.empty()) {
    std::cerr << "mapless export-scans: the experiment names no map and --map is not given\n";
    return 1;
  }
  const auto& world = experiment->config.world();
  auto models = load_world_maps({files.front()}, world, false);
  if (!models.ok()) {
    std::cerr << "mapless export-scans: " << models.status().message() << "\n";
    return 1;
  }
  const MapModel& m = *models.value().front();
  const GridMap& g = m.grid();
  const std::string partial = out + ".partial";
  {
    std::ofstream f(partial, std::ios::binary);
    auto put32 = [&](std::int32_t v) {
      unsigned char b[4];
      for (int i = 0; i < 4; ++i) b[i] = static_cast<unsigned char>((static_cast<std::uint32_t>(v) >> (8 * i)) & 0xFF);
      f.write(reinterpret_cast<const char*>(b), 4);
    };
    f.write("MLSCANS1", 8);
    put32(g.width);
    put32(g.height);
    for (int i = 0; i < g.num_cells(); ++i) {
      const bool reachable = m.is_reachable(i);
      f.put(reachable ? 1 : 0);
      if (!reachable) continue;
      for (float r : m.static_scan(i)) {
        std::uint32_t bits;
        std::memcpy(&bits, &r, 4);
        put32(static_cast<std::int32_t>(bits));
      }
    }
    if (!f) {
      std::cerr << "mapless export-scans: cannot write " << partial << "\n";
      return 1;
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, out, ec);
  if (ec) {
    std::cerr << "mapless export-scans: " << out << ": " << ec.message() << "\n";
    return 1;
  }
  std::printf("wrote %s: %d x %d cells of %s, %d reachable, laser range %.2f m\n", out.c_str(), g.width, g.height, files.front().c_str(),
              m.num_reachable(), world.laser_range_m());
  return 0;
}

}  // namespace mapless::cli
