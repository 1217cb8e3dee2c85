#pragma once
// What a view of a run shows, as Foxglove channels: the map and the explored cells (foxglove.Grid),
// robots, their paths and the trajectories they broadcast (foxglove.SceneUpdate), each robot's
// scan (foxglove.LaserScan), the frames map -> team -> robot_<i> (foxglove.FrameTransform), and,
// as JSON, episode summaries and per-link figures. The same messages go to an MCAP file and to
// live clients (docs/watching.md lists the channels).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "mapless/common/types.hpp"
#include "mapless/simulator/grid_map.hpp"
#include "mapless/simulator/world.hpp"
#include "mapless/view/channel.hpp"

namespace mapless::view {

/// One robot at one tick.
struct RobotFrame {
  /// Pose in the team frame (metres, radians), as the robot is given it.
  Pose pose;
  /// The cell it is in.
  Cell cell;
  /// Its scan (kNumBeams ranges, metres), or empty.
  std::span<const float> ranges_m;
  /// The trajectory vector it broadcast last (x0, y0, x1, y1, ... team frame, metres), or empty.
  std::span<const float> trajectory_m;
  /// The teammates' trajectory vectors it holds, as received (after the loss model): sender, vector.
  std::vector<std::pair<int, std::span<const float>>> received_m;
};

/// One environment at one tick.
struct Frame {
  int env = 0;
  std::uint32_t episode = 0;
  std::uint64_t tick = 0;
  std::uint64_t time_ns = 0;
  const GridMap* grid = nullptr;
  /// Robot 0's start cell: the origin of the team frame.
  Cell origin;
  /// Explored cells as a coverage bitmap (MapModel layout: words_per_row words per row).
  std::span<const std::uint64_t> explored;
  int words_per_row = 0;
  double exploration_rate = 0.0;
  std::vector<RobotFrame> robots;
};

/// Turns frames into Foxglove messages; keeps each environment's paths. Channel indices are
/// fixed by the team size: 0 /map, 1 /explored, 2 /robots, 3 /tf, 4 /episodes, 5 /links, then
/// /robot_<i>/scan for each robot.
class SceneEncoder {
 public:
  static constexpr std::uint16_t kMap = 0, kExplored = 1, kRobots = 2, kTf = 3, kEpisodes = 4, kLinks = 5, kFirstScan = 6;

  /// `num_robots` in [1, 32]; throws BuildError otherwise. With `env_filter` >= 0 only that
  /// environment is shown (the others' frames are ignored).
  explicit SceneEncoder(int num_robots, int env_filter = 0);

  const std::vector<ChannelInfo>& channels() const { return channels_; }
  int num_robots() const { return num_robots_; }
  int env_filter() const { return env_filter_; }

  /// Appends the messages of one frame: the map grid when the episode (or map) is new, then the
  /// explored grid, the scene, the frames and the scans.
  void encode(const Frame& frame, std::vector<EncodedMessage>& out);
  /// Appends an episode summary (JSON object, see docs/watching.md) on /episodes.
  void encode_episode(const nlohmann::json& summary, std::uint64_t time_ns, std::vector<EncodedMessage>& out);
  /// Appends per-link figures (JSON object) on /links.
  void encode_links(const nlohmann::json& links, std::uint64_t time_ns, std::vector<EncodedMessage>& out);

 private:
  struct EnvState {
    std::uint32_t episode = 0;
    bool started = false;
    const GridMap* grid = nullptr;
    std::vector<std::vector<Pose>> paths;  // per robot, team frame
  };

  int num_robots_;
  int env_filter_;
  std::vector<ChannelInfo> channels_;
  std::map<int, EnvState> envs_;
};

/// The frame of `world`'s current state as environment `env`, episode `episode`, at `time_ns`:
/// poses, cells, scans and explored cells (no trajectories). It points into `world`: use it
/// before the world steps again.
Frame world_frame(const World& world, int env, std::uint32_t episode, std::uint64_t time_ns);

/// The protobuf FileDescriptorSet of a message type and every file it imports, serialized: the
/// schema data of a protobuf channel in MCAP and in the Foxglove WebSocket protocol.
std::vector<std::uint8_t> file_descriptor_set(const std::string& full_name);

}  // namespace mapless::view
