#include "mapless/dds/qos.hpp"

namespace mapless::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

template <class Qos>
void apply(Qos& q, TopicKind kind) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 8;
  switch (kind) {
    case TopicKind::kTrajectory:
      q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      q.history().depth = 1;
      break;
    case TopicKind::kMapUpdates:
      // As the trajectories they go with; their samples run from 1.5 to 41 KB: buffers of the
      // size each sample needs, not of the largest a sample may be.
      q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      q.history().depth = 1;
      q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
      break;
    case TopicKind::kRollout:
      q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      break;
    case TopicKind::kPolicy:
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().depth = 1;
      break;
    case TopicKind::kSummary:
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().depth = 64;
      break;
    case TopicKind::kLinks:
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().depth = 1;
      break;
    default:
      break;
  }
}

// Fast DDS keeps at most 10 instances (keys) per writer and reader by default: the 11th
// environment's summaries (keyed by env) or poses would block the writer and be refused by the
// reader. Instances are not limited (0 in Fast DDS 2.9); each keeps its history's depth (rollouts,
// kept whole, the default 400 each). Called once the depth is final.
template <class Qos>
Qos with_limits(Qos q) {
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples = 0;
  q.resource_limits().max_samples_per_instance =
      q.history().kind == fdds::KEEP_ALL_HISTORY_QOS ? 400 : q.history().depth;
  return q;
}

}  // namespace

const char* topic_name(TopicKind kind) {
  switch (kind) {
    case TopicKind::kScan:
      return "mapless/scan";
    case TopicKind::kPose:
      return "mapless/pose";
    case TopicKind::kAction:
      return "mapless/action";
    case TopicKind::kTrajectory:
      return "mapless/trajectory";
    case TopicKind::kRollout:
      return "mapless/rollout";
    case TopicKind::kPolicy:
      return "mapless/policy";
    case TopicKind::kSummary:
      return "mapless/episode_summary";
    case TopicKind::kLinks:
      return "mapless/links";
    case TopicKind::kMapUpdates:
      return "mapless/map_updates";
  }
  return "mapless/unknown";
}

bool per_robot(TopicKind kind) {
  return kind == TopicKind::kTrajectory || kind == TopicKind::kAction || kind == TopicKind::kRollout ||
         kind == TopicKind::kLinks || kind == TopicKind::kScan || kind == TopicKind::kMapUpdates;
}

std::string topic_name(TopicKind kind, int robot) {
  if (!per_robot(kind)) return topic_name(kind);
  return std::string(topic_name(kind)) + "/" + std::to_string(robot);
}

bool lockstep(TopicKind kind) {
  return kind == TopicKind::kScan || kind == TopicKind::kPose || kind == TopicKind::kAction;
}

fdds::DataWriterQos writer_qos(TopicKind kind) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  apply(q, kind);
  if (lockstep(kind)) {
    // Fast DDS's defaults wake the participant's event thread for nearly every write of a reliable
    // keep-last writer: a heartbeat rides on each write once the history has moved past the last
    // acknowledged sample, each answered by an ACKNACK after 5 ms, and a zero NACK suppression
    // restarts a timer per write. At hundreds to thousands of writes a second that was a context
    // switch and a message per write. Heartbeats every 50 ms instead still repair a lost sample
    // within 50 ms; 10 ms of NACK suppression only ignores NACKs for what was sent within 10 ms.
    auto& reliable = q.reliable_writer_qos();
    reliable.disable_heartbeat_piggyback = true;
    reliable.times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kLockstepHeartbeatMs * 1000000u);
    reliable.times.nackSupressionDuration = eprosima::fastrtps::Duration_t(0, kLockstepNackSuppressionMs * 1000000u);
  }
  if (kind == TopicKind::kSummary || kind == TopicKind::kLinks) {
    // Rare samples that end a run: readers that acknowledge only on a heartbeat (Cyclone DDS, say)
    // must be asked well within the simulator's 2 s wait for the last summary, not after the
    // default 3 s.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100 * 1000000u);
  }
  return with_limits(q);
}

fdds::DataReaderQos reader_qos(TopicKind kind) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  apply(q, kind);
  // A reader busy elsewhere must not lose a trajectory to the sender's next one: the writer keeps
  // one, the reader a few per sender.
  if (kind == TopicKind::kTrajectory || kind == TopicKind::kMapUpdates) q.history().depth = 16;
  // The writer keeps the last update for late joiners; the reader keeps several, so that a burst of
  // other samples on the robot's key (a bad publisher) cannot push the real update out unread.
  if (kind == TopicKind::kPolicy) q.history().depth = 8;
  return with_limits(q);
}

}  // namespace mapless::dds
