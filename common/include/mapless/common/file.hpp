#pragma once
// Files written whole or not at all.

#include <string>
#include <string_view>

#include "mapless/common/status.hpp"

namespace mapless {

/// Writes `contents` to `path` through PATH.partial renamed into place, so that a reader never
/// sees half a file and a failed write leaves none. The error names the file.
Status write_file_whole(const std::string& path, std::string_view contents);

}  // namespace mapless
