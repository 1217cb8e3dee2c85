#include "mapless/common/file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace mapless {

Status write_file_whole(const std::string& path, std::string_view contents) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    if (!out) {
      std::remove(partial.c_str());
      return Status::io_error("cannot write " + path);
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::remove(partial.c_str());
    return Status::io_error("cannot write " + path + ": " + ec.message());
  }
  return Status::ok();
}

}  // namespace mapless
