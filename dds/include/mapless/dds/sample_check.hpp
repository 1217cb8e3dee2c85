#pragma once
// Checks of received DDS samples against what the experiment allows, and the count of the ones a
// process drops. A process never acts on a sample that fails a check: it drops it, counts it by
// topic and fault, logs the first of each kind, and keeps running.

#include <array>
#include <cstdint>
#include <string>

#include "mapless_config.pb.h"
#include "mapless_dds.h"

namespace mapless::dds {

/// Why a received sample was dropped.
enum class SampleFault : std::uint8_t {
  kNone = 0,
  kNonFinite,     // NaN or infinite range, coordinate, reward, weight or state value
  kEnvId,         // env_id outside [0, envs)
  kRobotId,       // robot_id outside [0, robots), or a robot that is not served here
  kStale,         // an episode, tick or policy version older than the current one
  kFuture,        // a tick or episode too far ahead to be real
  kSize,          // a length the experiment does not allow (trajectory, network shape)
  kInconsistent,  // lengths inside one sample that disagree (rollouts)
  kValue,         // a value outside its domain (an action that is no move)
  kSession,       // from another simulator session than the one followed, and not a start of one
  kCount
};

/// A short name of `f` for logs ("non-finite value", "robot id out of range", ...).
const char* to_string(SampleFault f);

/// The topics whose samples are checked.
enum class SampleTopic : std::uint8_t {
  kScan = 0,
  kPose,
  kTrajectory,
  kAction,
  kFeedback,
  kPolicy,
  kRollout,
  kLinks,
  kSummary,
  kMapUpdates,
  kCount
};

/// The topic's DDS name part ("scan", "pose", ...).
const char* to_string(SampleTopic t);

/// What the experiment allows; built once per process.
struct SampleLimits {
  int robots = 1;
  int envs = 1;
  /// Numbers in a trajectory vector: 2 x exploration.trajectory_points.
  int trajectory_values = 0;
  /// The memory of what was seen a trajectory carries (limit_seen): its sectors (0: the experiment
  /// keeps none, so none may come; -1: any consistent one), at most this many viewpoints and
  /// openings.
  int seen_sectors = -1;
  int seen_viewpoints = mapless::msg::kMaxSeenViewpoints;
  int seen_openings = mapless::msg::kMaxSeenOpenings;
  /// Ticks of an episode: a later tick cannot be real (world.max_episode_steps).
  std::uint64_t max_tick = 1u << 20;
  /// Episode numbers further than this ahead of the receiver's are refused. Episodes of one env
  /// are not numbered consecutively (the simulator numbers them across envs), so only a gap no
  /// run makes is refused.
  std::uint32_t max_episodes_ahead = 1u << 24;
};

/// Sets the limits of the memory of what was seen from the experiment's exploration.seen.
void limit_seen(SampleLimits& l, const config::ExplorationConfig& exploration);

/// Checks of each sample kind; kNone means the sample may be used. They look only at the sample
/// and the limits (a tick beyond max_tick is kFuture); what the receiver knows of time (the
/// current tick) is checked by it with check_time().
SampleFault check(const mapless::msg::LaserScan& s, const SampleLimits& l);
SampleFault check(const mapless::msg::Pose& s, const SampleLimits& l);
/// A trajectory: its length the experiment's; its memory of what was seen there when the
/// experiment keeps one and absent otherwise (kInconsistent), with the experiment's sectors and
/// within its counts (kSize), one range per viewpoint and sector (kInconsistent).
SampleFault check(const mapless::msg::Trajectory& s, const SampleLimits& l);
SampleFault check(const mapless::msg::Action& s, const SampleLimits& l);
/// A frontier robot's map updates: at most `scans` scans (kSize), each of a tick no later than the
/// sample's and after the one before (kInconsistent), ranges finite (kNonFinite) and not negative
/// (kValue), positions finite; a keyframe of `grid_cells` cells (kSize) in one byte per 4 cells
/// (kInconsistent), no cell of state 3 (kValue).
SampleFault check(const mapless::msg::MapUpdates& s, const SampleLimits& l, int scans, std::uint32_t grid_cells);
SampleFault check(const mapless::msg::StepFeedback& s, const SampleLimits& l);
/// Link figures: both robots in range and distinct, let_through <= decided, arrived <= sent.
SampleFault check(const mapless::msg::LinkStats& s, const SampleLimits& l);
/// An episode summary: env in range, one path length (finite) and one missed-deadline count per robot.
SampleFault check(const mapless::msg::EpisodeSummary& s, const SampleLimits& l);
/// A policy update for one of the robots, with the shape `sizes` it must have (empty: any).
SampleFault check(const mapless::msg::PolicyUpdate& s, const SampleLimits& l, const std::vector<int>& sizes,
                  std::size_t core_params = 0, std::size_t points_params = 0);
/// A rollout of `steps` transitions of states of `state_size` numbers.
SampleFault check(const mapless::msg::Rollout& s, const SampleLimits& l, int state_size, int steps, int core_hidden = 0);

/// A batch of one robot's samples (idl/mapless_dds.idl): 1 to kBatchEnvs elements, each of the
/// batch's robot (kRobotId), of an env within the batch's part and the experiment (kEnvId), no env
/// twice (kInconsistent). The elements are checked one by one by the receiver, with the checks
/// above: a bad element is dropped alone, a bad batch whole. A scan batch holds up to kBatchEnvs
/// scans and up to kBatchEnvs step feedbacks, each sequence checked so, one of them not empty.
SampleFault check(const mapless::msg::LaserScanBatch& s, const SampleLimits& l);
SampleFault check(const mapless::msg::ActionBatch& s, const SampleLimits& l);
SampleFault check(const mapless::msg::TrajectoryBatch& s, const SampleLimits& l);

/// The batch part that holds environment `env`, and the number of parts for `envs` environments.
inline int batch_part(int env) { return env / mapless::msg::kBatchEnvs; }
inline int batch_parts(int envs) { return (envs + mapless::msg::kBatchEnvs - 1) / mapless::msg::kBatchEnvs; }

/// Where the current tick of the receiver puts a sample's (episode, tick): kStale when older,
/// kFuture when the tick is beyond max_tick or the episode more than max_episodes_ahead on.
SampleFault check_time(std::uint32_t episode, std::uint64_t tick, std::uint32_t now_episode, std::uint64_t now_tick,
                       const SampleLimits& l);

/// Counts dropped samples by topic and fault; logs the first of each kind to stderr with `who`.
class SampleRejects {
 public:
  explicit SampleRejects(std::string who) : who_(std::move(who)) {}

  /// Counts one dropped sample (f != kNone) and logs it if it is the first of its kind; returns
  /// true when f is kNone (the sample may be used), so that `if (!rejects.ok(t, check(s)))` drops.
  bool ok(SampleTopic t, SampleFault f, const std::string& detail = "");
  /// For a topic of one robot's (mapless/trajectory/<k>, ...): true when the sample's robot id is
  /// the topic's, else counts and logs a kRobotId fault naming both.
  bool on_own_topic(SampleTopic t, int robot_id, int topic_robot);
  std::uint64_t count(SampleTopic t, SampleFault f) const;
  std::uint64_t total() const;
  /// "trajectory/non-finite value: 3, action/stale: 1" (empty when none was dropped).
  std::string summary() const;

 private:
  std::string who_;
  std::array<std::array<std::uint64_t, static_cast<size_t>(SampleFault::kCount)>,
             static_cast<size_t>(SampleTopic::kCount)>
      counts_{};
};

}  // namespace mapless::dds
