#include "test_maps.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace mapless::test {

GridMap ascii_map(const std::string& text) {
  auto m = parse_ascii_map(text, "test map");
  if (!m.ok()) throw std::runtime_error(m.status().message());
  return std::move(m).value();
}

std::shared_ptr<const MapModel> model_of(const std::string& text, double range_m, double radius_m) {
  return std::make_shared<const MapModel>(ascii_map(text), std::make_shared<const RayTable>(range_m), radius_m);
}

config::Experiment default_experiment(int robots) {
  config::Experiment e;
  e.add_map("test map");
  e.mutable_world()->set_num_robots(robots);
  return e;
}

std::string source_path(const std::string& relative) { return std::string(MAPLESS_SOURCE_DIR) + "/" + relative; }

std::string temp_dir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "mapless";
  for (auto& c : name) {
    if (c == '/') c = '_';
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mapless_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string open_room(int w, int h) {
  std::string s(static_cast<size_t>(w + 2), '#');
  s += '\n';
  for (int y = 0; y < h; ++y) s += "#" + std::string(static_cast<size_t>(w), '.') + "#\n";
  s += std::string(static_cast<size_t>(w + 2), '#') + "\n";
  return s;
}

}  // namespace mapless::test
