#include "json_file.hpp"

#include <fstream>
#include <sstream>

#include "mapless/common/file.hpp"

namespace mapless::cli {

Status write_json_file(const std::string& path, const nlohmann::json& j) {
  return write_file_whole(path, j.dump(2) + "\n");
}

Result<nlohmann::json> read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::not_found(path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    return Status::invalid_argument(path + ": not JSON: " + e.what());
  }
}

}  // namespace mapless::cli
