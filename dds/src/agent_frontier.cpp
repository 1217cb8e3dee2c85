// The frontier baseline in the agent process (mapless-agent --baseline frontier): the trainer's
// FrontierRobot, its map updates on mapless/map_updates/K, taken when the communication module lets
// the same tick's trajectory through, after its delay, as one process does (FrontierMapSharing).
// An inference-only build (MAPLESS_AGENT_ONLY) has no frontier robot: agent_main refuses the option.
#include <cstdio>

#include "agent_app_impl.hpp"
#ifdef MAPLESS_AGENT_FRONTIER
#include "mapless/dds/map_wire.hpp"
#endif

namespace mapless::dds {

#ifdef MAPLESS_AGENT_FRONTIER

bool agent_has_frontier() { return true; }

namespace {

FrontierAssignment assignment_of(const std::string& name) {
  if (name == "nearest") return FrontierAssignment::kNearest;
  if (name == "minpos") return FrontierAssignment::kMinPos;
  if (name == "utility") return FrontierAssignment::kUtilityDiscount;
  throw BuildError("--frontier-assignment " + name + ": not one of nearest, minpos, utility");
}

constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

}  // namespace

void AgentApp::Impl::begin_frontier_episode(Env& env) {
  const FrontierAgentOptions& f = options.frontier;
  if (!env.frontier) {
    MapSharingOptions sharing;
    sharing.share = f.share;
    sharing.history_ticks = f.history_ticks;
    sharing.keyframe_ticks = f.keyframe_ticks;
    env.frontier.emplace(experiment.config.world(), options.seed, options.robot_id, f.avoid_teammates,
                         assignment_of(f.assignment), sharing);
  }
  const int w = env.scan.map_width_cells(), h = env.scan.map_height_cells();
  env.grid_cells = static_cast<std::uint32_t>(w * h);
  if (w == 0 || h == 0) {
    fatal = "episode " + std::to_string(env.episode) + ": the simulator gave no grid size (0 x 0 cells: a map over 65,535 cells a side)";
  } else if (sends_maps && f.keyframe_ticks > 0 && w * h > kMaxKeyframeCells) {
    fatal = "episode " + std::to_string(env.episode) + ": the map's grid of " + std::to_string(w) + " x " + std::to_string(h) +
            " cells is larger than a keyframe carries (" + std::to_string(kMaxKeyframeCells) +
            " cells): send none (--map-keyframe-ticks 0) or share nothing (--frontier-maps own)";
  }
  env.frontier->begin_episode(std::max(w, 1), std::max(h, 1), {env.scan.origin_x_cells(), env.scan.origin_y_cells()}, robots);
  for (auto& box : env.map_inbox) box.forget_before_episode(env.episode);
}

void AgentApp::Impl::begin_frontier_tick(Env& env, std::span<const float, kNumBeams> ranges, const Pose& pose) {
  LaserScan scan;
  std::copy(ranges.begin(), ranges.end(), scan.begin());
  const MapMessage& m = env.frontier->observe(static_cast<std::int64_t>(env.tick), pose, scan);
  if (!sends_maps || m.updates.empty() || !fatal.empty()) return;
  tx_map.env_id(env.scan.env_id());
  tx_map.robot_id(static_cast<std::uint16_t>(options.robot_id));
  tx_map.episode(env.episode);
  tx_map.tick(env.tick);
  pack_map(m, tx_map);
  const std::uint64_t bytes = gen::MapUpdates::getCdrSerializedSize(tx_map);
  ++stats.map_updates_sent;
  stats.map_bytes += bytes;
  stats.map_max_bytes = std::max(stats.map_max_bytes, bytes);
  map_writer->write(&tx_map);  // best effort, as the trajectory it goes with
}

void AgentApp::Impl::deliver_map(Env& env, int j) {
  if (!sends_maps) return;
  const gen::MapUpdates* m = env.map_inbox[static_cast<size_t>(j)].at({env.episode, env.tick});
  if (m == nullptr) {
    ++stats.map_updates_missing;  // let through with its trajectory, not there in time
    return;
  }
  env.frontier->receive(j, unpack_map(*m), env.tick + static_cast<std::uint64_t>(env.comm.delay_ticks()));
}

bool AgentApp::Impl::map_arrived(const Env& env, int j) const {
  return env.map_inbox[static_cast<size_t>(j)].at({env.episode, env.tick}) != nullptr;
}

int AgentApp::Impl::frontier_move(Env& env) {
  heard_positions(env.module, heard_scratch);
  return static_cast<int>(env.frontier->act(static_cast<std::int64_t>(env.tick), heard_scratch));
}

void AgentApp::Impl::take_map_updates(int j, fdds::DataReader* reader) {
  fdds::SampleInfo info;
  gen::MapUpdates& m = rx_map;
  const int scans = options.frontier.history_ticks + 1;
  while (reader->take_next_sample(&m, &info) == kOk) {
    if (!info.valid_data) continue;
    if (m.env_id() >= envs.size()) {
      rejects.ok(SampleTopic::kMapUpdates, SampleFault::kEnvId);
      continue;
    }
    Env& env = envs[m.env_id()];
    // A keyframe holds the episode's grid (keyframes come from tick 1 on, once this agent has begun
    // the episode and knows its grid).
    if (!rejects.ok(SampleTopic::kMapUpdates, check(m, limits, scans, env.grid_cells))) continue;
    if (!rejects.on_own_topic(SampleTopic::kMapUpdates, m.robot_id(), j)) continue;
    if (env.served_any &&
        check_time(m.episode(), m.tick(), env.served_episode, env.served_tick, limits) == SampleFault::kFuture) {
      rejects.ok(SampleTopic::kMapUpdates, SampleFault::kFuture);
      continue;
    }
    seen[static_cast<size_t>(j)].bytes += gen::MapUpdates::getCdrSerializedSize(m);
    env.map_inbox[static_cast<size_t>(j)].put(m);
  }
}

#else

bool agent_has_frontier() { return false; }
void AgentApp::Impl::begin_frontier_episode(Env&) {}
void AgentApp::Impl::begin_frontier_tick(Env&, std::span<const float, kNumBeams>, const Pose&) {}
void AgentApp::Impl::deliver_map(Env&, int) {}
bool AgentApp::Impl::map_arrived(const Env&, int) const { return true; }
int AgentApp::Impl::frontier_move(Env&) { return 0; }
void AgentApp::Impl::take_map_updates(int, fdds::DataReader*) {}

#endif

}  // namespace mapless::dds
