// The scene encoder: what each Foxglove channel of a frame carries, decoded back.
#include "mapless/view/scene.hpp"

#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>

#include "foxglove/FrameTransform.pb.h"
#include "foxglove/Grid.pb.h"
#include "foxglove/LaserScan.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "test_maps.hpp"

namespace mapless::view {
namespace {

std::vector<EncodedMessage> on(const std::vector<EncodedMessage>& all, std::uint16_t channel) {
  std::vector<EncodedMessage> out;
  for (const auto& m : all)
    if (m.channel == channel) out.push_back(m);
  return out;
}

std::map<std::string, std::string> meta(const foxglove::SceneEntity& e) {
  std::map<std::string, std::string> m;
  for (const auto& kv : e.metadata()) m[kv.key()] = kv.value();
  return m;
}

class SceneTest : public ::testing::Test {
 protected:
  SceneTest() : world_({test::model_of(test::open_room(6, 4))}, test::default_experiment(2).world(), {}) {
    world_.reset(7);
  }
  World world_;
};

TEST_F(SceneTest, ChannelsHaveSchemasThatDescribeTheirTypes) {
  SceneEncoder enc(2);
  ASSERT_EQ(enc.channels().size(), 8u);
  EXPECT_EQ(enc.channels()[SceneEncoder::kMap].schema_name, "foxglove.Grid");
  EXPECT_EQ(enc.channels()[SceneEncoder::kRobots].schema_name, "foxglove.SceneUpdate");
  EXPECT_EQ(enc.channels()[SceneEncoder::kFirstScan + 1].topic, "/robot_1/scan");
  google::protobuf::FileDescriptorSet set;
  const auto& s = enc.channels()[SceneEncoder::kRobots].schema;
  ASSERT_TRUE(set.ParseFromArray(s.data(), static_cast<int>(s.size())));
  // Imports come before the files that need them; the last file defines the type.
  ASSERT_GE(set.file_size(), 3);
  EXPECT_EQ(set.file(set.file_size() - 1).name(), "foxglove/SceneUpdate.proto");
  EXPECT_EQ(enc.channels()[SceneEncoder::kEpisodes].message_encoding, "json");
}

TEST_F(SceneTest, FirstFrameSendsTheMapThenOnlyTheExploredCells) {
  SceneEncoder enc(2);
  std::vector<EncodedMessage> out;
  enc.encode(world_frame(world_, 0, 0, 5), out);
  ASSERT_EQ(on(out, SceneEncoder::kMap).size(), 1u);
  foxglove::Grid map;
  ASSERT_TRUE(map.ParseFromString(on(out, SceneEncoder::kMap)[0].data));
  const GridMap& grid = world_.map().grid();
  EXPECT_EQ(map.column_count(), static_cast<unsigned>(grid.width));
  ASSERT_EQ(map.data().size(), static_cast<size_t>(grid.num_cells()));
  for (int i = 0; i < grid.num_cells(); ++i) EXPECT_EQ(map.data()[static_cast<size_t>(i)] != 0, grid.occupied[static_cast<size_t>(i)] != 0);
  foxglove::Grid explored;
  ASSERT_TRUE(explored.ParseFromString(on(out, SceneEncoder::kExplored)[0].data));
  int n = 0;
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const char v = explored.data()[static_cast<size_t>(grid.index(x, y))];
      EXPECT_EQ(v == 1, world_.is_explored({x, y})) << x << "," << y;
      n += v == 1;
    }
  EXPECT_EQ(n, world_.explored_cells());
  out.clear();
  ASSERT_TRUE(world_.step(std::vector<Action>{Action::kPlusX, Action::kMinusX}).is_ok());
  enc.encode(world_frame(world_, 0, 0, 6), out);
  EXPECT_TRUE(on(out, SceneEncoder::kMap).empty()) << "same episode: no new map";
  EXPECT_EQ(on(out, SceneEncoder::kExplored).size(), 1u);
}

TEST_F(SceneTest, RobotsPathsScansAndFramesFollowTheWorld) {
  SceneEncoder enc(2, -1);  // every environment
  std::vector<EncodedMessage> out;
  enc.encode(world_frame(world_, 3, 9, 5), out);
  ASSERT_TRUE(world_.step(std::vector<Action>{Action::kPlusY, Action::kMinusY}).is_ok());
  out.clear();
  Frame f = world_frame(world_, 3, 9, 1'500'000'000);
  const std::vector<float> traj = {0.f, 0.f, 0.2f, 0.f};
  f.robots[1].trajectory_m = traj;
  f.robots[0].received_m.emplace_back(1, std::span<const float>(traj));
  enc.encode(f, out);
  foxglove::SceneUpdate scene;
  ASSERT_TRUE(scene.ParseFromString(on(out, SceneEncoder::kRobots).at(0).data));
  std::map<std::string, const foxglove::SceneEntity*> by_id;
  for (const auto& e : scene.entities()) by_id[e.id()] = &e;
  ASSERT_TRUE(by_id.count("robot_0") && by_id.count("robot_1") && by_id.count("path_0") && by_id.count("trajectory_1"));
  EXPECT_FALSE(by_id.count("trajectory_0")) << "robot 0 broadcast nothing in this frame";
  for (int r = 0; r < 2; ++r) {
    const auto m = meta(*by_id["robot_" + std::to_string(r)]);
    EXPECT_EQ(m.at("env"), "3");
    EXPECT_EQ(m.at("episode"), "9");
    EXPECT_EQ(m.at("tick"), "1");
    EXPECT_EQ(m.at("cell_x"), std::to_string(world_.cell(r).x));
    EXPECT_EQ(m.at("cell_y"), std::to_string(world_.cell(r).y));
    const auto& body = by_id["robot_" + std::to_string(r)]->cylinders(0).pose().position();
    EXPECT_DOUBLE_EQ(body.x(), world_.last().robots[static_cast<size_t>(r)].pose.x_m);
    EXPECT_DOUBLE_EQ(body.y(), world_.last().robots[static_cast<size_t>(r)].pose.y_m);
    // The path has the start and the cell after the step.
    EXPECT_EQ(by_id["path_" + std::to_string(r)]->lines(0).points_size(), world_.last().robots[static_cast<size_t>(r)].collided ? 1 : 2);
  }
  EXPECT_EQ(by_id["trajectory_1"]->spheres_size(), 2);
  ASSERT_TRUE(by_id.count("received_0")) << "what robot 0 holds of robot 1's trajectory";
  ASSERT_EQ(by_id["received_0"]->lines_size(), 1);
  EXPECT_EQ(by_id["received_0"]->lines(0).points_size(), 2);
  EXPECT_DOUBLE_EQ(by_id["received_0"]->lines(0).points(1).x(), 0.2f);
  EXPECT_FALSE(by_id.count("received_1"));
  EXPECT_EQ(by_id["robot_0"]->timestamp().seconds(), 1);
  EXPECT_EQ(by_id["robot_0"]->timestamp().nanos(), 500'000'000);
  foxglove::LaserScan scan;
  ASSERT_TRUE(scan.ParseFromString(on(out, SceneEncoder::kFirstScan + 1).at(0).data));
  ASSERT_EQ(scan.ranges_size(), kNumBeams);
  for (int b = 0; b < kNumBeams; ++b) EXPECT_FLOAT_EQ(static_cast<float>(scan.ranges(b)), world_.last().robots[1].scan[static_cast<size_t>(b)]);
  EXPECT_EQ(scan.frame_id(), "robot_1");
  const auto tfs = on(out, SceneEncoder::kTf);
  ASSERT_EQ(tfs.size(), 3u) << "map -> team, then team -> robot_i for each robot";
  foxglove::FrameTransform tf;
  ASSERT_TRUE(tf.ParseFromString(tfs[0].data));
  EXPECT_EQ(tf.parent_frame_id(), "map");
  EXPECT_EQ(tf.child_frame_id(), "team");
  EXPECT_DOUBLE_EQ(tf.translation().x(), (world_.start_cell(0).x + 0.5) * kCellSizeM);
  ASSERT_TRUE(tf.ParseFromString(tfs[2].data));
  EXPECT_EQ(tf.parent_frame_id(), "team");
  EXPECT_EQ(tf.child_frame_id(), "robot_1");
}

TEST_F(SceneTest, EnvFilterAndTeamSizeLimits) {
  SceneEncoder only_env_1(2, 1);
  std::vector<EncodedMessage> out;
  only_env_1.encode(world_frame(world_, 0, 0, 1), out);
  EXPECT_TRUE(out.empty());
  only_env_1.encode(world_frame(world_, 1, 0, 1), out);
  EXPECT_FALSE(out.empty());
  EXPECT_THROW(SceneEncoder(0), BuildError);
  EXPECT_THROW(SceneEncoder(33), BuildError);
}

}  // namespace
}  // namespace mapless::view
