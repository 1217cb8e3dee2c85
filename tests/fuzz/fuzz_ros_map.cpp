// libFuzzer target: the ROS map loader (map_server YAML + PGM). The first input byte picks what is
// fuzzed: even, the YAML (with a fixed valid PGM beside it); odd, the PGM (with a fixed YAML). The
// loader reads files, so the input is written to a folder of this process's own.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mapless/simulator/grid_map.hpp"

namespace {

const std::string& dir() {
  static const std::string d = [] {
    auto p = std::filesystem::temp_directory_path() / ("mapless_fuzz_ros_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  return d;
}

void write(const std::string& name, const std::string& bytes) {
  std::ofstream(dir() + "/" + name, std::ios::binary | std::ios::trunc) << bytes;
}

constexpr const char* kYaml =
    "image: map.pgm\nresolution: 0.2\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

std::string pgm() {
  std::string s = "P5\n4 3\n255\n";
  for (int i = 0; i < 12; ++i) s.push_back(static_cast<char>(i == 5 || i == 6 ? 254 : 0));
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    write("map.yaml", body);
    write("map.pgm", pgm());
  } else {
    write("map.yaml", kYaml);
    write("map.pgm", body);
  }
  auto map = mapless::load_ros_map(dir() + "/map.yaml");
  if (!map.ok() && map.status().message().find(dir()) == std::string::npos) __builtin_trap();  // names the file
  if (map.ok() && static_cast<size_t>(map->num_cells()) != map->occupied.size()) __builtin_trap();
  return 0;
}
