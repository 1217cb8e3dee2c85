#include "mapless/simulator/grid_map.hpp"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "mapless/common/config.hpp"
#include "mapless/simulator/building.hpp"

namespace mapless {
namespace {

namespace fs = std::filesystem;

Result<std::string> read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::not_found(path + ": cannot open " + what);
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) return Status::io_error(path + ": read error");
  return os.str();
}

// An 8-bit grey image, row 0 at the top.
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

Result<GreyImage> read_png(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    return Status::invalid_argument(path + ": not a readable PNG image (" + image.message + ")");
  }
  if (image.width == 0 || image.height == 0 || image.width > 1u << 16 || image.height > 1u << 16) {
    png_image_free(&image);
    return Status::invalid_argument(path + ": PNG size " + std::to_string(image.width) + " x " +
                                    std::to_string(image.height) + " is outside 1..65536 pixels");
  }
  image.format = PNG_FORMAT_GRAY;
  GreyImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  const png_color background{255, 255, 255};  // transparent pixels read as white, i.e. free
  if (!png_image_finish_read(&image, &background, out.pixels.data(), 0, nullptr)) {
    std::string message = image.message;
    png_image_free(&image);
    return Status::invalid_argument(path + ": corrupt PNG image (" + message + ")");
  }
  return out;
}

// PGM P5 (binary) or P2 (text), maxval up to 65535 (scaled to 8 bits).
Result<GreyImage> read_pgm(const std::string& path) {
  auto data = read_file(path, "map image");
  if (!data.ok()) return data.status();
  const std::string& s = data.value();
  size_t pos = 0;
  auto skip_space_and_comments = [&] {
    while (pos < s.size()) {
      if (s[pos] == '#') {
        while (pos < s.size() && s[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(s[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
  };
  auto read_int = [&](long& value) -> bool {
    skip_space_and_comments();
    if (pos >= s.size() || !std::isdigit(static_cast<unsigned char>(s[pos]))) return false;
    value = 0;
    while (pos < s.size() && std::isdigit(static_cast<unsigned char>(s[pos]))) {
      value = value * 10 + (s[pos] - '0');
      if (value > 1 << 20) return false;
      ++pos;
    }
    return true;
  };
  if (s.size() < 2 || s[0] != 'P' || (s[1] != '5' && s[1] != '2')) {
    return Status::invalid_argument(path + ": not a PGM image (expected magic P5 or P2)");
  }
  const bool binary = s[1] == '5';
  pos = 2;
  long w = 0, h = 0, maxval = 0;
  if (!read_int(w) || !read_int(h) || !read_int(maxval)) {
    return Status::invalid_argument(path + ": bad PGM header (expected width, height and maxval)");
  }
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536) {
    return Status::invalid_argument(path + ": PGM size " + std::to_string(w) + " x " + std::to_string(h) +
                                    " is outside 1..65536 pixels");
  }
  if (maxval <= 0 || maxval > 65535) {
    return Status::invalid_argument(path + ": PGM maxval " + std::to_string(maxval) + " is outside 1..65535");
  }
  GreyImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  img.pixels.resize(n);
  auto scale = [&](long v) { return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval); };
  if (binary) {
    ++pos;  // exactly one whitespace after maxval
    const size_t bytes_per = maxval > 255 ? 2 : 1;
    if (s.size() < pos + n * bytes_per) {
      return Status::invalid_argument(path + ": PGM data truncated (expected " + std::to_string(n * bytes_per) +
                                      " bytes of pixels, found " + std::to_string(s.size() > pos ? s.size() - pos : 0) +
                                      ")");
    }
    for (size_t i = 0; i < n; ++i) {
      long v = static_cast<unsigned char>(s[pos + i * bytes_per]);
      if (bytes_per == 2) v = v * 256 + static_cast<unsigned char>(s[pos + i * 2 + 1]);
      if (v > maxval) return Status::invalid_argument(path + ": PGM pixel value above maxval");
      img.pixels[i] = scale(v);
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      long v = 0;
      if (!read_int(v) || v > maxval) {
        return Status::invalid_argument(path + ": PGM pixel " + std::to_string(i) + " missing or above maxval");
      }
      img.pixels[i] = scale(v);
    }
  }
  return img;
}

Status yaml_error(const std::string& path, const std::string& field, const std::string& what) {
  return Status::invalid_argument(path + ": field '" + field + "': " + what);
}

}  // namespace

Result<GridMap> parse_ascii_map(std::string_view text, const std::string& source) {
  std::vector<std::string_view> rows;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    rows.push_back(line);
    start = end + 1;
  }
  while (!rows.empty() && rows.back().empty()) rows.pop_back();  // trailing blank lines
  if (rows.empty()) return Status::invalid_argument(source + ": empty map (expected rows of '#' and '.')");
  const size_t width = rows.front().size();
  if (width == 0) return Status::invalid_argument(source + ": line 1: empty row (expected '#' and '.')");
  if (width > kMaxMapSideCells || rows.size() > kMaxMapSideCells) {
    return Status::invalid_argument(source + ": map of " + std::to_string(width) + " x " + std::to_string(rows.size()) +
                                    " cells is larger than " + std::to_string(kMaxMapSideCells) + " cells a side");
  }
  GridMap map;
  map.width = static_cast<int>(width);
  map.height = static_cast<int>(rows.size());
  map.source = source;
  map.how_read = "an ASCII grid, one character per 0.2 m cell";
  map.occupied.assign(static_cast<size_t>(map.num_cells()), 1);
  int free_cells = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto& line = rows[r];
    if (line.size() != width) {
      return Status::invalid_argument(source + ": line " + std::to_string(r + 1) + ": ragged row of " +
                                      std::to_string(line.size()) + " cells (expected " + std::to_string(width) +
                                      ", the width of line 1)");
    }
    const int y = map.height - 1 - static_cast<int>(r);
    for (size_t c = 0; c < width; ++c) {
      const char ch = line[c];
      if (ch == '.') {
        map.occupied[static_cast<size_t>(map.index(static_cast<int>(c), y))] = 0;
        ++free_cells;
      } else if (ch != '#') {
        std::string shown = std::isprint(static_cast<unsigned char>(ch)) ? std::string(1, ch) : "\\x" + [&] {
          char buf[3];
          std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned char>(ch));
          return std::string(buf);
        }();
        return Status::invalid_argument(source + ": line " + std::to_string(r + 1) + ", column " +
                                        std::to_string(c + 1) + ": unknown character '" + shown +
                                        "' (expected '#' obstacle or '.' free)");
      }
    }
  }
  if (free_cells == 0) return Status::invalid_argument(source + ": no free cell ('.') in the map");
  return map;
}

Result<GridMap> load_ascii_map(const std::string& path) {
  auto text = read_file(path, "map file");
  if (!text.ok()) return text.status();
  return parse_ascii_map(text.value(), path);
}

namespace {

// A map_server YAML file read and checked, with its image.
struct RosMapFile {
  GreyImage image;
  double resolution = 0, free_thresh = 0.196;
  int negate = 0;
  std::string mode = "trinary";
};

Result<RosMapFile> read_ros_map_file(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    return Status::not_found(yaml_path + ": cannot open map YAML file");
  } catch (const YAML::Exception& e) {
    return Status::invalid_argument(yaml_path + ": line " + std::to_string(e.mark.line + 1) + ": bad YAML: " + e.msg);
  }
  if (!root.IsMap())
    return Status::invalid_argument(yaml_path + ": expected a YAML mapping with image, resolution, origin");

  std::string image;
  double resolution = 0, occupied_thresh = 0.65, free_thresh = 0.196;
  int negate = 0;
  std::string mode = "trinary";
  try {
    if (!root["image"]) return yaml_error(yaml_path, "image", "missing (expected the image file name)");
    image = root["image"].as<std::string>();
    if (!root["resolution"]) return yaml_error(yaml_path, "resolution", "missing (expected metres per pixel)");
    resolution = root["resolution"].as<double>();
    if (!root["origin"]) return yaml_error(yaml_path, "origin", "missing (expected [x, y, yaw])");
    const auto origin = root["origin"];
    if (!origin.IsSequence() || origin.size() != 3) return yaml_error(yaml_path, "origin", "expected [x, y, yaw]");
    for (const auto& v : origin) (void)v.as<double>();
    if (root["negate"]) negate = root["negate"].as<int>();
    if (root["occupied_thresh"]) occupied_thresh = root["occupied_thresh"].as<double>();
    if (root["free_thresh"]) free_thresh = root["free_thresh"].as<double>();
    if (root["mode"]) mode = root["mode"].as<std::string>();
  } catch (const YAML::Exception& e) {
    return Status::invalid_argument(yaml_path + ": line " + std::to_string(e.mark.line + 1) + ": wrong type: " + e.msg);
  }
  if (!(resolution > 0) || !std::isfinite(resolution)) {
    return yaml_error(yaml_path, "resolution", std::to_string(resolution) + " must be > 0");
  }
  if (resolution < kMinMapResolutionM || resolution > kMaxMapResolutionM) {
    return yaml_error(yaml_path, "resolution",
                      std::to_string(resolution) + " m per pixel is outside [" + std::to_string(kMinMapResolutionM) + ", " +
                          std::to_string(kMaxMapResolutionM) + "]");
  }
  if (negate != 0 && negate != 1) return yaml_error(yaml_path, "negate", "expected 0 or 1");
  if (!(occupied_thresh >= 0 && occupied_thresh <= 1)) {
    return yaml_error(yaml_path, "occupied_thresh", "expected a value in [0, 1]");
  }
  if (!(free_thresh >= 0 && free_thresh <= occupied_thresh)) {
    return yaml_error(yaml_path, "free_thresh", "expected a value in [0, occupied_thresh]");
  }
  if (mode != "trinary" && mode != "scale" && mode != "raw") {
    return yaml_error(yaml_path, "mode", "'" + mode + "' is not a map_server mode (expected trinary, scale or raw)");
  }

  fs::path image_path(image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  std::error_code ec;
  if (!fs::is_regular_file(image_path, ec)) {
    return yaml_error(yaml_path, "image", "image file '" + image_path.string() + "' does not exist");
  }
  const auto ext = image_path.extension().string();
  Result<GreyImage> img =
      (ext == ".png" || ext == ".PNG") ? read_png(image_path.string()) : read_pgm(image_path.string());
  if (!img.ok()) return img.status().with_context(yaml_path);
  RosMapFile f;
  f.image = std::move(img).value();
  f.resolution = resolution;
  f.free_thresh = free_thresh;
  f.negate = negate;
  f.mode = mode;
  return f;
}

}  // namespace

Result<MapImage> load_ros_map_image(const std::string& yaml_path) {
  auto f = read_ros_map_file(yaml_path);
  if (!f.ok()) return f.status();
  MapImage m;
  m.width = f->image.width;
  m.height = f->image.height;
  m.resolution_m = f->resolution;
  m.pixels = std::move(f->image.pixels);
  return m;
}

Result<GridMap> load_ros_map(const std::string& yaml_path) {
  auto file = read_ros_map_file(yaml_path);
  if (!file.ok()) return file.status();
  const GreyImage& g = file->image;
  const double resolution = file->resolution, free_thresh = file->free_thresh;
  const int negate = file->negate;
  const std::string& mode = file->mode;

  // The grid covers the image from its top-left corner; a last column or row of cells may reach
  // past the image (what lies there is unknown).
  const double cells_per_pixel = resolution / kCellSizeM;
  const auto cells_for = [&](int pixels) { return static_cast<long>(std::ceil(pixels * cells_per_pixel - 1e-9)); };
  const long cells_w = cells_for(g.width), cells_h = cells_for(g.height);
  if (cells_w > kMaxMapSideCells || cells_h > kMaxMapSideCells) {
    return Status::invalid_argument(yaml_path + ": map of " + std::to_string(cells_w) + " x " +
                                    std::to_string(cells_h) + " cells is larger than " +
                                    std::to_string(kMaxMapSideCells) + " cells a side");
  }
  // What a pixel says, by the map_server mode: free, or not (occupied, unknown, or a probability
  // between the thresholds: a robot does not go where the map does not say free).
  const bool raw = mode == "raw";
  const auto pixel_free = [&](std::uint8_t v) {
    if (raw) return v <= 100 && v / 100.0 < free_thresh;  // 0-100 occupancy, above: unknown
    const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
    return p < free_thresh;
  };
  GridMap map;
  map.width = static_cast<int>(cells_w);
  map.height = static_cast<int>(cells_h);
  map.source = yaml_path;
  {
    const double k = kCellSizeM / resolution;
    const bool divides = std::abs(k - std::round(k)) < 1e-6 * k && std::round(k) >= 1;
    char text[640];
    std::snprintf(text, sizeof text,
                  "a ROS map: %d x %d pixels of %g m, %s mode%s, free below %g; %s onto %ld x %ld cells of 0.2 m, "
                  "each pixel that is not free (occupied, unknown or between the thresholds) blocking %s",
                  g.width, g.height, resolution, mode.c_str(), negate && mode != "raw" ? ", negated" : "", free_thresh,
                  divides ? "read in blocks of pixels" : "resampled", cells_w, cells_h,
                  divides ? "its cell" : "the cell its centre lies in and the cells whose centres it holds");
    map.how_read = text;
  }
  map.occupied.assign(static_cast<size_t>(map.num_cells()), 0);
  // Cell column cx from the image's left, cell row ct from its top (the grid's row height-1-ct).
  const auto cell_of = [&](long px, long py) { return map.index(static_cast<int>(px), static_cast<int>(map.height - 1 - py)); };
  // A pixel that is not free blocks the cell its centre lies in (pixels finer than a cell: a
  // speck blocks one cell, not the cells it straddles) and every cell whose centre it holds
  // (pixels coarser than a cell). A wall of pixels joined by their sides so stays a wall of cells
  // joined by their sides, with no corner a beam could slip through.
  for (long py = 0; py < g.height; ++py) {
    for (long px = 0; px < g.width; ++px) {
      if (pixel_free(g.pixels[static_cast<size_t>(py * g.width + px)])) continue;
      const auto cx = static_cast<long>(std::floor((static_cast<double>(px) + 0.5) * cells_per_pixel));
      const auto ct = static_cast<long>(std::floor((static_cast<double>(py) + 0.5) * cells_per_pixel));
      map.occupied[static_cast<size_t>(cell_of(cx, ct))] = 1;
    }
  }
  for (long ct = 0; ct < cells_h; ++ct) {
    for (long cx = 0; cx < cells_w; ++cx) {
      const auto px = static_cast<long>(std::floor((static_cast<double>(cx) + 0.5) / cells_per_pixel));
      const auto py = static_cast<long>(std::floor((static_cast<double>(ct) + 0.5) / cells_per_pixel));
      // A centre past the image is unknown.
      if (px >= g.width || py >= g.height || !pixel_free(g.pixels[static_cast<size_t>(py * g.width + px)]))
        map.occupied[static_cast<size_t>(cell_of(cx, ct))] = 1;
    }
  }
  int free_cells = 0;
  for (const auto o : map.occupied) free_cells += o == 0 ? 1 : 0;
  if (free_cells == 0) return Status::invalid_argument(yaml_path + ": no free cell in the map image");
  return map;
}

Result<GridMap> load_map(const std::string& path) {
  if (is_generated_map_name(path)) return generate_named_building(path);
  const auto ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return load_ros_map(path);
  return load_ascii_map(path);
}

GridMap transformed(const GridMap& map, int symmetry) {
  if (symmetry == 0) return map;
  const bool swap = (symmetry & 4) != 0;
  GridMap out;
  out.width = swap ? map.height : map.width;
  out.height = swap ? map.width : map.height;
  out.source = map.source + " [symmetry " + std::to_string(symmetry) + "]";
  out.occupied.assign(map.occupied.size(), 1);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      int tx = swap ? y : x, ty = swap ? x : y;
      if (symmetry & 1) tx = out.width - 1 - tx;
      if (symmetry & 2) ty = out.height - 1 - ty;
      out.occupied[static_cast<size_t>(out.index(tx, ty))] = map.occupied[static_cast<size_t>(map.index(x, y))];
    }
  }
  return out;
}

namespace {

// Calls `visit` with each 4-connected component of free cells (grid indices, in search order),
// searching from index 0 up.
template <class Visit>
void for_each_free_component(const GridMap& map, const Visit& visit) {
  const int n = map.num_cells();
  std::vector<std::uint8_t> searched(static_cast<size_t>(n), 0);
  std::vector<int> current;
  for (int start = 0; start < n; ++start) {
    if (map.occupied[static_cast<size_t>(start)] || searched[static_cast<size_t>(start)]) continue;
    current.assign(1, start);  // the component, and the search's queue
    searched[static_cast<size_t>(start)] = 1;
    for (size_t q = 0; q < current.size(); ++q) {
      const int c = current[q], x = c % map.width, y = c / map.width;
      for (int a = 0; a < kNumActions; ++a) {
        const int nx = x + kActionDx[a], ny = y + kActionDy[a];
        if (!map.is_free(nx, ny) || searched[static_cast<size_t>(map.index(nx, ny))]) continue;
        searched[static_cast<size_t>(map.index(nx, ny))] = 1;
        current.push_back(map.index(nx, ny));
      }
    }
    visit(current);
  }
}

}  // namespace

std::vector<int> largest_free_component(const GridMap& map) {
  std::vector<int> best;
  for_each_free_component(map, [&best](std::vector<int>& component) {
    if (component.size() > best.size()) best.swap(component);
  });
  return best;
}

MapSummary summarize_map(const GridMap& map) {
  MapSummary s;
  for_each_free_component(map, [&](const std::vector<int>& component) {
    ++s.components;
    s.free_cells += static_cast<int>(component.size());
    if (static_cast<int>(component.size()) <= s.reachable_cells) return;  // ties to the first, as largest_free_component
    s.reachable_cells = static_cast<int>(component.size());
    s.reachable_on_edge = 0;
    for (const int c : component) {
      const int x = c % map.width, y = c / map.width;
      if (x == 0 || y == 0 || x == map.width - 1 || y == map.height - 1) ++s.reachable_on_edge;
    }
  });
  return s;
}

std::vector<std::string> map_warnings(const GridMap& map, const MapSummary& s) {
  std::vector<std::string> out;
  if (s.reachable_on_edge > 0) {
    out.push_back(map.source + ": the reachable area runs to the map's edge (" + std::to_string(s.reachable_on_edge) +
                  " cells on it): the building may be open to its outside, through a hole in a wall or past the "
                  "image, and the exploration rate would count what lies outside");
  }
  if (map.num_cells() > 0 && s.reachable_cells > 0.9 * map.num_cells()) {
    out.push_back(map.source + ": the reachable area fills " +
                  std::to_string(static_cast<int>(100.0 * s.reachable_cells / map.num_cells())) +
                  " % of the map: is this the outside of a building rather than its inside?");
  }
  return out;
}

std::string to_ascii(const GridMap& map) {
  std::string out;
  out.reserve(static_cast<size_t>((map.width + 1) * map.height));
  for (int y = map.height - 1; y >= 0; --y) {
    for (int x = 0; x < map.width; ++x) out += map.is_free(x, y) ? '.' : '#';
    out += '\n';
  }
  return out;
}

}  // namespace mapless
