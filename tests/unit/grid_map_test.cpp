#include "mapless/simulator/grid_map.hpp"
#include "mapless/simulator/map_model.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>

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
      {"image: m.png\nresolution: 0.03\norigin: [0, 0, 0]\n", "field 'resolution': 0.030000 m does not divide"},
      {"image: m.png\norigin: [0, 0, 0]\n", "field 'resolution': missing"},
      {"resolution: 0.1\norigin: [0, 0, 0]\n", "field 'image': missing"},
      {"image: gone.png\nresolution: 0.1\norigin: [0, 0, 0]\n", "field 'image': image file"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0]\n", "field 'origin': expected [x, y, yaw]"},
      {"image: m.png\nresolution: zero\norigin: [0, 0, 0]\n", "wrong type"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "field 'negate'"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n", "field 'free_thresh'"},
      {"image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\nmode: raw\n", "field 'mode'"},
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
