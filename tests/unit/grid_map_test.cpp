#include "mapless/simulator/grid_map.hpp"
#include "mapless/simulator/map_model.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "test_maps.hpp"

namespace mapless {
namespace {

using test::temp_dir;
using test::write_file;

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

TEST(AsciiMap, FirstLineIsTheTopRow) {
  auto m = parse_ascii_map("####\n#..#\n#.##\n####\n", "m");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->width, 4);
  EXPECT_EQ(m->height, 4);
  EXPECT_TRUE(m->is_free(1, 2));   // second line, column 2
  EXPECT_TRUE(m->is_free(2, 2));
  EXPECT_TRUE(m->is_free(1, 1));   // third line
  EXPECT_FALSE(m->is_free(2, 1));
  EXPECT_FALSE(m->is_free(-1, 1));  // outside counts as obstacle
  EXPECT_EQ(to_ascii(m.value()), "####\n#..#\n#.##\n####\n");
}

TEST(AsciiMap, AcceptsCrlfAndTrailingBlankLines) {
  auto m = parse_ascii_map("###\r\n#.#\r\n###\r\n\n\n", "m");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->height, 3);
}

TEST(AsciiMap, RaggedRowNamesTheLine) {
  auto m = parse_ascii_map("####\n#..#\n#.#\n####\n", "f.txt");
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "f.txt: line 3: ragged row of 3 cells (expected 4")) << m.status().message();
}

TEST(AsciiMap, UnknownCharacterNamesLineAndColumn) {
  auto m = parse_ascii_map("###\n#x#\n###\n", "f.txt");
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "line 2, column 2: unknown character 'x'")) << m.status().message();
  auto t = parse_ascii_map("###\n#\t#\n###\n", "f.txt");
  EXPECT_TRUE(contains(t.status().message(), "'\\x09'")) << t.status().message();
}

TEST(AsciiMap, EmptyAndNoFreeCellAreRefused) {
  EXPECT_TRUE(contains(parse_ascii_map("", "f").status().message(), "empty map"));
  EXPECT_TRUE(contains(parse_ascii_map("\n\n", "f").status().message(), "empty map"));
  EXPECT_TRUE(contains(parse_ascii_map("###\n###\n", "f").status().message(), "no free cell"));
}

TEST(AsciiMap, HugeMapIsRefused) {
  const std::string row(kMaxMapSideCells + 1, '.');
  auto m = parse_ascii_map(row + "\n", "f");
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "larger than 4096")) << m.status().message();
}

TEST(AsciiMap, MissingFileIsNamed) {
  auto m = load_ascii_map("/nonexistent/map.txt");
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "/nonexistent/map.txt"));
}

// Writes an 8-bit grey PNG.
void write_png(const std::string& path, int w, int h, const std::vector<std::uint8_t>& pixels) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(w);
  image.height = static_cast<png_uint_32>(h);
  image.format = PNG_FORMAT_GRAY;
  ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, pixels.data(), 0, nullptr));
}

// A 2 x 2 cell map at 0.1 m per pixel (4 x 4 pixels): top-left cell free, one pixel of the
// top-right cell occupied, bottom row free but for a grey (unknown) pixel in the bottom-right.
std::vector<std::uint8_t> two_by_two_pixels() {
  std::vector<std::uint8_t> px(16, 254);
  px[0 * 4 + 3] = 0;    // top-right cell: one occupied pixel
  px[3 * 4 + 3] = 200;  // bottom-right cell: p = 0.216, between free_thresh and occupied_thresh
  return px;
}

const char* kYaml = "image: m.png\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

TEST(RosMap, GroupsPixelsIntoCellsAndAnyBadPixelBlocks) {
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 4, 4, two_by_two_pixels());
  write_file(dir + "/m.yaml", kYaml);
  auto m = load_map(dir + "/m.yaml");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->width, 2);
  EXPECT_EQ(m->height, 2);
  EXPECT_TRUE(m->is_free(0, 1));   // top-left
  EXPECT_FALSE(m->is_free(1, 1));  // top-right: occupied pixel
  EXPECT_TRUE(m->is_free(0, 0));   // bottom-left
  EXPECT_FALSE(m->is_free(1, 0));  // bottom-right: unknown pixel
}

TEST(RosMap, ItsImageReadsAsTheFileHoldsIt) {
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 4, 4, two_by_two_pixels());
  write_file(dir + "/m.yaml", kYaml);
  auto img = load_ros_map_image(dir + "/m.yaml");
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->width, 4);
  EXPECT_EQ(img->height, 4);
  EXPECT_DOUBLE_EQ(img->resolution_m, 0.1);
  EXPECT_EQ(img->pixels, two_by_two_pixels());
  write_file(dir + "/bad.yaml", "image: m.png\nresolution: 0.1\norigin: [0, 0]\n");
  EXPECT_FALSE(load_ros_map_image(dir + "/bad.yaml").ok()) << "the same checks as the map's";
}

TEST(RosMap, NegateInvertsTheScale) {
  const auto dir = temp_dir();
  std::vector<std::uint8_t> px(4, 0);  // black, which is free when negated
  px[1] = 255;
  write_png(dir + "/m.png", 2, 2, px);
  write_file(dir + "/m.yaml", "image: m.png\nresolution: 0.2\norigin: [0, 0, 0]\nnegate: 1\n");
  auto m = load_map(dir + "/m.yaml");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_TRUE(m->is_free(0, 1));
  EXPECT_FALSE(m->is_free(1, 1));
}

TEST(RosMap, ReadsBinaryAndTextPgm) {
  const auto dir = temp_dir();
  std::string p5 = "P5\n# comment\n2 2\n255\n";
  p5 += std::string("\xfe\x00\xfe\xfe", 4);
  write_file(dir + "/a.pgm", p5);
  write_file(dir + "/a.yaml", "image: a.pgm\nresolution: 0.2\norigin: [0, 0, 0]\n");
  auto a = load_map(dir + "/a.yaml");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_TRUE(a->is_free(0, 1));
  EXPECT_FALSE(a->is_free(1, 1));
  write_file(dir + "/b.pgm", "P2\n2 1\n255\n0 254\n");
  write_file(dir + "/b.yaml", "image: b.pgm\nresolution: 0.2\norigin: [0, 0, 0]\n");
  auto b = load_map(dir + "/b.yaml");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_FALSE(b->is_free(0, 0));
  EXPECT_TRUE(b->is_free(1, 0));
}

TEST(RosMap, ErrorsNameFileAndField) {
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 4, 4, two_by_two_pixels());
  struct Case {
    std::string yaml, expect;
  };
  const std::vector<Case> cases = {
      {"image: m.png\nresolution: 5\norigin: [0, 0, 0]\n", "field 'resolution': 5.000000 m per pixel is outside [0.001000, 2.000000]"},
      {"image: m.png\norigin: [0, 0, 0]\n", "field 'resolution': missing"},
      {"resolution: 0.1\norigin: [0, 0, 0]\n", "field 'image': missing"},
      {"image: gone.png\nresolution: 0.1\norigin: [0, 0, 0]\n", "field 'image': image file"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0]\n", "field 'origin': expected [x, y, yaw]"},
      {"image: m.png\nresolution: zero\norigin: [0, 0, 0]\n", "wrong type"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "field 'negate'"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n", "field 'free_thresh'"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n", "field 'mode': 'fancy' is not a map_server mode"},
      {"image: [m.png\n", "bad YAML"},
      {"- just\n- a list\n", "expected a YAML mapping"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto path = dir + "/c" + std::to_string(i) + ".yaml";
    write_file(path, cases[i].yaml);
    auto m = load_map(path);
    ASSERT_FALSE(m.ok()) << cases[i].yaml;
    EXPECT_TRUE(contains(m.status().message(), path)) << m.status().message();
    EXPECT_TRUE(contains(m.status().message(), cases[i].expect)) << m.status().message();
  }
}

// A binary PGM of w x h pixels, 254 (free) unless `occupied(px, py)` (row py from the top).
template <class Occupied>
void write_pgm(const std::string& path, int w, int h, const Occupied& occupied) {
  std::string data = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int py = 0; py < h; ++py) {
    for (int px = 0; px < w; ++px) data.push_back(static_cast<char>(occupied(px, py) ? 0 : 254));
  }
  write_file(path, data);
}

// The free cells reached from the free cell (x, y) through free cells, 4- or 8-connected.
std::vector<std::uint8_t> reached(const GridMap& m, int x, int y, bool eight) {
  std::vector<std::uint8_t> seen(m.occupied.size(), 0);
  std::vector<std::pair<int, int>> todo = {{x, y}};
  seen[static_cast<size_t>(m.index(x, y))] = 1;
  while (!todo.empty()) {
    const auto [cx, cy] = todo.back();
    todo.pop_back();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || (!eight && dx != 0 && dy != 0)) continue;
        const int nx = cx + dx, ny = cy + dy;
        if (!m.is_free(nx, ny) || seen[static_cast<size_t>(m.index(nx, ny))]) continue;
        seen[static_cast<size_t>(m.index(nx, ny))] = 1;
        todo.push_back({nx, ny});
      }
    }
  }
  return seen;
}

// A free cell whose centre lies at least `margin_m` from x = wall_m, on the side `right`, and the
// column of cells it is in.
std::optional<std::pair<int, int>> free_cell_beside(const GridMap& m, double wall_m, double margin_m, bool right) {
  for (int y = 1; y + 1 < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const double c = (x + 0.5) * kCellSizeM;
      if (m.is_free(x, y) && (right ? c > wall_m + margin_m : c < wall_m - margin_m)) return std::make_pair(x, y);
    }
  }
  return std::nullopt;
}

const double kResolutionsM[] = {0.01, 0.025, 0.03, 0.05, 0.07, 0.2, 0.5};

TEST(RosMap, AWallOnePixelThickBlocksARobotAndABeamAtAnyResolution) {
  const auto dir = temp_dir();
  for (const double r : kResolutionsM) {
    // Given a room of 6 m x 4 m (walls of one pixel at its edge) cut in two by a straight wall of
    // one pixel at x = 3.013 m, off the cells' edges, and a square room of 4 m cut along its
    // diagonal by a staircase of pixels one pixel thick
    const int w = static_cast<int>(std::lround(6.0 / r)), h = static_cast<int>(std::lround(4.0 / r));
    const int wall = static_cast<int>(3.013 / r);
    write_pgm(dir + "/straight.pgm", w, h,
              [&](int px, int py) { return px == 0 || py == 0 || px == w - 1 || py == h - 1 || px == wall; });
    const int n = static_cast<int>(std::lround(4.0 / r));
    write_pgm(dir + "/diagonal.pgm", n, n, [&](int px, int py) {
      return px == 0 || py == 0 || px == n - 1 || py == n - 1 || px == py || px == py + 1;
    });
    const std::string res = "resolution: " + std::to_string(r) + "\norigin: [0, 0, 0]\n";
    write_file(dir + "/straight.yaml", "image: straight.pgm\n" + res);
    write_file(dir + "/diagonal.yaml", "image: diagonal.pgm\n" + res);
    // When they are read onto the 0.2 m grid
    auto straight = load_map(dir + "/straight.yaml");
    auto diagonal = load_map(dir + "/diagonal.yaml");
    ASSERT_TRUE(straight.ok()) << straight.status().message();
    ASSERT_TRUE(diagonal.ok()) << diagonal.status().message();
    // Then no free cell on one side reaches one on the other, even through a corner (where a beam
    // could slip between two blocked cells)
    const double wall_m = (wall + 0.5) * r;
    const auto left = free_cell_beside(*straight, wall_m, r + kCellSizeM, false);
    const auto right = free_cell_beside(*straight, wall_m, r + kCellSizeM, true);
    ASSERT_TRUE(left && right) << r << " m per pixel: the wall leaves a side with no free cell";
    EXPECT_FALSE(reached(*straight, left->first, left->second, true)[static_cast<size_t>(straight->index(right->first, right->second))])
        << r << " m per pixel: the straight wall has a gap";
    // Below the diagonal (x > y in metres) and above it.
    std::optional<std::pair<int, int>> below, above;
    for (int y = 0; y < diagonal->height; ++y) {
      for (int x = 0; x < diagonal->width; ++x) {
        if (!diagonal->is_free(x, y)) continue;
        const double cx = (x + 0.5) * kCellSizeM, cy_top = (diagonal->height - 1 - y + 0.5) * kCellSizeM;
        if (cx - cy_top > 2 * r + 0.3 && !below) below = std::make_pair(x, y);
        if (cy_top - cx > 2 * r + 0.3 && !above) above = std::make_pair(x, y);
      }
    }
    ASSERT_TRUE(below && above) << r << " m per pixel: the diagonal leaves a side with no free cell";
    EXPECT_FALSE(reached(*diagonal, below->first, below->second, true)[static_cast<size_t>(diagonal->index(above->first, above->second))])
        << r << " m per pixel: the diagonal wall has a gap";
  }
}

TEST(RosMap, AnIsolatedPixelDoesNotCloseADoorAtAnyResolution) {
  const auto dir = temp_dir();
  for (const double r : kResolutionsM) {
    // Given a room of 6 m x 4 m cut in two by a wall 0.1 m thick (at least a pixel) at x = 3.013 m,
    // with a door of 0.6 m (at least 3 pixels) in it, and a speck of one pixel in the door's middle
    const int w = static_cast<int>(std::lround(6.0 / r)), h = static_cast<int>(std::lround(4.0 / r));
    const int wall = static_cast<int>(3.013 / r), thick = std::max(1, static_cast<int>(std::lround(0.1 / r)));
    const int door = std::max(3, static_cast<int>(std::ceil(0.6 / r - 1e-9)));
    const int door_top = static_cast<int>(1.717 / r), speck = door_top + door / 2;
    const auto in_wall = [&](int px, int py) {
      return px >= wall && px < wall + thick && (py < door_top || py >= door_top + door || py == speck);
    };
    write_pgm(dir + "/door.pgm", w, h,
              [&](int px, int py) { return px == 0 || py == 0 || px == w - 1 || py == h - 1 || in_wall(px, py); });
    write_file(dir + "/door.yaml", "image: door.pgm\nresolution: " + std::to_string(r) + "\norigin: [0, 0, 0]\n");
    // When it is read onto the 0.2 m grid
    auto m = load_map(dir + "/door.yaml");
    ASSERT_TRUE(m.ok()) << m.status().message();
    // Then a robot (moving to the four neighbours) still goes through the door
    const double wall_m = wall * r, far_m = thick * r + r + kCellSizeM;
    const auto left = free_cell_beside(*m, wall_m, far_m, false);
    const auto right = free_cell_beside(*m, wall_m + thick * r, far_m, true);
    ASSERT_TRUE(left && right) << r << " m per pixel";
    EXPECT_TRUE(reached(*m, left->first, left->second, false)[static_cast<size_t>(m->index(right->first, right->second))])
        << r << " m per pixel: the speck closed a door of " << door * r << " m";
  }
}

TEST(RosMap, RawModeReadsOccupancyPercentAndUnknownAbove) {
  const auto dir = temp_dir();
  // 0 free, 100 occupied, 255 unknown, 10: a probability of 0.1, under free_thresh (0.196)
  write_file(dir + "/raw.pgm", std::string("P5\n4 1\n255\n") + std::string("\x00\x64\xff\x0a", 4));
  write_file(dir + "/raw.yaml", "image: raw.pgm\nresolution: 0.2\norigin: [0, 0, 0]\nmode: raw\n");
  auto m = load_map(dir + "/raw.yaml");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_TRUE(m->is_free(0, 0));
  EXPECT_FALSE(m->is_free(1, 0));
  EXPECT_FALSE(m->is_free(2, 0));
  EXPECT_TRUE(m->is_free(3, 0));
}

TEST(RosMap, UnknownSpaceIsAnObstacleUnlessTheReadingSaysFree) {
  // Given the 2 x 2 cell map whose bottom-right cell holds one unknown pixel, and a raw map
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 4, 4, two_by_two_pixels());
  write_file(dir + "/m.yaml", kYaml);
  write_file(dir + "/raw.pgm", std::string("P5\n3 1\n255\n") + std::string("\x00\x64\xff", 3));
  write_file(dir + "/raw.yaml", "image: raw.pgm\nresolution: 0.2\norigin: [0, 0, 0]\nmode: raw\n");
  // When they are read by default and with unknown space free
  MapReading unknown_free;
  unknown_free.unknown_is_free = true;
  auto by_default = load_map(dir + "/m.yaml");
  auto as_free = load_map(dir + "/m.yaml", unknown_free);
  auto raw = load_map(dir + "/raw.yaml", unknown_free);
  ASSERT_TRUE(by_default.ok() && as_free.ok() && raw.ok());
  // Then the unknown cell is an obstacle by default and free when asked, the occupied one stays
  // blocked, and the reading says what it did
  EXPECT_FALSE(by_default->is_free(1, 0));
  EXPECT_TRUE(by_default->cleaning.empty());
  EXPECT_TRUE(as_free->is_free(1, 0));
  EXPECT_FALSE(as_free->is_free(1, 1));
  ASSERT_EQ(as_free->cleaning.size(), 1u);
  EXPECT_TRUE(contains(as_free->cleaning[0], "read 1 unknown pixel(s) as free")) << as_free->cleaning[0];
  EXPECT_TRUE(raw->is_free(0, 0));
  EXPECT_FALSE(raw->is_free(1, 0));  // 100: occupied
  EXPECT_TRUE(raw->is_free(2, 0));   // 255: unknown, read as free
}

TEST(RosMap, SpecksBelowTheAreaAreRemovedAndEachChangeReported) {
  // Given a closed room of 4 m x 4 m at 0.05 m per pixel (walls of one pixel) with a speck of
  // 2 x 2 pixels (0.01 m^2) in its free space, off the cells' edges
  const auto dir = temp_dir();
  const int n = 80;
  write_pgm(dir + "/specks.pgm", n, n, [&](int px, int py) {
    return px == 0 || py == 0 || px == n - 1 || py == n - 1 || ((px == 41 || px == 42) && (py == 41 || py == 42));
  });
  write_file(dir + "/specks.yaml", "image: specks.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  // When it is read as it is, and with specks below 0.02 m^2 removed
  MapReading clean;
  clean.remove_specks_below_m2 = 0.02;
  auto dirty = load_map(dir + "/specks.yaml");
  auto cleaned = load_map(dir + "/specks.yaml", clean);
  ASSERT_TRUE(dirty.ok() && cleaned.ok());
  // Then the speck blocks its cell (10, 9) as it is, and not once removed; the walls, one group of
  // more pixels, stay; and the change is reported with the cell it freed
  const int speck_cell = dirty->index(10, 9);
  EXPECT_FALSE(dirty->is_free(10, 9));
  EXPECT_TRUE(cleaned->is_free(10, 9));
  for (int i = 0; i < dirty->num_cells(); ++i) {
    if (i == speck_cell) continue;
    EXPECT_EQ(dirty->occupied[static_cast<size_t>(i)], cleaned->occupied[static_cast<size_t>(i)]) << i;
  }
  ASSERT_EQ(cleaned->cleaning.size(), 1u);
  EXPECT_TRUE(contains(cleaned->cleaning[0], "removed 1 speck(s) below 0.02 m^2 (4 pixel(s)): 1 cell(s) turned free, "
                                             "the first at cell (10, 9)"))
      << cleaned->cleaning[0];
  EXPECT_EQ(cleaned->cleaned_cells, std::vector<int>{speck_cell});
  // A speck as large as the threshold stays.
  clean.remove_specks_below_m2 = 0.01;
  auto kept = load_map(dir + "/specks.yaml", clean);
  ASSERT_TRUE(kept.ok());
  EXPECT_FALSE(kept->is_free(10, 9));
}

TEST(RosMap, AGapInAWallIsClosedUpToTheWidthAndADoorStaysOpen) {
  const auto dir = temp_dir();
  for (const double r : {0.025, 0.03, 0.05}) {
    // Given a building of 6 m x 4 m inside an image with 0.8 m of free space around it (walls of
    // one pixel), a hole of 0.5 m in its left wall, and an inner wall with a door of 1.2 m
    const int w = static_cast<int>(std::lround(7.6 / r)), h = static_cast<int>(std::lround(5.6 / r));
    const int left = static_cast<int>(0.813 / r), right = static_cast<int>(6.813 / r);
    const int top = static_cast<int>(0.813 / r), bottom = static_cast<int>(4.813 / r);
    const int inner = static_cast<int>(3.813 / r);
    const int hole = static_cast<int>(2.317 / r), hole_px = static_cast<int>(std::lround(0.5 / r));
    const int door = static_cast<int>(2.817 / r), door_px = static_cast<int>(std::lround(1.2 / r));
    write_pgm(dir + "/leak.pgm", w, h, [&](int px, int py) {
      const bool inside_y = py >= top && py <= bottom, inside_x = px >= left && px <= right;
      if ((py == top || py == bottom) && inside_x) return true;
      if (px == right && inside_y) return true;
      if (px == left && inside_y) return py < hole || py >= hole + hole_px;
      if (px == inner && inside_y) return py < door || py >= door + door_px;
      return false;
    });
    write_file(dir + "/leak.yaml", "image: leak.pgm\nresolution: " + std::to_string(r) + "\norigin: [0, 0, 0]\n");
    // When it is read as it is, and with gaps up to 0.6 m closed
    MapReading clean;
    clean.close_gaps_up_to_m = 0.6;
    auto leaky = load_map(dir + "/leak.yaml");
    auto closed = load_map(dir + "/leak.yaml", clean);
    ASSERT_TRUE(leaky.ok() && closed.ok()) << r;
    // Then as it is the building is open to the outside (warned); closed, it is not, the door of
    // 1.2 m still joins its two rooms, and the closing is reported
    const MapSummary before = summarize_map(*leaky), after = summarize_map(*closed);
    EXPECT_GT(before.reachable_on_edge, 0) << r << " m per pixel: the hole did not open the building";
    EXPECT_FALSE(map_warnings(*leaky, before).empty()) << r;
    EXPECT_EQ(after.reachable_on_edge, 0) << r << " m per pixel: the hole was not closed";
    const Cell west = map_frame_to_cell(*closed, 2.3, 2.8), east = map_frame_to_cell(*closed, 5.3, 2.8);
    ASSERT_TRUE(closed->is_free(west.x, west.y) && closed->is_free(east.x, east.y)) << r;
    EXPECT_TRUE(reached(*closed, west.x, west.y, false)[static_cast<size_t>(closed->index(east.x, east.y))])
        << r << " m per pixel: the closing shut the door of 1.2 m";
    ASSERT_EQ(closed->cleaning.size(), 1u) << r;
    EXPECT_TRUE(contains(closed->cleaning[0], "closed gaps up to 0.6 m")) << closed->cleaning[0];
    EXPECT_FALSE(closed->cleaned_cells.empty()) << r;
    for (const int c : closed->cleaned_cells) EXPECT_FALSE(closed->is_free(c % closed->width, c / closed->width));
  }
}

TEST(RosMap, TheGridKnowsWhereItLiesInTheMapFrame) {
  // Given an image of 5 x 3 pixels of 0.1 m (a grid of 3 x 2 cells, whose bottom row reaches 0.1 m
  // below the image) with its bottom-left corner at (1, 2) in the map frame, unturned and turned
  // a quarter turn
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 5, 3, std::vector<std::uint8_t>(15, 254));
  write_file(dir + "/flat.yaml", "image: m.png\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\n");
  write_file(dir + "/turned.yaml", "image: m.png\nresolution: 0.1\norigin: [1.0, 2.0, 1.5707963267948966]\n");
  auto flat = load_map(dir + "/flat.yaml");
  auto turned = load_map(dir + "/turned.yaml");
  ASSERT_TRUE(flat.ok() && turned.ok());
  // Then the grid's corner lies 0.1 m below the image's (turned with it), a cell's centre is where
  // the origin and yaw put it, and each cell's centre maps back to that cell
  EXPECT_NEAR(flat->origin_x_m, 1.0, 1e-9);
  EXPECT_NEAR(flat->origin_y_m, 1.9, 1e-9);
  EXPECT_NEAR(turned->origin_x_m, 1.1, 1e-9);
  EXPECT_NEAR(turned->origin_y_m, 2.0, 1e-9);
  const MapFramePoint a = cell_centre_in_map_frame(*flat, {2, 1}), b = cell_centre_in_map_frame(*turned, {2, 1});
  EXPECT_NEAR(a.x_m, 1.5, 1e-9);
  EXPECT_NEAR(a.y_m, 2.2, 1e-9);
  EXPECT_NEAR(b.x_m, 1.1 - 0.3, 1e-9);
  EXPECT_NEAR(b.y_m, 2.0 + 0.5, 1e-9);
  for (const GridMap* m : {&*flat, &*turned}) {
    for (int y = 0; y < m->height; ++y) {
      for (int x = 0; x < m->width; ++x) {
        const MapFramePoint p = cell_centre_in_map_frame(*m, {x, y});
        EXPECT_EQ(map_frame_to_cell(*m, p.x_m, p.y_m), (Cell{x, y}));
      }
    }
  }
  // An ASCII grid lies at the map frame's origin.
  auto ascii = parse_ascii_map("..\n..\n", "inline");
  ASSERT_TRUE(ascii.ok());
  EXPECT_EQ(map_frame_to_cell(*ascii, 0.3, 0.1), (Cell{1, 0}));
}

TEST(RosMap, AReadingOutsideItsRangeIsRefusedByName) {
  const auto dir = temp_dir();
  write_png(dir + "/m.png", 4, 4, two_by_two_pixels());
  write_file(dir + "/m.yaml", kYaml);
  MapReading bad;
  bad.close_gaps_up_to_m = 3.0;
  auto m = load_map(dir + "/m.yaml", bad);
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "close_gaps_up_to_m 3 is outside [0, 2] m")) << m.status().message();
  bad = {};
  bad.remove_specks_below_m2 = -1;
  m = load_map(dir + "/m.yaml", bad);
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "remove_specks_below_m2 -1 is outside [0, 10] m^2")) << m.status().message();
}

TEST(MapSummary, CountsTheReachableAreaItsPocketsAndWhereItRunsToTheEdge) {
  // Given a closed room with a walled-off pocket, the same room with a hole in its outer wall, and a
  // map with hardly a wall
  auto closed = parse_ascii_map("######\n#..#.#\n#..###\n######\n", "closed");
  auto open = parse_ascii_map("######\n#..#.#\n#.....\n######\n", "open");
  auto field = parse_ascii_map("....\n....\n....\n...#\n", "field");
  ASSERT_TRUE(closed.ok() && open.ok() && field.ok());
  // When they are summarised
  const MapSummary c = summarize_map(*closed), o = summarize_map(*open), f = summarize_map(*field);
  // Then the closed room has 4 reachable cells of 5 free in 2 parts and no warning
  EXPECT_EQ(c.free_cells, 5);
  EXPECT_EQ(c.reachable_cells, 4);
  EXPECT_EQ(c.components, 2);
  EXPECT_EQ(c.reachable_on_edge, 0);
  EXPECT_TRUE(map_warnings(*closed, c).empty());
  // the open one runs to its edge, and says so
  EXPECT_EQ(o.reachable_on_edge, 1);
  const auto ow = map_warnings(*open, o);
  ASSERT_EQ(ow.size(), 1u);
  EXPECT_TRUE(contains(ow[0], "open: the reachable area runs to the map's edge (1 cells on it)")) << ow[0];
  // and the field is nearly all reachable (15 of 16 cells) as well: a warning for a map read from
  // an image, whose outside may be free space, not for a hall drawn cell by cell
  EXPECT_EQ(map_warnings(*field, f).size(), 1u);
  GridMap image = field.value();
  image.from_image = true;
  const auto fw = map_warnings(image, f);
  ASSERT_EQ(fw.size(), 2u);
  EXPECT_TRUE(contains(fw[1], "fills 93 % of the map")) << fw[1];
}

TEST(RosMap, CorruptOrTruncatedImagesAreRefused) {
  const auto dir = temp_dir();
  write_file(dir + "/bad.png", "this is not a png");
  write_file(dir + "/bad.yaml", "image: bad.png\nresolution: 0.2\norigin: [0, 0, 0]\n");
  auto m = load_map(dir + "/bad.yaml");
  ASSERT_FALSE(m.ok());
  EXPECT_TRUE(contains(m.status().message(), "bad.png")) << m.status().message();
  write_file(dir + "/t.pgm", std::string("P5\n4 4\n255\n\xfe\xfe", 14));
  write_file(dir + "/t.yaml", "image: t.pgm\nresolution: 0.2\norigin: [0, 0, 0]\n");
  auto t = load_map(dir + "/t.yaml");
  ASSERT_FALSE(t.ok());
  EXPECT_TRUE(contains(t.status().message(), "truncated")) << t.status().message();
}

TEST(ShippedMaps, EveryMapLoadsWithTheDocumentedSize) {
  struct Expect {
    const char* file;
    int w, h;
  };
  for (const Expect& e : {Expect{"simple_maze.txt", 8, 9}, Expect{"simple_room.txt", 20, 13},
                          Expect{"reference.txt", 40, 25}, Expect{"test1.txt", 40, 25}, Expect{"test2.txt", 40, 25}}) {
    auto m = load_map(test::source_path(std::string("simulator/maps/seed/") + e.file));
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(m->width, e.w) << e.file;
    EXPECT_EQ(m->height, e.h) << e.file;
  }
  int dungeon = 0;
  for (const char* set : {"train", "test"}) {
    for (const auto& f : std::filesystem::directory_iterator(test::source_path(std::string("simulator/maps/dungeon/") + set))) {
      if (f.path().extension() != ".yaml") continue;
      auto m = load_map(f.path().string());
      ASSERT_TRUE(m.ok()) << m.status().message();
      EXPECT_EQ(m->width, 40) << f.path();
      EXPECT_EQ(m->height, 30) << f.path();
      ++dungeon;
    }
  }
  EXPECT_EQ(dungeon, 96);
  // Nav2's warehouse, 1006 x 1674 pixels of 0.03 m (30.18 m x 50.22 m): 151 x 252 cells.
  auto warehouse = load_map(test::source_path("simulator/maps/nav2/warehouse.yaml"));
  ASSERT_TRUE(warehouse.ok()) << warehouse.status().message();
  EXPECT_EQ(warehouse->width, 151);
  EXPECT_EQ(warehouse->height, 252);
  // The large office of the robot-count experiment: 100 x 60, one connected free space (every
  // free cell reachable from every other, or a team could be split by a wall).
  auto office = load_map(test::source_path("simulator/maps/large/office_100x60.txt"));
  ASSERT_TRUE(office.ok()) << office.status().message();
  EXPECT_EQ(office->width, 100);
  EXPECT_EQ(office->height, 60);
  std::vector<char> seen(static_cast<size_t>(office->width * office->height), 0);
  int free_cells = 0, start = -1;
  for (int y = 0; y < office->height; ++y) {
    for (int x = 0; x < office->width; ++x) {
      if (office->is_free(x, y)) {
        ++free_cells;
        if (start < 0) start = y * office->width + x;
      }
    }
  }
  std::vector<int> stack{start};
  seen[static_cast<size_t>(start)] = 1;
  int reached = 0;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    ++reached;
    const int x = c % office->width, y = c / office->width;
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = x + dx, ny = y + dy;
      if (!office->is_free(nx, ny)) continue;
      const auto i = static_cast<size_t>(office->index(nx, ny));
      if (!seen[i]) {
        seen[i] = 1;
        stack.push_back(static_cast<int>(i));
      }
    }
  }
  EXPECT_EQ(reached, free_cells);
}

}  // namespace
}  // namespace mapless

namespace mapless {
namespace {

TEST(GridMapSymmetry, MirrorsAndTurnsKeepCellsAndFormEightCopies) {
  auto m = parse_ascii_map("#####\n#..##\n#.###\n#####\n", "m");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(to_ascii(transformed(m.value(), 0)), to_ascii(m.value()));
  EXPECT_EQ(to_ascii(transformed(m.value(), 1)), "#####\n##..#\n###.#\n#####\n");  // mirror x
  EXPECT_EQ(to_ascii(transformed(m.value(), 2)), "#####\n#.###\n#..##\n#####\n");  // mirror y
  const GridMap t = transformed(m.value(), 4);                                      // swap x and y
  EXPECT_EQ(t.width, 4);
  EXPECT_EQ(t.height, 5);
  for (int y = 0; y < m->height; ++y) {
    for (int x = 0; x < m->width; ++x) EXPECT_EQ(t.is_free(y, x), m->is_free(x, y));
  }
  auto models = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0, config::MAP_SYMMETRY_ALL);
  ASSERT_TRUE(models.ok());
  EXPECT_EQ(models->size(), 8u);
  for (const auto& mm : models.value()) EXPECT_EQ(mm->num_reachable(), models.value()[0]->num_reachable());
  auto flips = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0, config::MAP_SYMMETRY_FLIPS);
  EXPECT_EQ(flips->size(), 4u);
  // A map symmetric under a mirror is kept once per distinct copy.
  auto sym = parse_ascii_map("#####\n#...#\n#####\n", "s");
  const auto dir = test::temp_dir();
  test::write_file(dir + "/s.txt", "#####\n#...#\n#####\n");
  auto sym_models = load_map_models({dir + "/s.txt"}, 3.5, 2.0, config::MAP_SYMMETRY_ALL);
  EXPECT_EQ(sym_models->size(), 2u);  // itself and its transpose
}

TEST(MapModel, AMapListedAgainIsDrawnAgainAndBuiltOnce) {
  const auto dir = test::temp_dir();
  test::write_file(dir + "/a.txt", "#####\n#...#\n#####\n");
  test::write_file(dir + "/b.txt", "######\n#....#\n######\n");
  // Given a.txt listed twice around b.txt, with its transpose (symmetry): a's two models come twice.
  auto models = load_map_models({dir + "/a.txt", dir + "/b.txt", dir + "/a.txt"}, 3.5, 2.0, config::MAP_SYMMETRY_ALL);
  ASSERT_TRUE(models.ok()) << models.status().message();
  ASSERT_EQ(models->size(), 6u);
  const auto& m = models.value();
  EXPECT_EQ(m[4], m[0]);  // the same objects: one cache for both entries
  EXPECT_EQ(m[5], m[1]);
  EXPECT_NE(m[2], m[0]);
  EXPECT_EQ(m[0]->num_reachable(), 3);
  EXPECT_EQ(m[2]->num_reachable(), 4);
}

}  // namespace
}  // namespace mapless
