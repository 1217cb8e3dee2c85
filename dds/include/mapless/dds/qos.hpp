#pragma once
// The QoS of every mapless topic, in one place (the QoS table of docs/distributed.md explains each choice).

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <string>

namespace mapless::dds {

/// The kinds of topic mapless publishes.
enum class TopicKind { kScan, kPose, kAction, kTrajectory, kRollout, kPolicy, kSummary, kLinks, kMapUpdates };

/// Topic name of each kind ("mapless/scan", ...).
const char* topic_name(TopicKind kind);

/// The topics a robot publishes (trajectories, actions, rollouts) are one per robot
/// ("mapless/trajectory/3"), so that DDS Security permissions can say which robot may write which,
/// and a receiver knows whose samples a reader gets; the other kinds ignore `robot`.
std::string topic_name(TopicKind kind, int robot);
/// True for the kinds that have a topic per robot.
bool per_robot(TopicKind kind);
/// True for the topics of the simulator's tick: scans (with the step feedback), poses, actions.
bool lockstep(TopicKind kind);

/// Heartbeat period of the lockstep topics' writers (ms): the longest a lost sample waits for repair.
inline constexpr unsigned kLockstepHeartbeatMs = 50;
/// How long the lockstep writers ignore a NACK for a sample just sent (ms).
inline constexpr unsigned kLockstepNackSuppressionMs = 10;

/// Writer and reader QoS of each kind:
/// - scans (with the step feedback), poses, actions: reliable, volatile, keep-last 8 per key (the lockstep must not
///   lose a tick, and a late reader gains nothing from old ticks);
/// - trajectories: best-effort, writer keep-last 1 (a lost one is not resent: that is the
///   experiment), reader keep-last 16 per sender (an unread one is not overwritten by the next);
/// - rollouts: reliable, keep-all (no update may be lost);
/// - policy updates: reliable, transient-local, keep-last 1 (a late or restarted agent gets the latest);
/// - episode summaries: reliable, transient-local, keep-last 64;
/// - link figures: reliable, transient-local, keep-last 1 per link (an observer wants the latest).
/// The lockstep topics (scans, poses, actions) also heartbeat every
/// kLockstepHeartbeatMs instead of on nearly every write, and suppress NACKs for
/// kLockstepNackSuppressionMs after a send (see qos.cpp: each default wakes the event thread per write).
eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind);

}  // namespace mapless::dds
