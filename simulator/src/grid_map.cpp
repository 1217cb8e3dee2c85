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
  double resolution = 0, free_thresh = 0.196, occupied_thresh = 0.65;
  double origin_x = 0, origin_y = 0, origin_yaw = 0;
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
  double origin_xyz[3] = {0, 0, 0};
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
    for (std::size_t i = 0; i < 3; ++i) origin_xyz[i] = origin[i].as<double>();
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
  for (const double v : origin_xyz) {
    if (!std::isfinite(v) || std::abs(v) > 1e6) {
      return yaml_error(yaml_path, "origin", "expected finite [x, y, yaw] within 1e6 (metres, radians)");
    }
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
  f.occupied_thresh = occupied_thresh;
  f.origin_x = origin_xyz[0];
  f.origin_y = origin_xyz[1];
  f.origin_yaw = origin_xyz[2];
  f.negate = negate;
  f.mode = mode;
  return f;
}

// Puts an image's blocked pixels (1 = not free, row 0 at the top) on `map`'s grid, which covers
// the image from its top-left corner: a blocked pixel blocks the cell its centre lies in (pixels
// finer than a cell: a speck blocks one cell, not the cells it straddles) and every cell whose
// centre it holds (pixels coarser than a cell). A wall of pixels joined by their sides so stays a
// wall of cells joined by their sides, with no corner a beam could slip through. A cell whose
// centre lies past the image is an obstacle (what lies there is unknown).
void put_on_grid(const std::vector<std::uint8_t>& blocked, int img_w, int img_h, double cells_per_pixel, GridMap& map) {
  map.occupied.assign(static_cast<size_t>(map.num_cells()), 0);
  // Cell column cx from the image's left, cell row ct from its top (the grid's row height-1-ct).
  const auto cell_of = [&](long px, long py) { return map.index(static_cast<int>(px), static_cast<int>(map.height - 1 - py)); };
  for (long py = 0; py < img_h; ++py) {
    for (long px = 0; px < img_w; ++px) {
      if (!blocked[static_cast<size_t>(py * img_w + px)]) continue;
      const auto cx = static_cast<long>(std::floor((static_cast<double>(px) + 0.5) * cells_per_pixel));
      const auto ct = static_cast<long>(std::floor((static_cast<double>(py) + 0.5) * cells_per_pixel));
      map.occupied[static_cast<size_t>(cell_of(cx, ct))] = 1;
    }
  }
  for (long ct = 0; ct < map.height; ++ct) {
    for (long cx = 0; cx < map.width; ++cx) {
      const auto px = static_cast<long>(std::floor((static_cast<double>(cx) + 0.5) / cells_per_pixel));
      const auto py = static_cast<long>(std::floor((static_cast<double>(ct) + 0.5) / cells_per_pixel));
      if (px >= img_w || py >= img_h || blocked[static_cast<size_t>(py * img_w + px)])
        map.occupied[static_cast<size_t>(cell_of(cx, ct))] = 1;
    }
  }
}

// Pixels that are 1 in `in` or within `r` pixels of one along both axes (a dilation by a square
// of 2r+1 pixels a side); outside the image counts as 0. Two passes of sliding counts.
std::vector<std::uint8_t> dilate_square(const std::vector<std::uint8_t>& in, int w, int h, int r) {
  std::vector<std::uint8_t> across(in.size(), 0), out(in.size(), 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = &in[static_cast<size_t>(y) * static_cast<size_t>(w)];
    int count = 0;
    for (int x = 0; x < std::min(r, w); ++x) count += row[x];
    for (int x = 0; x < w; ++x) {
      if (x + r < w) count += row[x + r];
      if (x - r - 1 >= 0) count -= row[x - r - 1];
      across[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] = count > 0 ? 1 : 0;
    }
  }
  std::vector<int> count(static_cast<size_t>(w), 0);
  const auto at = [w](int x, int y) { return static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x); };
  for (int y = 0; y < std::min(r, h); ++y)
    for (int x = 0; x < w; ++x) count[static_cast<size_t>(x)] += across[at(x, y)];
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (y + r < h) count[static_cast<size_t>(x)] += across[at(x, y + r)];
      if (y - r - 1 >= 0) count[static_cast<size_t>(x)] -= across[at(x, y - r - 1)];
      out[at(x, y)] = count[static_cast<size_t>(x)] > 0 ? 1 : 0;
    }
  }
  return out;
}

// The cleaning of MapReading on an image's blocked pixels, with what it changed on the grid.
struct Cleaning {
  int specks = 0;
  long speck_pixels = 0;
  long closed_pixels = 0;
};

// Frees each 8-connected group of blocked pixels of fewer than `max_pixels` pixels.
void remove_specks(std::vector<std::uint8_t>& blocked, int w, int h, long max_pixels, Cleaning& done) {
  std::vector<std::uint8_t> searched(blocked.size(), 0);
  std::vector<long> group;
  for (long start = 0; start < static_cast<long>(blocked.size()); ++start) {
    if (!blocked[static_cast<size_t>(start)] || searched[static_cast<size_t>(start)]) continue;
    group.assign(1, start);
    searched[static_cast<size_t>(start)] = 1;
    for (size_t q = 0; q < group.size(); ++q) {
      const long x = group[q] % w, y = group[q] / w;
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          const long nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const long n = ny * w + nx;
          if (!blocked[static_cast<size_t>(n)] || searched[static_cast<size_t>(n)]) continue;
          searched[static_cast<size_t>(n)] = 1;
          group.push_back(n);
        }
      }
    }
    if (static_cast<long>(group.size()) >= max_pixels) continue;
    ++done.specks;
    done.speck_pixels += static_cast<long>(group.size());
    for (const long p : group) blocked[static_cast<size_t>(p)] = 0;
  }
}

// Closes gaps of up to 2r pixels between blocked pixels: a dilation then an erosion by a square of
// 2r+1 pixels, outside the image counting as blocked for the erosion (so nothing near the edge
// reopens).
void close_gaps(std::vector<std::uint8_t>& blocked, int w, int h, int r, Cleaning& done) {
  std::vector<std::uint8_t> open = dilate_square(blocked, w, h, r);
  for (auto& v : open) v = v ? 0 : 1;  // free after the dilation
  const std::vector<std::uint8_t> reopened = dilate_square(open, w, h, r);
  for (size_t i = 0; i < blocked.size(); ++i) {
    if (blocked[i] || reopened[i]) continue;
    blocked[i] = 1;
    ++done.closed_pixels;
  }
}

std::string cells_changed_note(const GridMap& before, const GridMap& after, const char* turned,
                               std::vector<int>& cleaned) {
  int changed = 0;
  int first = -1;
  for (int i = 0; i < before.num_cells(); ++i) {
    if (before.occupied[static_cast<size_t>(i)] == after.occupied[static_cast<size_t>(i)]) continue;
    if (first < 0) first = i;
    ++changed;
    cleaned.push_back(i);
  }
  if (changed == 0) return "no cell changed";
  return std::to_string(changed) + " cell(s) turned " + turned + ", the first at cell (" +
         std::to_string(first % before.width) + ", " + std::to_string(first / before.width) + ")";
}

std::string format_g(const char* format, double v) {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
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

Result<GridMap> load_ros_map(const std::string& yaml_path, const MapReading& reading) {
  if (!(reading.remove_specks_below_m2 >= 0 && reading.remove_specks_below_m2 <= kMaxSpeckAreaM2)) {
    return Status::invalid_argument(yaml_path + ": map reading: remove_specks_below_m2 " +
                                    format_g("%g", reading.remove_specks_below_m2) + " is outside [0, " +
                                    format_g("%g", kMaxSpeckAreaM2) + "] m^2");
  }
  if (!(reading.close_gaps_up_to_m >= 0 && reading.close_gaps_up_to_m <= kMaxClosedGapM)) {
    return Status::invalid_argument(yaml_path + ": map reading: close_gaps_up_to_m " +
                                    format_g("%g", reading.close_gaps_up_to_m) + " is outside [0, " +
                                    format_g("%g", kMaxClosedGapM) + "] m");
  }
  auto file = read_ros_map_file(yaml_path);
  if (!file.ok()) return file.status();
  const GreyImage& g = file->image;
  const double resolution = file->resolution, free_thresh = file->free_thresh;
  const double occupied_thresh = file->occupied_thresh;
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
  // What a pixel says, by the map_server mode: free, occupied, or unknown (in trinary and scale
  // mode an occupancy between the thresholds, which scale mode gives as a probability; in raw mode
  // a value over 100). A robot does not go where the map does not say free, unless the user reads
  // unknown space as free.
  const bool raw = mode == "raw";
  enum class Says { kFree, kOccupied, kUnknown };
  const auto says = [&](std::uint8_t v) {
    if (raw) {
      if (v > 100) return Says::kUnknown;
      return v / 100.0 < free_thresh ? Says::kFree : Says::kOccupied;
    }
    const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
    if (p < free_thresh) return Says::kFree;
    return p > occupied_thresh ? Says::kOccupied : Says::kUnknown;
  };
  std::vector<std::uint8_t> blocked(g.pixels.size(), 0);
  long unknown_pixels = 0;
  for (size_t i = 0; i < g.pixels.size(); ++i) {
    const Says s = says(g.pixels[i]);
    if (s == Says::kUnknown) ++unknown_pixels;
    blocked[i] = s == Says::kOccupied || (s == Says::kUnknown && !reading.unknown_is_free) ? 1 : 0;
  }

  GridMap map;
  map.width = static_cast<int>(cells_w);
  map.height = static_cast<int>(cells_h);
  map.source = yaml_path;
  map.from_image = true;
  {
    const double k = kCellSizeM / resolution;
    const bool divides = std::abs(k - std::round(k)) < 1e-6 * k && std::round(k) >= 1;
    char text[700];
    std::snprintf(text, sizeof text,
                  "a ROS map: %d x %d pixels of %g m, %s mode%s, free below %g; %s onto %ld x %ld cells of 0.2 m, "
                  "each pixel that is not free (occupied, %sbetween the thresholds) blocking %s",
                  g.width, g.height, resolution, mode.c_str(), negate && mode != "raw" ? ", negated" : "", free_thresh,
                  divides ? "read in blocks of pixels" : "resampled", cells_w, cells_h,
                  reading.unknown_is_free ? "" : "unknown or ",
                  divides ? "its cell" : "the cell its centre lies in and the cells whose centres it holds");
    map.how_read = text;
  }
  // map_server's origin is the image's bottom-left corner; the grid's bottom row reaches below it
  // by what the cells overrun the image, in the image's frame, which the yaw turns.
  {
    const double below_m = static_cast<double>(cells_h) * kCellSizeM - g.height * resolution;
    const double c = std::cos(file->origin_yaw), s = std::sin(file->origin_yaw);
    map.origin_x_m = file->origin_x + s * below_m;
    map.origin_y_m = file->origin_y - c * below_m;
    map.origin_yaw_rad = file->origin_yaw;
  }
  put_on_grid(blocked, g.width, g.height, cells_per_pixel, map);
  if (reading.unknown_is_free && unknown_pixels > 0) {
    map.cleaning.push_back("read " + std::to_string(unknown_pixels) + " unknown pixel(s) as free (unknown_is_free)");
  }
  Cleaning done;
  if (reading.remove_specks_below_m2 > 0) {
    const auto max_pixels = static_cast<long>(std::ceil(reading.remove_specks_below_m2 / (resolution * resolution) - 1e-9));
    remove_specks(blocked, g.width, g.height, max_pixels, done);
    GridMap after = map;
    put_on_grid(blocked, g.width, g.height, cells_per_pixel, after);
    map.cleaning.push_back("removed " + std::to_string(done.specks) + " speck(s) below " +
                           format_g("%g", reading.remove_specks_below_m2) + " m^2 (" +
                           std::to_string(done.speck_pixels) + " pixel(s)): " +
                           cells_changed_note(map, after, "free", map.cleaned_cells));
    map.occupied = std::move(after.occupied);
  }
  if (reading.close_gaps_up_to_m > 0) {
    const int r = std::max(1, static_cast<int>(std::ceil(reading.close_gaps_up_to_m / (2 * resolution) - 1e-9)));
    close_gaps(blocked, g.width, g.height, r, done);
    GridMap after = map;
    put_on_grid(blocked, g.width, g.height, cells_per_pixel, after);
    map.cleaning.push_back("closed gaps up to " + format_g("%g", reading.close_gaps_up_to_m) + " m (" +
                           std::to_string(2 * r) + " pixels) in walls: " + std::to_string(done.closed_pixels) +
                           " pixel(s) made obstacle, " + cells_changed_note(map, after, "obstacle", map.cleaned_cells));
    map.occupied = std::move(after.occupied);
  }
  int free_cells = 0;
  for (const auto o : map.occupied) free_cells += o == 0 ? 1 : 0;
  if (free_cells == 0) return Status::invalid_argument(yaml_path + ": no free cell in the map image");
  return map;
}

MapFramePoint cell_centre_in_map_frame(const GridMap& map, Cell cell) {
  const double lx = (cell.x + 0.5) * kCellSizeM, ly = (cell.y + 0.5) * kCellSizeM;
  const double c = std::cos(map.origin_yaw_rad), s = std::sin(map.origin_yaw_rad);
  return {map.origin_x_m + c * lx - s * ly, map.origin_y_m + s * lx + c * ly};
}

Cell map_frame_to_cell(const GridMap& map, double x_m, double y_m) {
  const double dx = x_m - map.origin_x_m, dy = y_m - map.origin_y_m;
  const double c = std::cos(map.origin_yaw_rad), s = std::sin(map.origin_yaw_rad);
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  return {static_cast<int>(std::floor(lx / kCellSizeM)), static_cast<int>(std::floor(ly / kCellSizeM))};
}

Result<GridMap> load_map(const std::string& path, const MapReading& reading) {
  if (is_generated_map_name(path)) return generate_named_building(path);
  const auto ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return load_ros_map(path, reading);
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
  if (map.from_image && map.num_cells() > 0 && s.reachable_cells > 0.9 * map.num_cells()) {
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
