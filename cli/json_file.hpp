#pragma once
// JSON files of the `mapless` tool (nlohmann-json): written whole or not at all, read with errors
// that name the file.

#include <nlohmann/json.hpp>

#include <string>

#include "mapless/common/status.hpp"

namespace mapless::cli {

/// Writes `j` (indented, one trailing newline) to `path` through a temporary file renamed into
/// place, so that a reader never sees half a file.
Status write_json_file(const std::string& path, const nlohmann::json& j);

/// Reads and parses the JSON file `path`; the error names the file and where parsing stopped.
Result<nlohmann::json> read_json_file(const std::string& path);

}  // namespace mapless::cli
