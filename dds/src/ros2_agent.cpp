// The ROS 2 agent: listeners keep the latest scan and odometry and take the other robots'
// trajectories through the communication module; run() decides, sends the goal and waits for it.
#include "mapless/dds/ros2_agent.hpp"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "mapless/agent/actor.hpp"
#include "mapless/agent/comm_module.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/agent/policy_file.hpp"
#include "mapless/agent/ros2_bridge.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/dds/seen_wire.hpp"
#include "mapless_ddsPubSubTypes.h"
#include "ros2_messagesPubSubTypes.h"

namespace mapless::dds {
namespace {

namespace gen = mapless::msg;
namespace sensor = sensor_msgs::msg::dds_;
namespace nav = nav_msgs::msg::dds_;
namespace geo = geometry_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;
constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

double yaw_of(const geo::Quaternion_& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

// ROS 2's QoS profiles as rmw maps them onto DDS.
fdds::DataReaderQos sensor_data_reader() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 5;
  return q;
}
fdds::DataWriterQos default_writer() {  // rmw_qos_profile_default: reliable, volatile, keep last 10
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 10;
  return q;
}

}  // namespace

std::string ros2_topic(const std::string& ros_namespace, const std::string& name) {
  std::string ns = ros_namespace;
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  while (!ns.empty() && ns.back() == '/') ns.pop_back();
  return "rt/" + (ns.empty() ? std::string() : ns + "/") + name;
}

namespace {

// The experiment as this agent runs it: readied for the hand-made explorer with --baseline openings.
ExperimentFile as_run(ExperimentFile e, const Ros2AgentOptions& o) {
  if (o.openings) prepare_openings_experiment(e.config);
  return e;
}

}  // namespace

struct Ros2AgentApp::Impl {
  enum class Source { kScan, kOdom, kTrajectory };
  using Listener = ForwardingListener<Impl, Source>;

  ExperimentFile experiment;
  Ros2AgentOptions options;
  config::Ros2Config ros2;
  int robots;
  double laser_range_m;
  ExplorationModule module;
  CommModule comm;
  Actor actor;
  Actor::Workspace ws;
  std::vector<float> core_state;  // a recurrent actor's state: zeroed at the first decision, carried on
  std::vector<float> logits = std::vector<float>(kNumActions);
  Rng rng;
  SampleLimits limits;
  // With --baseline openings: the hand-made explorer instead of the actor.
  std::optional<OpeningsRobot> explorer;
  std::vector<float> rx_message;  // a teammate's trajectory and memory, as the module's message

  std::mutex mutex;  // guards what the listeners fill and the module's inbox (comm)
  std::condition_variable woken;
  SampleRejects rejects;
  // The latest scan (its ranges copied) and odometry, with when they came.
  std::vector<float> scan_ranges;
  RosScan scan;
  std::optional<Clock::time_point> scan_at;
  std::optional<Pose> odom;  // in the odometry frame
  Clock::time_point odom_at{};
  Pose team_now{};  // the latest odometry in the team frame, for the others' distances
  Ros2AgentStats stats;
  std::uint64_t trajectory_seq = 0;

  std::deque<Listener> listeners;
  std::unique_ptr<Participant> participant;
  fdds::DataWriter* goal_writer = nullptr;
  fdds::DataWriter* twist_writer = nullptr;
  fdds::DataWriter* trajectory_writer = nullptr;
  gen::Trajectory tx_trajectory;

  Impl(const ExperimentFile& file, Ros2AgentOptions o)
      : experiment(as_run(file, o)),
        options(std::move(o)),
        ros2(robot_config(experiment.config, options.robot_id).ros2()),
        robots(experiment.config.world().num_robots()),
        laser_range_m(experiment.config.world().laser_range_m()),
        module(experiment.config.exploration(), robots, options.robot_id,
               robot_config(experiment.config, options.robot_id).listen(), experiment.config.team().share_policy()),
        comm(experiment.config.comm(), experiment.config.seed(), robots, options.robot_id),
        rejects("mapless-agent " + std::to_string(options.robot_id)) {
    const int k = options.robot_id;
    if (k < 0 || k >= robots)
      throw BuildError("--robot-id " + std::to_string(k) + " is outside [0, " + std::to_string(robots) +
                       ") for world.num_robots = " + std::to_string(robots));
    check_seen_fits(experiment.config.exploration(), experiment.path);
    if (const auto& seen = experiment.config.exploration().seen(); seen.viewpoints() > 0) {
      module.enable_seen_memory(seen, experiment.config.world().exploration_radius_m());
      rx_message.assign(static_cast<size_t>(2 * experiment.config.exploration().trajectory_points() +
                                            module.seen_memory()->message_size()),
                        0.0f);
    }
    std::string path = options.policy;
    if (options.openings) {
      // The hand-made explorer: no policy to load (it starts at the first decision).
    } else if (path.empty()) {
      if (robot_config(experiment.config, k).policy().empty())
        throw BuildError("robot " + std::to_string(k) + " has no policy: set robot[" + std::to_string(k) +
                         "].policy in the experiment or pass --policy CHECKPOINT");
      path = resolve_experiment_path(experiment, robot_config(experiment.config, k).policy());
    }
    if (!options.openings) {
      actor = value_or_throw(load_policy(path, module.state_size()));
      if (actor.head.sizes().back() != kNumActions) {
        throw BuildError(path + ": a policy with the opening action (" + std::to_string(actor.head.sizes().back()) +
                         " outputs): the ROS 2 agent runs policies of the four moves; mapless-agent runs it");
      }
      core_state.assign(static_cast<size_t>(actor.core_size()), 0.0f);
      ws.input.assign(static_cast<size_t>(actor.head.inputs()), 0.0f);  // sized once: the decisions allocate nothing
    }
    rng.reseed(hash_seed(options.seed, 0x706f6c69ULL, static_cast<std::uint64_t>(k)));
    limits.robots = robots;
    limits.envs = 1;
    limits.trajectory_values = 2 * experiment.config.exploration().trajectory_points();
    limit_seen(limits, experiment.config.exploration());
    limits.max_tick = ~std::uint64_t{0} >> 1;  // a ROS 2 run has no episode length
    // ROS 2 participants carry their security enclave in USER_DATA.
    participant = std::make_unique<Participant>(options.domain_id, options.profile,
                                                "mapless-agent-" + std::to_string(k), nullptr, "enclave=/;");
    participant->reader(participant->topic<sensor::LaserScan_PubSubType>(ros2_topic(options.ros_namespace, "scan")),
                        sensor_data_reader(), &listeners.emplace_back(this, Source::kScan, -1));
    // Best effort takes odometry from a reliable publisher as well as from a best-effort one.
    participant->reader(participant->topic<nav::Odometry_PubSubType>(ros2_topic(options.ros_namespace, "odom")),
                        sensor_data_reader(), &listeners.emplace_back(this, Source::kOdom, -1));
    if (options.cmd_vel) {
      twist_writer = participant->writer(
          participant->topic<geo::Twist_PubSubType>(ros2_topic(options.ros_namespace, "cmd_vel")), default_writer());
    } else {
      goal_writer = participant->writer(
          participant->topic<geo::PoseStamped_PubSubType>(ros2_topic(options.ros_namespace, "goal_pose")),
          default_writer());
    }
    for (int j = 0; j < robots; ++j) {
      if (j == k) continue;
      participant->reader(participant->topic<gen::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory, j)),
                          reader_qos(TopicKind::kTrajectory), &listeners.emplace_back(this, Source::kTrajectory, j));
    }
    if (robots > 1)
      trajectory_writer =
          participant->writer(participant->topic<gen::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory, k)),
                              writer_qos(TopicKind::kTrajectory));
  }

  void take(Source source, int robot, fdds::DataReader* reader) {
    fdds::SampleInfo info;
    if (source == Source::kScan) {
      sensor::LaserScan_ s;
      while (reader->take_next_sample(&s, &info) == kOk) {
        if (!info.valid_data) continue;
        std::lock_guard<std::mutex> lock(mutex);
        const bool ok = !s.ranges().empty() && s.ranges().size() <= 100000 && std::isfinite(s.angle_min()) &&
                        std::isfinite(s.angle_increment()) && s.angle_increment() != 0.0f &&
                        std::isfinite(s.range_max());
        if (!rejects.ok(SampleTopic::kScan, ok ? SampleFault::kNone : SampleFault::kValue,
                        "sensor_msgs/LaserScan on " + ros2_topic(options.ros_namespace, "scan")))
          continue;
        scan_ranges.assign(s.ranges().begin(), s.ranges().end());
        scan = {scan_ranges, s.angle_min(), s.angle_increment(), s.range_min(), s.range_max()};
        scan_at = Clock::now();
      }
    } else if (source == Source::kOdom) {
      nav::Odometry_ o;
      while (reader->take_next_sample(&o, &info) == kOk) {
        if (!info.valid_data) continue;
        const auto& p = o.pose().pose();
        std::lock_guard<std::mutex> lock(mutex);
        const bool ok = std::isfinite(p.position().x()) && std::isfinite(p.position().y()) &&
                        std::isfinite(p.orientation().z()) && std::isfinite(p.orientation().w());
        if (!rejects.ok(SampleTopic::kPose, ok ? SampleFault::kNone : SampleFault::kNonFinite,
                        "nav_msgs/Odometry on " + ros2_topic(options.ros_namespace, "odom")))
          continue;
        odom = Pose{p.position().x(), p.position().y(), yaw_of(p.orientation())};
        odom_at = Clock::now();
        team_now = odom_to_team(*odom, ros2);
      }
    } else {
      gen::Trajectory t;
      while (reader->take_next_sample(&t, &info) == kOk) {
        if (!info.valid_data) continue;
        std::lock_guard<std::mutex> lock(mutex);
        if (!rejects.ok(SampleTopic::kTrajectory, check(t, limits)) ||
            !rejects.on_own_topic(SampleTopic::kTrajectory, t.robot_id(), robot))
          continue;
        // The loss model decides once per sender and tick, on the distance to its newest point.
        const Pose theirs{t.values_m()[0], t.values_m()[1], 0.0};
        if (!comm.decide(robot, t.tick(), distance_m(team_now, theirs))) continue;
        comm.accept(robot, t.tick(), read_message(module, t, rx_message));
      }
    }
    woken.notify_all();
  }

  void publish_goal(const Pose& goal_odom) {
    geo::PoseStamped_ g;
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    g.header().stamp().sec(static_cast<std::int32_t>(std::chrono::duration_cast<std::chrono::seconds>(now).count()));
    g.header().stamp().nanosec(
        static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count() % 1000000000));
    g.header().frame_id(ros2.goal_frame_id());
    g.pose().position().x(goal_odom.x_m);
    g.pose().position().y(goal_odom.y_m);
    g.pose().orientation().z(std::sin(goal_odom.theta_rad / 2));
    g.pose().orientation().w(std::cos(goal_odom.theta_rad / 2));
    goal_writer->write(&g);
  }

  void publish_twist(double vx_robot, double vy_robot) {
    geo::Twist_ t;
    t.linear().x(vx_robot);
    t.linear().y(vy_robot);
    twist_writer->write(&t);
  }

  // One decision from the latest scan and odometry; returns the goal in the odometry frame.
  Pose decide(std::unique_lock<std::mutex>& lock) {
    const Pose raw = odom_to_team(*odom, ros2);
    const Cell cell = team_cell(raw);
    const Pose here = cell_centre(cell);
    const LaserScan ranges = resample_scan(scan, raw.theta_rad, laser_range_m);
    if (stats.decisions == 0) {
      if (options.openings) explorer.emplace(options.seed, options.robot_id);
      comm.reset(0);
      module.reset(ranges, here, hash_seed(hash_seed(options.seed, 0), static_cast<std::uint64_t>(options.robot_id)));
      std::fill(core_state.begin(), core_state.end(), 0.0f);
    } else {
      module.step(ranges, here);
    }
    comm.release(~std::uint64_t{0}, module);  // no shared tick on a ROS 2 robot: what came is in
    if (trajectory_writer) {
      tx_trajectory.env_id(0);
      tx_trajectory.robot_id(static_cast<std::uint16_t>(options.robot_id));
      tx_trajectory.episode(0);
      tx_trajectory.tick(stats.decisions);
      tx_trajectory.seq(trajectory_seq++);
      write_message(module, tx_trajectory);  // the trajectory, then the memory when the experiment keeps one
      trajectory_writer->write(&tx_trajectory);
    }
    int a = 0;
    if (explorer) {
      a = static_cast<int>(explorer->act(module, ranges));
    } else {
      const auto state = module.state();
      lock.unlock();
      actor.decide(state, core_state, logits, ws);
      mask_logits<float>(logits, module.action_mask());
      a = options.greedy ? argmax<float>(logits) : sample_categorical<float>(logits, rng);
      lock.lock();
    }
    ++stats.decisions;
    Pose goal = team_to_odom(cell_centre(neighbour(cell, static_cast<Action>(a))), ros2);
    goal.theta_rad = odom->theta_rad;  // the robot keeps its heading
    if (options.progress)
      std::fprintf(stderr, "mapless-agent %d: move %llu: %d from cell (%d, %d)\n", options.robot_id,
                   static_cast<unsigned long long>(stats.decisions), a, cell.x, cell.y);
    return goal;
  }
};

Ros2AgentApp::Ros2AgentApp(const ExperimentFile& experiment, Ros2AgentOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(options))) {}

Ros2AgentApp::~Ros2AgentApp() = default;

std::string Ros2AgentApp::topic(const std::string& name) const {
  return ros2_topic(impl_->options.ros_namespace, name);
}

Ros2AgentStats Ros2AgentApp::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Ros2AgentStats s = impl_->stats;
  s.rejected_samples = impl_->rejects.total();
  return s;
}

Status Ros2AgentApp::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  const auto timeout = std::chrono::milliseconds(s.ros2.goal_timeout_ms());
  std::unique_lock<std::mutex> lock(s.mutex);
  // The robot is heard from (a scan and its odometry) before the first move,
  while (!stop.load() && !(s.scan_at && s.odom)) s.woken.wait_for(lock, std::chrono::milliseconds(50));
  // and hears us: hearing its writers does not mean its reader of our commands has matched yet,
  // and a command written before that match is lost (volatile), a move the robot never makes.
  fdds::DataWriter* command = s.goal_writer ? s.goal_writer : s.twist_writer;
  const auto heard = Clock::now();
  bool told = false;
  for (fdds::PublicationMatchedStatus m; command && !stop.load();) {
    command->get_publication_matched_status(m);
    if (m.current_count >= 1) break;
    if (!told && Clock::now() - heard > std::chrono::seconds(2)) {
      told = true;
      std::fprintf(stderr, "mapless-agent %d: the robot publishes but nothing reads %s yet; waiting\n",
                   s.options.robot_id, command->get_topic()->get_name().c_str());
    }
    s.woken.wait_for(lock, std::chrono::milliseconds(5));
  }
  while (!stop.load() && (s.options.steps == 0 || static_cast<std::int64_t>(s.stats.decisions) < s.options.steps)) {
    const Pose goal = s.decide(lock);
    if (s.goal_writer) s.publish_goal(goal);
    // Wait for the goal: the odometry within tolerance, or the timeout.
    const auto sent = Clock::now();
    bool reached = false;
    while (!stop.load()) {
      const double d = std::hypot(s.odom->x_m - goal.x_m, s.odom->y_m - goal.y_m);
      if (d <= s.ros2.goal_tolerance_m()) {
        reached = true;
        break;
      }
      if (Clock::now() - sent >= timeout) break;
      if (s.twist_writer) {
        // Straight towards the goal in the robot's frame, slowing over the last 10 cm.
        const double speed = s.ros2.cmd_vel_speed_mps() * std::min(1.0, d / 0.1);
        const double ux = (goal.x_m - s.odom->x_m) / d, uy = (goal.y_m - s.odom->y_m) / d;
        const double c = std::cos(s.odom->theta_rad), sn = std::sin(s.odom->theta_rad);
        s.publish_twist(speed * (c * ux + sn * uy), speed * (-sn * ux + c * uy));
      }
      s.woken.wait_for(lock, std::chrono::milliseconds(s.twist_writer ? 10 : 100));
    }
    if (s.twist_writer) s.publish_twist(0.0, 0.0);
    const auto arrived = Clock::now();
    if (reached) {
      ++s.stats.goals_reached;
    } else if (!stop.load()) {
      ++s.stats.goals_timed_out;
      std::fprintf(stderr, "mapless-agent %d: goal %llu not reached within %d ms; deciding from where the robot is\n",
                   s.options.robot_id, static_cast<unsigned long long>(s.stats.decisions), s.ros2.goal_timeout_ms());
    }
    if (s.options.steps > 0 && static_cast<std::int64_t>(s.stats.decisions) >= s.options.steps) break;
    // The next decision takes a scan from after the move.
    while (!stop.load() && !(s.scan_at && *s.scan_at > arrived)) s.woken.wait_for(lock, std::chrono::milliseconds(50));
  }
  return Status::ok();
}

}  // namespace mapless::dds
