#include "mapless/common/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "test_maps.hpp"

namespace mapless {
namespace {

using test::temp_dir;
using test::write_file;

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(Config, DefaultsLiveInTheSchema) {
  config::Experiment e;
  EXPECT_EQ(e.world().num_robots(), 1);
  EXPECT_DOUBLE_EQ(e.world().laser_range_m(), 3.5);
  EXPECT_DOUBLE_EQ(e.world().exploration_radius_m(), 2.0);
  EXPECT_EQ(e.exploration().trajectory_points(), 50);
  EXPECT_EQ(e.exploration().trajectory_method(), config::DROP_RANDOM);
  EXPECT_EQ(others_points(e.exploration()), 50);
  EXPECT_DOUBLE_EQ(e.reward().exploration().collision(), -100.0);
}

TEST(Config, UnknownFieldIsRefusedWithLine) {
  auto r = parse_experiment("name: \"x\"\nworld { lazer_range_m: 3 }\n", "exp.pbtxt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "exp.pbtxt")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "line 2")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "lazer_range_m")) << r.status().message();
}

TEST(Config, WrongTypeIsRefused) {
  auto r = parse_experiment("world { num_robots: \"two\" }\n", "exp.pbtxt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "line 1")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "num_robots")) << r.status().message();
  EXPECT_FALSE(parse_experiment("exploration { trajectory_method: SIDEWAYS }", "e").ok());
}

TEST(Config, OutOfRangeNamesFileFieldValueAndRange) {
  auto e = test::default_experiment();
  e.mutable_world()->set_laser_range_m(-1);
  e.mutable_exploration()->mutable_zones()->set_k_l(46);
  const auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "exp.pbtxt")) << s.message();
  EXPECT_TRUE(contains(s.message(), "world.laser_range_m = -1 is out of range (0, 20]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "exploration.zones.k_l = 46 is out of range [1, 45]")) << s.message();
}

TEST(Config, AMapReadingOutOfRangeNamesItsField) {
  auto e = test::default_experiment();
  e.mutable_world()->mutable_map_reading()->set_close_gaps_up_to_m(2.5);
  e.mutable_world()->mutable_map_reading()->set_remove_specks_below_m2(-0.1);
  const auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "world.map_reading.close_gaps_up_to_m = 2.5 is out of range [0, 2]"))
      << s.message();
  EXPECT_TRUE(contains(s.message(), "world.map_reading.remove_specks_below_m2 = -0.1 is out of range [0, 10]"))
      << s.message();
}

TEST(Config, ContradictorySettingsAreRefused) {
  auto e = test::default_experiment();
  e.mutable_world()->set_exploration_radius_m(4.0);         // beyond the 3.5 m laser
  e.mutable_exploration()->mutable_zones()->set_d1_m(0.5);  // above d2
  const auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "world.exploration_radius_m = 4 is out of range [0, 3.5]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "exploration.zones.d1_m = 0.5")) << s.message();
}

TEST(Config, RangeSectorsMustSplitTheScanWithinTheLaserRange) {
  auto e = test::default_experiment();
  e.mutable_exploration()->set_range_sectors(24);
  e.mutable_exploration()->set_sector_range_m(3.5);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  e.mutable_exploration()->set_range_sectors(16);  // 22.5 beams each
  e.mutable_exploration()->set_sector_range_m(5.0);
  auto s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.range_sectors = 16: must be 0 (none) or a divisor of 360"))
      << s.message();
  EXPECT_TRUE(contains(s.message(), "exploration.sector_range_m = 5 is out of range (0, 3.5]")) << s.message();
  e.mutable_ppo()->mutable_network()->set_gru_hidden(257);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "ppo.network.gru_hidden = 257 is out of range [0, 256]")) << s.message();
  e.mutable_ppo()->mutable_network()->set_gru_hidden(64);
  e.mutable_ppo()->mutable_network()->set_point_features(65);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "ppo.network.point_features = 65 is out of range [0, 64]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "ppo.network: point_features and gru_hidden cannot be used together"))
      << s.message();
  e.mutable_ppo()->mutable_network()->set_point_features(0);
  e.mutable_exploration()->set_teammate_positions(9);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.teammate_positions = 9 is out of range [0, 7]")) << s.message();
  e.mutable_exploration()->set_teammate_positions(2);
  e.mutable_train()->set_policy_lag(2);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "train.policy_lag = 2 is out of range [0, 1]")) << s.message();
  e.mutable_train()->set_policy_lag(1);
  e.mutable_exploration()->set_range_sectors(2);
  e.mutable_exploration()->set_sector_range_m(1.0);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.range_sectors = 2")) << s.message();
}

TEST(Config, MoveCellsMustBeFromOneToEight) {
  auto e = test::default_experiment();
  EXPECT_EQ(e.exploration().move_cells(), 1);  // the dissertation's one cell per decision
  e.mutable_exploration()->set_move_cells(8);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  for (const int bad : {0, 9, -1}) {
    e.mutable_exploration()->set_move_cells(bad);
    const auto s = validate_experiment(e, "exp.pbtxt");
    EXPECT_TRUE(contains(s.message(), "exploration.move_cells = " + std::to_string(bad) + " is out of range [1, 8]"))
        << s.message();
  }
}

TEST(Config, ATeacherWeightNeedsATeacherAndARange) {
  auto e = test::default_experiment();
  EXPECT_EQ(e.ppo().teacher(), config::TEACHER_NONE);  // PPO alone by default
  EXPECT_EQ(e.ppo().teacher_coef(), 0.0);
  e.mutable_ppo()->set_teacher_coef(1.0);
  auto s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "ppo.teacher_coef = 1.000000 needs a ppo.teacher")) << s.message();
  e.mutable_ppo()->set_teacher(config::TEACHER_FRONTIER);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  e.mutable_ppo()->set_teacher_coef(101);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "ppo.teacher_coef = 101 is out of range [0, 100]")) << s.message();
  // The DDS processes have no map to run a teacher on.
  e.mutable_ppo()->set_teacher_coef(1.0);
  s = check_trains_over_dds(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exp.pbtxt: ppo.teacher = TEACHER_FRONTIER: a teacher trains in one process only"))
      << s.message();
  // Evaluating its policy over DDS needs no teacher.
  EXPECT_TRUE(check_runs_over_dds(e, "exp.pbtxt").is_ok());
}

TEST(Config, TheMemoryOfWhatWasSeenIsCheckedByFieldAndRunsOverDds) {
  auto e = test::default_experiment();
  e.mutable_exploration()->mutable_seen()->set_viewpoints(1100);
  auto s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.seen.viewpoints = 1100 is out of range [0, 1024]")) << s.message();
  e.mutable_exploration()->mutable_seen()->set_viewpoints(32);
  e.mutable_exploration()->mutable_seen()->set_sectors(7);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.seen.sectors = 7: must be a divisor of 360")) << s.message();
  e.mutable_exploration()->mutable_seen()->set_sectors(24);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  // The state reads at most the memory's openings and viewpoints, and only with a memory.
  e.mutable_exploration()->mutable_seen()->set_state_openings(33);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.seen.state_openings = 33 is out of range [0, 32]")) << s.message();
  e.mutable_exploration()->mutable_seen()->set_state_openings(8);
  e.mutable_exploration()->mutable_seen()->set_state_viewpoints(40);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "exploration.seen.state_viewpoints = 40 is out of range [0, 32]")) << s.message();
  e.mutable_exploration()->mutable_seen()->set_state_viewpoints(16);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  e.mutable_exploration()->mutable_seen()->set_viewpoints(0);
  e.mutable_exploration()->mutable_seen()->set_broadcast_viewpoints(0);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "read a memory: set exploration.seen.viewpoints > 0")) << s.message();
  e.mutable_exploration()->mutable_seen()->set_viewpoints(32);
  // The DDS samples carry it (an agent checks that a message fits: SeenWire tests).
  EXPECT_TRUE(check_runs_over_dds(e, "exp.pbtxt").is_ok());
  // The opening action walks to the memory's openings, and its choice goes with it.
  e.mutable_exploration()->mutable_seen()->set_opening_choice("choice.pbtxt");
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(),
                       "exploration.seen.opening_choice = \"choice.pbtxt\" chooses for the opening action: set "
                       "exploration.seen.opening_action = true"))
      << s.message();
  e.mutable_exploration()->mutable_seen()->set_opening_action(true);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  // Its policy runs over DDS; it trains in one process only.
  EXPECT_TRUE(check_runs_over_dds(e, "exp.pbtxt").is_ok());
  s = check_trains_over_dds(e, "exp.pbtxt");
  EXPECT_TRUE(contains(
      s.message(), "exp.pbtxt: exploration.seen.opening_action: training over DDS does not take the opening action"))
      << s.message();
  e.mutable_exploration()->mutable_seen()->set_viewpoints(0);
  e.mutable_exploration()->mutable_seen()->set_state_openings(0);
  e.mutable_exploration()->mutable_seen()->set_state_viewpoints(0);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(),
                       "exploration.seen.opening_action = true walks to the memory's openings: set "
                       "exploration.seen.viewpoints > 0"))
      << s.message();
}

TEST(Config, NoMapIsRefused) {
  config::Experiment e;
  const auto s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "map: at least one map")) << s.message();
}

TEST(Config, LoadResolvesMapsRelativeToTheFileAndExpandsFolders) {
  const auto dir = temp_dir();
  std::filesystem::create_directories(dir + "/maps/set");
  write_file(dir + "/maps/a.txt", "###\n#.#\n###\n");
  write_file(dir + "/maps/set/2.txt", "###\n#.#\n###\n");
  write_file(dir + "/maps/set/1.txt", "###\n#.#\n###\n");
  write_file(dir + "/maps/set/notes.md", "not a map");
  write_file(dir + "/exp.pbtxt", "map: \"maps/a.txt\"\nmap: \"maps/set\"\n");
  auto f = load_experiment(dir + "/exp.pbtxt");
  ASSERT_TRUE(f.ok()) << f.status().message();
  ASSERT_EQ(f->map_files.size(), 3u);
  EXPECT_EQ(f->map_files[0], std::filesystem::path(dir + "/maps/a.txt").lexically_normal().string());
  EXPECT_EQ(f->map_files[1], std::filesystem::path(dir + "/maps/set/1.txt").lexically_normal().string());
  EXPECT_EQ(f->map_files[2], std::filesystem::path(dir + "/maps/set/2.txt").lexically_normal().string());
}

TEST(Config, MissingMapAndMissingFileAreNamed) {
  const auto dir = temp_dir();
  write_file(dir + "/exp.pbtxt", "map: \"nowhere.txt\"\n");
  auto f = load_experiment(dir + "/exp.pbtxt");
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(contains(f.status().message(), "nowhere.txt")) << f.status().message();
  auto g = load_experiment(dir + "/absent.pbtxt");
  ASSERT_FALSE(g.ok());
  EXPECT_TRUE(contains(g.status().message(), "absent.pbtxt"));
}

TEST(Config, AProcessWithoutMapsDoesNotNeedTheMapFiles) {
  // Given an experiment whose map is not on this machine (a robot's board)
  const auto dir = temp_dir();
  write_file(dir + "/exp.pbtxt", "map: \"nowhere.txt\"\nworld { num_robots: 2 }\n");
  // when it is loaded without maps, then it loads, with no map files, and is still validated
  auto f = load_experiment(dir + "/exp.pbtxt", MapFiles::kIgnore);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_TRUE(f->map_files.empty());
  EXPECT_EQ(f->config.world().num_robots(), 2);
  write_file(dir + "/bad.pbtxt", "map: \"nowhere.txt\"\nworld { num_robots: 0 }\n");
  EXPECT_FALSE(load_experiment(dir + "/bad.pbtxt", MapFiles::kIgnore).ok());
}

TEST(Config, GeneratedFamilyNamesBuildingsBySeedWithinItsRanges) {
  config::GeneratedMaps family;
  family.set_count(40);
  family.set_first_seed(500);
  family.add_kind(config::BUILDING_ROOMS);
  family.add_kind(config::BUILDING_HALL);
  family.set_min_width(30);
  family.set_max_width(33);
  family.set_min_height(20);
  family.set_max_height(21);
  const auto names = generated_map_names(family);
  ASSERT_EQ(names.size(), 40u);
  EXPECT_EQ(names, generated_map_names(family));
  int rooms = 0, halls = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    ASSERT_TRUE(is_generated_map_name(names[i])) << names[i];
    int w = 0, h = 0;
    unsigned long long seed = 0;
    char kind[16] = {};
    ASSERT_EQ(std::sscanf(names[i].c_str(), "generated:%15[a-z]_%dx%d_%llu", kind, &w, &h, &seed), 4) << names[i];
    EXPECT_EQ(seed, 500 + i);
    EXPECT_GE(w, 30);
    EXPECT_LE(w, 33);
    EXPECT_GE(h, 20);
    EXPECT_LE(h, 21);
    rooms += std::string(kind) == "rooms";
    halls += std::string(kind) == "hall";
  }
  EXPECT_EQ(rooms + halls, 40);
  EXPECT_GT(rooms, 5);
  EXPECT_GT(halls, 5);
  // Building i does not depend on how many the family holds.
  family.set_count(3);
  const auto first = generated_map_names(family);
  EXPECT_EQ(first, std::vector<std::string>(names.begin(), names.begin() + 3));
}

TEST(Config, GeneratedFamilyIsAddedAfterTheMapFilesAndChecked) {
  const std::string dir = temp_dir();
  write_file(dir + "/room.txt", "#####\n#...#\n#####\n");
  write_file(dir + "/gen.pbtxt",
             "map: \"room.txt\"\nmap: \"generated:hall_40x30_9\"\n"
             "generated_maps { count: 2 first_seed: 70 kind: BUILDING_CORRIDORS }\n");
  auto f = load_experiment(dir + "/gen.pbtxt");
  ASSERT_TRUE(f.ok()) << f.status().message();
  ASSERT_EQ(f->map_files.size(), 4u);
  EXPECT_NE(f->map_files[0].find("room.txt"), std::string::npos);
  EXPECT_EQ(f->map_files[1], "generated:hall_40x30_9");
  EXPECT_EQ(f->map_files[2].rfind("generated:corridors_", 0), 0u) << f->map_files[2];
  EXPECT_NE(f->map_files[3].find("_71"), std::string::npos) << f->map_files[3];
  // A family alone is enough.
  write_file(dir + "/only.pbtxt", "generated_maps { }\n");
  auto only = load_experiment(dir + "/only.pbtxt");
  ASSERT_TRUE(only.ok()) << only.status().message();
  EXPECT_EQ(only->map_files.size(), 16u);

  auto e = test::default_experiment();
  auto* g = e.add_generated_maps();
  g->set_count(0);
  g->set_min_width(50);
  g->set_max_width(40);
  g->set_min_height(10);
  g->add_kind(config::BUILDING_KIND_UNSPECIFIED);
  const auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "generated_maps[0].count = 0 is out of range [1, 4096]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "generated_maps[0].max_width = 40 is out of range [50, 4096]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "generated_maps[0].min_height = 10 is out of range [15, 4096]")) << s.message();
  EXPECT_TRUE(contains(s.message(), "generated_maps[0].kind[0]: BUILDING_KIND_UNSPECIFIED is not a kind"))
      << s.message();
}

TEST(Config, ASharedPolicyTakesRobotZerosEntryForEveryRobot) {
  auto e = test::default_experiment();
  e.mutable_world()->set_num_robots(3);
  e.mutable_team()->set_share_policy(true);
  auto* r0 = e.add_robot();
  r0->set_policy("team.ckpt");
  r0->set_listen(false);
  ASSERT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(robot_config(e, r).policy(), "team.ckpt") << r;
    EXPECT_FALSE(robot_config(e, r).listen()) << r;
  }
  e.add_robot()->set_policy("other.ckpt");
  const auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "robot: 2 entries with team.share_policy")) << s.message();
  e.mutable_team()->set_share_policy(false);
  EXPECT_EQ(robot_config(e, 1).policy(), "other.ckpt");
}

TEST(Config, TeamSizesOtherThanTheWorldsNeedASharedPolicy) {
  auto e = test::default_experiment();
  e.mutable_world()->set_num_robots(2);
  e.mutable_team()->set_max_robots(4);
  auto s = validate_experiment(e, "exp.pbtxt");
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "team: sizes 2 to 4 need team.share_policy")) << s.message();
  e.mutable_team()->set_share_policy(true);
  EXPECT_TRUE(validate_experiment(e, "exp.pbtxt").is_ok());
  e.mutable_team()->set_min_robots(5);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "team: min_robots 5 > max_robots 4")) << s.message();
  e.mutable_team()->set_min_robots(17);
  s = validate_experiment(e, "exp.pbtxt");
  EXPECT_TRUE(contains(s.message(), "team.min_robots = 17 is out of range [0, 16]")) << s.message();
}

TEST(Config, ShippedExperimentsLoad) {
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("deploy/experiments"))) {
    if (entry.path().extension() != ".pbtxt") continue;
    auto f = load_experiment(entry.path().string());
    EXPECT_TRUE(f.ok()) << f.status().message();
  }
}

}  // namespace
}  // namespace mapless
