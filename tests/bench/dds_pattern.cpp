// The middleware's own limit for mapless's lockstep: Fast DDS alone, no mapless code on the path.
// One "simulator" process and N "agent" processes exchange samples of mapless's types (so of its
// sizes) in its pattern and with its QoS: each tick the simulator writes one scan per robot (a
// topic per robot), each agent answers its scan with its trajectory (best effort, read by the N - 1
// others), and, once it has the others' trajectories of that tick, with its action; the simulator
// opens the next tick when it has every action. Samples are handled in the readers' listeners, on
// Fast DDS's receive threads, as mapless does. Nothing else happens: no world, no policy.
//
//   mapless_dds_pattern sim   --agents N [--envs E] --ticks T --domain D --profile P
//   mapless_dds_pattern agent --agents N [--envs E] --id K    --domain D --profile P
//
// With E environments each sample is a batch of E elements (E <= 64: one part), as mapless sends.
//
// P is a transport profile as mapless takes it: shm, udp_loopback (deploy/profiles/, or the folder
// MAPLESS_PROFILES names) or FILE.xml:PROFILE.
//
// The simulator's last lines have the form mapless-sim prints (`mapless bench dds --raw` reads them):
//   pattern-sim: ticking from A s to B s
//   pattern-sim: T ticks, X ticks/s, tick latency p50 Y us, p99 Z us
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mapless_ddsPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Args {
  std::string role, profile_file, profile;
  int agents = 1, id = 0, domain = 0, envs = 1;
  long ticks = 1000;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "mapless_dds_pattern: %s\nusage: mapless_dds_pattern sim|agent --agents N [--envs E] [--id K] [--ticks "
               "T] --domain D "
               "--profile shm|udp_loopback|FILE.xml:PROFILE\n",
               why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) usage("the role is missing");
  a.role = argv[1];
  if (a.role != "sim" && a.role != "agent") usage("the role must be sim or agent");
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    const bool number = !v.empty() && *end == '\0';
    if (k == "--agents" && number && n >= 1 && n <= 16)
      a.agents = static_cast<int>(n);
    else if (k == "--id" && number && n >= 0 && n < 16)
      a.id = static_cast<int>(n);
    else if (k == "--envs" && number && n >= 1 && n <= mapless::msg::kBatchEnvs)
      a.envs = static_cast<int>(n);
    else if (k == "--ticks" && number && n >= 1)
      a.ticks = n;
    else if (k == "--domain" && number && n >= 0 && n <= 232)
      a.domain = static_cast<int>(n);
    else if (k == "--profile")
      a.profile = v;
    else
      usage(("bad option " + k + " " + v).c_str());
  }
  if (a.profile == "shm" || a.profile == "udp_loopback") {
    const char* dir = std::getenv("MAPLESS_PROFILES");
    a.profile_file = std::string(dir != nullptr ? dir : MAPLESS_DEFAULT_PROFILE_DIR) + "/" + a.profile + ".xml";
    a.profile = "mapless_" + a.profile;
  } else if (const auto colon = a.profile.rfind(':'); colon != std::string::npos && colon > 0) {
    a.profile_file = a.profile.substr(0, colon);
    a.profile = a.profile.substr(colon + 1);
  }
  if (a.profile_file.empty() || a.profile.empty()) usage("--profile must be shm, udp_loopback or FILE.xml:PROFILE");
  if (a.id >= a.agents) usage("--id must be below --agents");
  return a;
}

// mapless's QoS (dds/src/qos.cpp), written out: reliable keep-last 8 for the lockstep, with its
// heartbeat and NACK settings; trajectories best effort, 1 kept by the writer and 16 by a reader.
fdds::DataWriterQos lockstep_writer() {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 8;
  q.reliable_writer_qos().disable_heartbeat_piggyback = true;
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50 * 1000000u);
  q.reliable_writer_qos().times.nackSupressionDuration = eprosima::fastrtps::Duration_t(0, 10 * 1000000u);
  return q;
}
fdds::DataReaderQos lockstep_reader() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 8;
  return q;
}
fdds::DataWriterQos trajectory_writer() {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  return q;
}
fdds::DataReaderQos trajectory_reader() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 16;
  return q;
}

// One participant with a publisher and a subscriber, from the profile; deleted with its entities.
struct Node {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;

  Node(const Args& a, const char* name) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    if (f->load_XML_profiles_file(a.profile_file) != kOk) throw std::runtime_error("cannot load " + a.profile_file);
    fdds::DomainParticipantQos qos;
    if (f->get_participant_qos_from_profile(a.profile, qos) != kOk)
      throw std::runtime_error("no participant profile " + a.profile + " in " + a.profile_file);
    qos.name(name);
    participant = f->create_participant(static_cast<fdds::DomainId_t>(a.domain), qos);
    if (participant == nullptr) throw std::runtime_error("create_participant failed");
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (pub == nullptr || sub == nullptr) throw std::runtime_error("create_publisher/subscriber failed");
  }
  ~Node() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  template <class PubSub>
  fdds::Topic* topic(const std::string& name) {
    fdds::TypeSupport type(new PubSub());
    type.register_type(participant);
    fdds::Topic* t = participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("create_topic " + name + " failed");
    return t;
  }
};

std::string topic(const char* kind, int robot) { return std::string("pattern/") + kind + "/" + std::to_string(robot); }

struct Sim : fdds::DataReaderListener {
  Args args;
  Node node;
  std::vector<fdds::DataWriter*> scan_writers;
  std::vector<fdds::DataReader*> action_readers;
  std::mutex mutex;
  std::condition_variable woken;
  mapless::msg::LaserScanBatch scan;
  mapless::msg::ActionBatch action;
  std::uint64_t tick = 0;
  int got = 0;
  std::vector<bool> have;  // per robot: its action of the open tick is in
  bool done = false;
  Clock::time_point t0, tick_start, last_end;
  std::vector<float> tick_us;

  explicit Sim(const Args& a) : args(a), node(a, "pattern-sim") {
    for (int r = 0; r < a.agents; ++r) {
      scan_writers.push_back(node.pub->create_datawriter(
          node.topic<mapless::msg::LaserScanBatchPubSubType>(topic("scan", r)), lockstep_writer()));
      action_readers.push_back(node.sub->create_datareader(
          node.topic<mapless::msg::ActionBatchPubSubType>(topic("action", r)), lockstep_reader(), this));
      if (scan_writers.back() == nullptr || action_readers.back() == nullptr) throw std::runtime_error("entities");
    }
    tick_us.reserve(static_cast<size_t>(a.ticks));
    have.assign(static_cast<size_t>(a.agents), false);
    scan.scans().resize(static_cast<size_t>(a.envs));
    for (int e = 0; e < a.envs; ++e) scan.scans()[static_cast<size_t>(e)].env_id(static_cast<std::uint16_t>(e));
  }

  // Under `mutex`.
  void open_tick(bool again = false) {
    if (!again) {
      tick_start = Clock::now();
      got = 0;
      std::fill(have.begin(), have.end(), false);
    }
    for (int r = 0; r < args.agents; ++r) {
      scan.robot_id(static_cast<std::uint16_t>(r));
      for (auto& e : scan.scans()) {
        e.robot_id(static_cast<std::uint16_t>(r));
        e.tick(tick);
      }
      scan_writers[static_cast<size_t>(r)]->write(&scan);
    }
  }

  void on_data_available(fdds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex);
    fdds::SampleInfo info;
    while (reader->take_next_sample(&action, &info) == kOk) {
      if (!info.valid_data || done || action.actions().empty() || action.actions()[0].tick() != tick ||
          action.robot_id() >= have.size() || have[action.robot_id()])
        continue;
      have[action.robot_id()] = true;
      if (++got < args.agents) continue;
      last_end = Clock::now();
      tick_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(last_end - tick_start).count()));
      if (static_cast<long>(++tick) >= args.ticks) {
        done = true;
        woken.notify_all();
      } else {
        open_tick();
      }
    }
  }

  int run() {
    const auto until = Clock::now() + std::chrono::seconds(30);
    for (;;) {
      int matched = 0;
      for (int r = 0; r < args.agents; ++r) {
        fdds::PublicationMatchedStatus p;
        fdds::SubscriptionMatchedStatus s;
        scan_writers[static_cast<size_t>(r)]->get_publication_matched_status(p);
        action_readers[static_cast<size_t>(r)]->get_subscription_matched_status(s);
        matched += p.current_count >= 1 && s.current_count >= 1;
      }
      if (matched == args.agents) break;
      if (g_stop.load() || Clock::now() > until) {
        std::fprintf(stderr, "pattern-sim: the agents did not match within 30 s\n");
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    // The agents' trajectory readers and writers match each other on their own; a moment for it.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::unique_lock<std::mutex> lock(mutex);
    t0 = last_end = Clock::now();
    open_tick();
    // A lost sample would stall the pattern: resend the scans of a tick that waits for 100 ms.
    while (!done && !g_stop.load()) {
      if (woken.wait_for(lock, std::chrono::milliseconds(100)) == std::cv_status::timeout && !done &&
          Clock::now() - tick_start > std::chrono::milliseconds(100)) {
        open_tick(true);
      }
    }
    if (!done) return 1;
    std::vector<float> sorted = tick_us;
    std::sort(sorted.begin(), sorted.end());
    const double span = std::chrono::duration<double>(last_end - t0).count();
    double sum_us = 0;
    for (float v : tick_us) sum_us += v;
    const auto at = [&](double q) {
      return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * static_cast<double>(sorted.size())))];
    };
    const auto s = [](Clock::time_point t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); };
    std::printf("pattern-sim: ticking from %.6f s to %.6f s\n", s(t0), s(last_end));
    std::printf("pattern-sim: %ld ticks, %.1f ticks/s, tick latency p50 %.1f us, p99 %.1f us\n", args.ticks,
                static_cast<double>(tick_us.size()) / (sum_us * 1e-6), at(0.5), at(0.99));
    std::fprintf(stderr, "pattern-sim: %.3f s of wall time\n", span);
    return 0;
  }
};

struct Agent {
  // A listener per reader that forwards to the agent with what it reads.
  struct Forward : fdds::DataReaderListener {
    Forward(Agent* a, int f) : agent(a), from(f) {}
    Agent* agent;
    int from;  // -1: the scan reader; else the sender of the trajectories
    void on_data_available(fdds::DataReader* reader) override { agent->on_data(from, reader); }
  };

  Args args;
  std::deque<Forward> listeners;
  Node node;
  fdds::DataReader* scan_reader;
  fdds::DataWriter* trajectory_writer_ = nullptr;
  fdds::DataWriter* action_writer;
  std::vector<fdds::DataReader*> trajectory_readers;
  std::mutex mutex;
  mapless::msg::LaserScanBatch scan;
  mapless::msg::TrajectoryBatch trajectory;
  mapless::msg::ActionBatch action;
  bool awaiting = false;
  std::uint64_t tick = 0;
  std::vector<std::uint64_t> heard;  // per sender: 1 + the newest tick received
  Clock::time_point began;

  explicit Agent(const Args& a) : args(a), node(a, "pattern-agent"), heard(static_cast<size_t>(a.agents), 0) {
    scan_reader = node.sub->create_datareader(node.topic<mapless::msg::LaserScanBatchPubSubType>(topic("scan", a.id)),
                                              lockstep_reader(), &listeners.emplace_back(this, -1));
    action_writer = node.pub->create_datawriter(node.topic<mapless::msg::ActionBatchPubSubType>(topic("action", a.id)),
                                                lockstep_writer());
    if (a.agents > 1) {
      trajectory_writer_ = node.pub->create_datawriter(
          node.topic<mapless::msg::TrajectoryBatchPubSubType>(topic("trajectory", a.id)), trajectory_writer());
      for (int j = 0; j < a.agents; ++j) {
        if (j == a.id) continue;
        trajectory_readers.push_back(
            node.sub->create_datareader(node.topic<mapless::msg::TrajectoryBatchPubSubType>(topic("trajectory", j)),
                                        trajectory_reader(), &listeners.emplace_back(this, j)));
      }
    }
    trajectory.robot_id(static_cast<std::uint16_t>(a.id));
    trajectory.trajectories().resize(static_cast<size_t>(a.envs));
    action.robot_id(static_cast<std::uint16_t>(a.id));
    action.actions().resize(static_cast<size_t>(a.envs));
    for (int e = 0; e < a.envs; ++e) {
      auto& t = trajectory.trajectories()[static_cast<size_t>(e)];
      t.env_id(static_cast<std::uint16_t>(e));
      t.robot_id(static_cast<std::uint16_t>(a.id));
      t.values_m().assign(100, 0.0f);
      action.actions()[static_cast<size_t>(e)].env_id(static_cast<std::uint16_t>(e));
      action.actions()[static_cast<size_t>(e)].robot_id(static_cast<std::uint16_t>(a.id));
    }
  }

  // Under `mutex`: acts when the others' trajectories of the open tick are in (or after 20 ms).
  void maybe_act(bool timed_out) {
    if (!awaiting) return;
    bool all = true;
    for (int j = 0; j < args.agents; ++j) all = all && (j == args.id || heard[static_cast<size_t>(j)] > tick);
    if (!all && !timed_out) return;
    for (auto& e : action.actions()) e.tick(tick);
    action_writer->write(&action);
    awaiting = false;
  }

  void on_data(int from, fdds::DataReader* reader) {
    std::lock_guard<std::mutex> lock(mutex);
    fdds::SampleInfo info;
    if (from < 0) {
      while (reader->take_next_sample(&scan, &info) == kOk) {
        if (!info.valid_data) continue;
        // A resent scan of the tick already answered is answered again (the action may be lost).
        if (scan.scans().empty()) continue;
        tick = scan.scans()[0].tick();
        awaiting = true;
        began = Clock::now();
        if (trajectory_writer_ != nullptr) {
          for (auto& t : trajectory.trajectories()) {
            t.tick(tick);
            t.seq(t.seq() + 1);
          }
          trajectory_writer_->write(&trajectory);
        }
      }
    } else {
      while (reader->take_next_sample(&trajectory_in, &info) == kOk) {
        if (info.valid_data && !trajectory_in.trajectories().empty())
          heard[static_cast<size_t>(from)] =
              std::max(heard[static_cast<size_t>(from)], trajectory_in.trajectories()[0].tick() + 1);
      }
    }
    maybe_act(false);
  }
  mapless::msg::TrajectoryBatch trajectory_in;

  int run() {
    while (!g_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::lock_guard<std::mutex> lock(mutex);
      if (awaiting && Clock::now() - began > std::chrono::milliseconds(20)) maybe_act(true);
    }
    return 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  try {
    if (args.role == "sim") {
      Sim sim(args);
      return sim.run();
    }
    Agent agent(args);
    return agent.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mapless_dds_pattern %s: %s\n", args.role.c_str(), e.what());
    return 1;
  }
}
