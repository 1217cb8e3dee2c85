#include "mapless/trainer/render.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

namespace mapless {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

constexpr Rgb kObstacle{60, 60, 64}, kFree{250, 250, 250}, kExplored{170, 225, 170}, kBar{20, 20, 20};
constexpr std::array<Rgb, 8> kRobot = {Rgb{220, 40, 40},  Rgb{40, 80, 220},  Rgb{230, 150, 20}, Rgb{150, 50, 190},
                                       Rgb{20, 160, 160}, Rgb{200, 60, 140}, Rgb{110, 110, 20}, Rgb{90, 60, 30}};

// 5 x 5 glyphs for the scale bar's label "1 m".
const std::array<const char*, 2> kGlyphs = {"0010001100001000010001110", "0000011010101011010110101"};

class Canvas {
 public:
  explicit Canvas(Image& img) : img_(img) {}
  void px(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    auto* p = &img_.rgb[static_cast<size_t>((y * img_.width + x) * 3)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void rect(int x0, int y0, int w, int h, Rgb c) {
    for (int y = y0; y < y0 + h; ++y) {
      for (int x = x0; x < x0 + w; ++x) px(x, y, c);
    }
  }
  void disc(double cx, double cy, double r, Rgb c, double inner = -1) {
    for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y) {
      for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (d <= r && d >= inner) px(x, y, c);
      }
    }
  }
  void line(double x0, double y0, double x1, double y1, double width, Rgb c) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int n = std::max(1, static_cast<int>(len * 2));
    for (int i = 0; i <= n; ++i) disc(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, width / 2, c);
  }

 private:
  Image& img_;
};

}  // namespace

Result<Image> render_episode(const std::vector<std::shared_ptr<const MapModel>>& maps, const config::Experiment& experiment,
                             const record::Episode& record, int cell_px) {
  int map_index = -1;
  for (size_t i = 0; i < maps.size(); ++i) {
    if (maps[i]->grid().source == record.map()) map_index = static_cast<int>(i);
  }
  if (map_index < 0) return Status::not_found("the record's map " + record.map() + " is not among the experiment's maps");
  // The record says how many robots ran (`mapless eval --robots` changes the experiment's count).
  const int n = record.start_cell_xy_size() / 2;
  if (record.start_cell_xy_size() % 2 != 0 || n < 1 || n > 16) {
    return Status::invalid_argument("the record has " + std::to_string(record.start_cell_xy_size()) +
                                    " start coordinates: expected 2 per robot, for 1 to 16 robots");
  }
  auto world_config = experiment.world();
  world_config.set_num_robots(n);
  World world(maps, world_config, experiment.reward());
  std::vector<Cell> starts;
  for (int r = 0; r < n; ++r) starts.push_back({record.start_cell_xy(2 * r), record.start_cell_xy(2 * r + 1)});
  if (auto s = world.reset(record.seed(), map_index, starts); !s.is_ok()) return s;
  std::vector<std::vector<Cell>> paths(static_cast<size_t>(n));
  for (int r = 0; r < n; ++r) paths[static_cast<size_t>(r)].push_back(starts[static_cast<size_t>(r)]);
  std::vector<Action> actions(static_cast<size_t>(n));
  for (int t = 0; t < record.step_size(); ++t) {
    const auto& step = record.step(t);
    if (step.robot_size() != n) return Status::invalid_argument("record step " + std::to_string(t) + " has the wrong robot count");
    for (int r = 0; r < n; ++r) actions[static_cast<size_t>(r)] = static_cast<Action>(step.robot(r).action());
    if (auto s = world.step(actions); !s.is_ok()) return s.with_context("replaying step " + std::to_string(t));
    for (int r = 0; r < n; ++r) {
      const Cell c = world.cell(r);
      if (c.x != step.robot(r).cell_x() || c.y != step.robot(r).cell_y()) {
        return Status::invalid_argument("replaying step " + std::to_string(t) + ": robot " + std::to_string(r) +
                                        " is not where the record says (another build or config?)");
      }
      paths[static_cast<size_t>(r)].push_back(c);
    }
  }

  return render_world(world, paths, cell_px);
}

Image render_world(const World& world, std::span<const std::vector<Cell>> paths, int cell_px) {
  const int n = world.num_robots();
  const GridMap& g = world.map().grid();
  const int margin = cell_px * 2;
  Image img;
  img.width = g.width * cell_px;
  img.height = g.height * cell_px + margin;
  img.rgb.assign(static_cast<size_t>(img.width * img.height * 3), 255);
  Canvas cv(img);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Rgb c = !g.is_free(x, y) ? kObstacle : world.is_explored({x, y}) ? kExplored : kFree;
      cv.rect(x * cell_px, (g.height - 1 - y) * cell_px, cell_px, cell_px, c);
    }
  }
  auto centre = [&](Cell c) {
    return std::pair<double, double>{(c.x + 0.5) * cell_px, (g.height - 1 - c.y + 0.5) * cell_px};
  };
  for (int r = 0; r < n; ++r) {
    const Rgb col = kRobot[static_cast<size_t>(r) % kRobot.size()];
    // Without a path, the robot's cell alone.
    const std::vector<Cell> here{world.cell(r)};
    const auto& p = static_cast<size_t>(r) < paths.size() && !paths[static_cast<size_t>(r)].empty() ? paths[static_cast<size_t>(r)] : here;
    for (size_t i = 1; i < p.size(); ++i) {
      const auto [x0, y0] = centre(p[i - 1]);
      const auto [x1, y1] = centre(p[i]);
      cv.line(x0, y0, x1, y1, std::max(2.0, cell_px / 6.0), col);
    }
    const auto [sx, sy] = centre(p.front());
    cv.disc(sx, sy, cell_px * 0.42, col, cell_px * 0.28);  // start: a ring
    const auto [ex, ey] = centre(p.back());
    cv.disc(ex, ey, cell_px * 0.36, col);  // end: a disc
  }
  // Scale bar: 1 m = 5 cells, with end ticks and the label "1 m".
  const int bar_len = static_cast<int>(std::lround(1.0 / kCellSizeM)) * cell_px;
  const int by = g.height * cell_px + margin / 2;
  const int bx = cell_px / 2;
  cv.rect(bx, by - 1, bar_len, 3, kBar);
  cv.rect(bx, by - cell_px / 3, 2, 2 * (cell_px / 3) + 1, kBar);
  cv.rect(bx + bar_len - 2, by - cell_px / 3, 2, 2 * (cell_px / 3) + 1, kBar);
  const int s = std::max(1, cell_px / 8);
  int gx = bx + bar_len + cell_px / 2;
  for (size_t k = 0; k < kGlyphs.size(); ++k) {
    for (int i = 0; i < 25; ++i) {
      if (kGlyphs[k][i] == '1') cv.rect(gx + (i % 5) * s, by - 2 * s - s / 2 + (i / 5) * s, s, s, kBar);
    }
    gx += 6 * s + (k == 0 ? 2 * s : 0);
  }
  return img;
}

Status write_png(const Image& image, const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
  }
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), 0, nullptr)) {
    return Status::io_error(path + ": cannot write PNG (" + png.message + ")");
  }
  return Status::ok();
}

}  // namespace mapless
