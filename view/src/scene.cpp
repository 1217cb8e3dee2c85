#include "mapless/view/scene.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <cmath>
#include <functional>
#include <set>

#include "foxglove/FrameTransform.pb.h"
#include "foxglove/Grid.pb.h"
#include "foxglove/LaserScan.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "mapless/common/status.hpp"

namespace mapless::view {
namespace {

namespace gp = google::protobuf;

void set_time(gp::Timestamp* t, std::uint64_t ns) {
  t->set_seconds(static_cast<std::int64_t>(ns / 1000000000ULL));
  t->set_nanos(static_cast<std::int32_t>(ns % 1000000000ULL));
}

void set_yaw(foxglove::Quaternion* q, double yaw_rad) {
  q->set_x(0);
  q->set_y(0);
  q->set_z(std::sin(yaw_rad / 2));
  q->set_w(std::cos(yaw_rad / 2));
}

void set_color(foxglove::Color* c, double r, double g, double b, double a) {
  c->set_r(r);
  c->set_g(g);
  c->set_b(b);
  c->set_a(a);
}

// Robot colours, the same as the pictures' (render.cpp) so that a robot looks the same everywhere.
constexpr double kPalette[8][3] = {{0.89, 0.10, 0.11}, {0.22, 0.49, 0.72}, {0.30, 0.69, 0.29}, {0.60, 0.31, 0.64},
                                   {1.00, 0.50, 0.00}, {0.65, 0.34, 0.16}, {0.97, 0.51, 0.75}, {0.20, 0.20, 0.20}};

ChannelInfo protobuf_channel(const std::string& topic, const std::string& type) {
  return {topic, "protobuf", type, "protobuf", file_descriptor_set(type)};
}

ChannelInfo json_channel(const std::string& topic, const std::string& name, const nlohmann::json& schema) {
  const std::string s = schema.dump();
  return {topic, "json", name, "jsonschema", {s.begin(), s.end()}};
}

// The grid as Foxglove wants it: rows from the map's bottom (y = 0) up, one uint8 per cell.
void fill_grid(foxglove::Grid& g, const GridMap& grid, std::uint64_t time_ns, const std::string& field) {
  set_time(g.mutable_timestamp(), time_ns);
  g.set_frame_id("map");
  g.mutable_pose()->mutable_orientation()->set_w(1);
  g.set_column_count(static_cast<std::uint32_t>(grid.width));
  g.mutable_cell_size()->set_x(kCellSizeM);
  g.mutable_cell_size()->set_y(kCellSizeM);
  g.set_row_stride(static_cast<std::uint32_t>(grid.width));
  g.set_cell_stride(1);
  auto* f = g.add_fields();
  f->set_name(field);
  f->set_offset(0);
  f->set_type(foxglove::PackedElementField::UINT8);
}

}  // namespace

std::vector<std::uint8_t> file_descriptor_set(const std::string& full_name) {
  const gp::Descriptor* d = gp::DescriptorPool::generated_pool()->FindMessageTypeByName(full_name);
  if (d == nullptr) throw BuildError("no protobuf message type " + full_name + " is linked in");
  gp::FileDescriptorSet set;
  std::set<std::string> seen;
  // Imports first, so that a reader can build the files in order.
  std::function<void(const gp::FileDescriptor*)> add = [&](const gp::FileDescriptor* f) {
    if (!seen.insert(f->name()).second) return;
    for (int i = 0; i < f->dependency_count(); ++i) add(f->dependency(i));
    f->CopyTo(set.add_file());
  };
  add(d->file());
  const std::string bytes = set.SerializeAsString();
  return {bytes.begin(), bytes.end()};
}

SceneEncoder::SceneEncoder(int num_robots, int env_filter) : num_robots_(num_robots), env_filter_(env_filter) {
  if (num_robots < 1 || num_robots > 32) throw BuildError("view: team size " + std::to_string(num_robots) + " outside [1, 32]");
  channels_.push_back(protobuf_channel("/map", "foxglove.Grid"));
  channels_.push_back(protobuf_channel("/explored", "foxglove.Grid"));
  channels_.push_back(protobuf_channel("/robots", "foxglove.SceneUpdate"));
  channels_.push_back(protobuf_channel("/tf", "foxglove.FrameTransform"));
  channels_.push_back(json_channel(
      "/episodes", "mapless.EpisodeSummary",
      {{"type", "object"},
       {"properties",
        {{"env", {{"type", "integer"}}},
         {"episode", {{"type", "integer"}}},
         {"steps", {{"type", "integer"}}},
         {"exploration_rate", {{"type", "number"}}},
         {"success", {{"type", "boolean"}}},
         {"collided", {{"type", "boolean"}}},
         {"path_length_m", {{"type", "array"}, {"items", {{"type", "number"}}}}}}}}));
  channels_.push_back(json_channel(
      "/links", "mapless.Links",
      {{"type", "object"},
       {"properties",
        {{"episode", {{"type", "integer"}}},
         {"links",
          {{"type", "array"},
           {"items",
            {{"type", "object"},
             {"properties",
              {{"from", {{"type", "integer"}}},
               {"to", {{"type", "integer"}}},
               {"sent", {{"type", "integer"}}},
               {"arrived", {{"type", "integer"}}},
               {"decided", {{"type", "integer"}}},
               {"let_through", {{"type", "integer"}}},
               {"bytes_arrived", {{"type", "integer"}}}}}}}}}}}}));
  for (int r = 0; r < num_robots; ++r) channels_.push_back(protobuf_channel("/robot_" + std::to_string(r) + "/scan", "foxglove.LaserScan"));
}

void SceneEncoder::encode(const Frame& frame, std::vector<EncodedMessage>& out) {
  if (env_filter_ >= 0 && frame.env != env_filter_) return;
  if (frame.grid == nullptr) return;
  const GridMap& grid = *frame.grid;
  EnvState& st = envs_[frame.env];
  const bool new_episode = !st.started || st.episode != frame.episode || st.grid != frame.grid;
  if (new_episode) {
    st.started = true;
    st.episode = frame.episode;
    st.grid = frame.grid;
    st.paths.assign(static_cast<size_t>(num_robots_), {});
  }
  const std::uint64_t t = frame.time_ns;
  if (new_episode) {
    foxglove::Grid g;
    fill_grid(g, grid, t, "occupied");
    std::string data(static_cast<size_t>(grid.num_cells()), '\0');
    for (int i = 0; i < grid.num_cells(); ++i) data[static_cast<size_t>(i)] = static_cast<char>(grid.occupied[static_cast<size_t>(i)] ? 100 : 0);
    g.set_data(std::move(data));
    out.push_back({kMap, t, g.SerializeAsString()});
  }
  {
    // map -> team in every frame, so that a client that joins late has every frame of the tree.
    foxglove::FrameTransform tf;
    set_time(tf.mutable_timestamp(), t);
    tf.set_parent_frame_id("map");
    tf.set_child_frame_id("team");
    tf.mutable_translation()->set_x((frame.origin.x + 0.5) * kCellSizeM);
    tf.mutable_translation()->set_y((frame.origin.y + 0.5) * kCellSizeM);
    set_yaw(tf.mutable_rotation(), 0);
    out.push_back({kTf, t, tf.SerializeAsString()});
  }
  {
    // 0: not explored, 1: explored (free), 2: obstacle; foxglove colours it by value.
    foxglove::Grid g;
    fill_grid(g, grid, t, "explored");
    std::string data(static_cast<size_t>(grid.num_cells()), '\0');
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        const int i = grid.index(x, y);
        char v = grid.occupied[static_cast<size_t>(i)] ? 2 : 0;
        if (!frame.explored.empty()) {
          const std::uint64_t w = frame.explored[static_cast<size_t>(y * frame.words_per_row + x / 64)];
          if ((w >> (x % 64)) & 1U) v = 1;
        }
        data[static_cast<size_t>(i)] = v;
      }
    }
    g.set_data(std::move(data));
    out.push_back({kExplored, t, g.SerializeAsString()});
  }
  foxglove::SceneUpdate scene;
  const int n = std::min<int>(num_robots_, static_cast<int>(frame.robots.size()));
  for (int r = 0; r < n; ++r) {
    const RobotFrame& rf = frame.robots[static_cast<size_t>(r)];
    auto& path = st.paths[static_cast<size_t>(r)];
    if (path.empty() || path.back().x_m != rf.pose.x_m || path.back().y_m != rf.pose.y_m) path.push_back(rf.pose);
    const double* c = kPalette[r % 8];
    const std::string id = std::to_string(r);
    auto* robot = scene.add_entities();
    set_time(robot->mutable_timestamp(), t);
    robot->set_frame_id("team");
    robot->set_id("robot_" + id);
    auto meta = [&](foxglove::SceneEntity* e, const std::string& k, const std::string& v) {
      auto* kv = e->add_metadata();
      kv->set_key(k);
      kv->set_value(v);
    };
    meta(robot, "env", std::to_string(frame.env));
    meta(robot, "episode", std::to_string(frame.episode));
    meta(robot, "tick", std::to_string(frame.tick));
    meta(robot, "robot", id);
    meta(robot, "cell_x", std::to_string(rf.cell.x));
    meta(robot, "cell_y", std::to_string(rf.cell.y));
    meta(robot, "team_exploration_rate", std::to_string(frame.exploration_rate));
    auto* body = robot->add_cylinders();
    body->mutable_pose()->mutable_position()->set_x(rf.pose.x_m);
    body->mutable_pose()->mutable_position()->set_y(rf.pose.y_m);
    body->mutable_pose()->mutable_position()->set_z(0.05);
    set_yaw(body->mutable_pose()->mutable_orientation(), rf.pose.theta_rad);
    body->mutable_size()->set_x(0.8 * kCellSizeM);
    body->mutable_size()->set_y(0.8 * kCellSizeM);
    body->mutable_size()->set_z(0.1);
    body->set_bottom_scale(1);
    body->set_top_scale(1);
    set_color(body->mutable_color(), c[0], c[1], c[2], 1);
    auto* heading = robot->add_arrows();
    heading->mutable_pose()->mutable_position()->set_x(rf.pose.x_m);
    heading->mutable_pose()->mutable_position()->set_y(rf.pose.y_m);
    heading->mutable_pose()->mutable_position()->set_z(0.11);
    set_yaw(heading->mutable_pose()->mutable_orientation(), rf.pose.theta_rad);
    heading->set_shaft_length(0.6 * kCellSizeM);
    heading->set_shaft_diameter(0.05);
    heading->set_head_length(0.3 * kCellSizeM);
    heading->set_head_diameter(0.1);
    set_color(heading->mutable_color(), 1, 1, 1, 1);
    auto* label = robot->add_texts();
    label->mutable_pose()->mutable_position()->set_x(rf.pose.x_m);
    label->mutable_pose()->mutable_position()->set_y(rf.pose.y_m + kCellSizeM);
    label->mutable_pose()->mutable_position()->set_z(0.2);
    label->mutable_pose()->mutable_orientation()->set_w(1);
    label->set_billboard(true);
    label->set_font_size(14);
    label->set_scale_invariant(true);
    set_color(label->mutable_color(), c[0], c[1], c[2], 1);
    label->set_text("robot " + id);

    auto* p = scene.add_entities();
    set_time(p->mutable_timestamp(), t);
    p->set_frame_id("team");
    p->set_id("path_" + id);
    meta(p, "robot", id);
    auto* line = p->add_lines();
    line->set_type(foxglove::LinePrimitive::LINE_STRIP);
    line->mutable_pose()->mutable_orientation()->set_w(1);
    line->set_thickness(0.05);
    set_color(line->mutable_color(), c[0], c[1], c[2], 0.8);
    for (const Pose& q : path) {
      auto* pt = line->add_points();
      pt->set_x(q.x_m);
      pt->set_y(q.y_m);
      pt->set_z(0.02);
    }
    if (!rf.trajectory_m.empty()) {
      auto* tr = scene.add_entities();
      set_time(tr->mutable_timestamp(), t);
      tr->set_frame_id("team");
      tr->set_id("trajectory_" + id);
      meta(tr, "robot", id);
      for (size_t i = 0; i + 1 < rf.trajectory_m.size(); i += 2) {
        auto* s = tr->add_spheres();
        s->mutable_pose()->mutable_position()->set_x(rf.trajectory_m[i]);
        s->mutable_pose()->mutable_position()->set_y(rf.trajectory_m[i + 1]);
        s->mutable_pose()->mutable_position()->set_z(0.04);
        s->mutable_pose()->mutable_orientation()->set_w(1);
        s->mutable_size()->set_x(0.06);
        s->mutable_size()->set_y(0.06);
        s->mutable_size()->set_z(0.06);
        set_color(s->mutable_color(), c[0], c[1], c[2], 0.6);
      }
    }

    if (!rf.received_m.empty()) {
      // What this robot holds of each teammate's trajectory, in the sender's colour: the loss
      // model's work is visible as gaps between these and the senders' own paths.
      auto* rx = scene.add_entities();
      set_time(rx->mutable_timestamp(), t);
      rx->set_frame_id("team");
      rx->set_id("received_" + id);
      meta(rx, "robot", id);
      for (const auto& [sender, values] : rf.received_m) {
        auto* l = rx->add_lines();
        l->set_type(foxglove::LinePrimitive::LINE_STRIP);
        l->mutable_pose()->mutable_orientation()->set_w(1);
        l->set_thickness(0.02);
        const double* sc = kPalette[sender % 8];
        set_color(l->mutable_color(), sc[0], sc[1], sc[2], 0.5);
        for (size_t i = 0; i + 1 < values.size(); i += 2) {
          auto* pt = l->add_points();
          pt->set_x(values[i]);
          pt->set_y(values[i + 1]);
          pt->set_z(0.03);
        }
      }
    }

    foxglove::FrameTransform tf;
    set_time(tf.mutable_timestamp(), t);
    tf.set_parent_frame_id("team");
    tf.set_child_frame_id("robot_" + id);
    tf.mutable_translation()->set_x(rf.pose.x_m);
    tf.mutable_translation()->set_y(rf.pose.y_m);
    set_yaw(tf.mutable_rotation(), rf.pose.theta_rad);
    out.push_back({kTf, t, tf.SerializeAsString()});

    if (rf.ranges_m.size() == static_cast<size_t>(kNumBeams)) {
      foxglove::LaserScan scan;
      set_time(scan.mutable_timestamp(), t);
      scan.set_frame_id("robot_" + id);
      scan.mutable_pose()->mutable_orientation()->set_w(1);
      // Beam b points b degrees counterclockwise from the team frame's +x: undo the robot's yaw.
      scan.set_start_angle(-rf.pose.theta_rad);
      scan.set_end_angle(-rf.pose.theta_rad + 2 * M_PI * (kNumBeams - 1) / kNumBeams);
      for (float v : rf.ranges_m) scan.add_ranges(v);
      out.push_back({static_cast<std::uint16_t>(kFirstScan + r), t, scan.SerializeAsString()});
    }
  }
  out.push_back({kRobots, t, scene.SerializeAsString()});
}

void SceneEncoder::encode_episode(const nlohmann::json& summary, std::uint64_t time_ns, std::vector<EncodedMessage>& out) {
  if (env_filter_ >= 0 && summary.value("env", 0) != env_filter_) return;
  out.push_back({kEpisodes, time_ns, summary.dump()});
}

void SceneEncoder::encode_links(const nlohmann::json& links, std::uint64_t time_ns, std::vector<EncodedMessage>& out) {
  out.push_back({kLinks, time_ns, links.dump()});
}

Frame world_frame(const World& world, int env, std::uint32_t episode, std::uint64_t time_ns) {
  Frame f;
  f.env = env;
  f.episode = episode;
  f.tick = static_cast<std::uint64_t>(world.last().step);
  f.time_ns = time_ns;
  f.grid = &world.map().grid();
  f.origin = world.start_cell(0);
  f.explored = world.explored_bitmap();
  f.words_per_row = world.map().words_per_row();
  f.exploration_rate = world.last().team_exploration_rate;
  for (int r = 0; r < world.num_robots(); ++r) {
    const RobotStep& rs = world.last().robots[static_cast<size_t>(r)];
    f.robots.push_back({rs.pose, world.cell(r), {rs.scan.data(), rs.scan.size()}, {}, {}});
  }
  return f;
}

}  // namespace mapless::view
