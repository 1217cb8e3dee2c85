#pragma once
// Test-only helpers: maps from strings, models, default experiments, paths in the source tree.

#include <memory>
#include <string>

#include "mapless/simulator/map_model.hpp"
#include "mapless_config.pb.h"

namespace mapless::test {

/// Parses an ASCII map or fails the test (throws).
GridMap ascii_map(const std::string& text);
/// A model of an ASCII map with the given laser range and exploration radius.
std::shared_ptr<const MapModel> model_of(const std::string& text, double range_m = 3.5, double radius_m = 2.0);
/// An experiment with every default, `robots` robots and one map entry.
config::Experiment default_experiment(int robots = 1);
/// Absolute path of a file in the source tree.
std::string source_path(const std::string& relative);
/// A fresh empty temporary folder for this test.
std::string temp_dir();
/// Writes `text` to `path`.
void write_file(const std::string& path, const std::string& text);
/// Reads a whole file.
std::string read_file(const std::string& path);
/// An open room of w x h free cells with a wall border.
std::string open_room(int w, int h);

}  // namespace mapless::test
