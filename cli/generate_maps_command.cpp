// `mapless generate-maps`: seeded buildings (simulator/include/mapless/simulator/building.hpp)
// written as ASCII maps, one file per seed: a family of floor plans to train or test on that
// anyone can regenerate from the command line.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/file.hpp"
#include "mapless/simulator/building.hpp"

namespace mapless::cli {
namespace {

namespace fs = std::filesystem;

}  // namespace

int generate_maps_command(const std::vector<std::string>& argv) {
  CLI::App cli(
      "Writes seeded buildings as ASCII maps: rooms split by walls with doors, corridors with rooms off "
      "them, or open halls, with clutter; every free cell reachable. One file per seed, named "
      "KIND_WxH_SEED.txt; the same options give the same files.",
      "mapless generate-maps");
  std::string kind_arg = "rooms", size_arg = "40x30", out;
  std::uint64_t seed = 1;
  int count = 1;
  BuildingSpec spec;
  cli.add_option("--kind", kind_arg, "rooms, corridors or hall")->capture_default_str();
  cli.add_option("--size", size_arg, "width x height in cells of 0.2 m, the outer wall included (at least 20x15)")
      ->capture_default_str()
      ->type_name("WxH");
  cli.add_option("--seed", seed, "seed of the first building; the others take the next seeds")->capture_default_str();
  cli.add_option("--count", count, "buildings to write")->check(integer_in(1, 10000))->capture_default_str();
  cli.add_option("--clutter", spec.clutter, "share of the free cells covered by boxes, in [0, 0.2]")
      ->capture_default_str();
  cli.add_option("--min-door", spec.min_door_cells, "narrowest door, cells")->capture_default_str();
  cli.add_option("--max-door", spec.max_door_cells, "widest door, cells")->capture_default_str();
  cli.add_option("--out", out, "folder to write into (made if missing)")->required()->type_name("DIR");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto kind = building_kind(kind_arg);
  if (!kind.ok()) {
    std::cerr << "mapless generate-maps: --kind: " << kind.status().message() << "\n";
    return 2;
  }
  spec.kind = *kind;
  if (!parse_building_size(size_arg, spec.width, spec.height)) {
    std::cerr << "mapless generate-maps: --size " << size_arg << ": expected WxH, e.g. 100x60\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "mapless generate-maps: --out " << out << ": " << ec.message() << "\n";
    return 1;
  }
  for (int i = 0; i < count; ++i) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(i);
    auto grid = generate_building(spec, s);
    if (!grid.ok()) {
      std::cerr << "mapless generate-maps: " << grid.status().message() << "\n";
      return 2;
    }
    const fs::path path = fs::path(out) / (kind_arg + "_" + std::to_string(spec.width) + "x" +
                                           std::to_string(spec.height) + "_" + std::to_string(s) + ".txt");
    if (auto w = write_file_whole(path.string(), to_ascii(*grid)); !w.is_ok()) {
      std::cerr << "mapless generate-maps: " << w.message() << "\n";
      return 1;
    }
    int free = 0;
    for (auto c : grid->occupied) free += c == 0;
    std::printf("%s: %d x %d cells, %d free\n", path.string().c_str(), grid->width, grid->height, free);
  }
  return 0;
}

}  // namespace mapless::cli
