// mapless_inject (test only): a participant that publishes malformed and out-of-range samples on
// every mapless topic, for the bad-sample test. Each round sends one sample of each bad kind, for
// every robot; runs until --seconds pass or a signal.
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>
#include <type_traits>

#include "mapless/dds/process.hpp"
#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace {

namespace gen = mapless::msg;
using namespace mapless::dds;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::uint16_t kBadId = 999;
constexpr std::uint32_t kFarEpisode = 1'000'000'000u;
constexpr std::uint64_t kFarTick = 1'000'000'000'000ull;  // beyond any episode's length

}  // namespace

int main(int argc, char** argv) {
  using namespace mapless;
  CLI::App cli("Test only: publishes malformed and out-of-range samples on every mapless topic, or spies on them.",
               "mapless_inject");
  ProcessArgs process;
  add_process_options(cli, process);
  int seconds = 30, period_ms = 20, as_robot_arg = -1;
  std::string name = "mapless-inject", topics;
  bool spy = false;
  cli.add_option("--seconds", seconds, "how long to run, in s")->check(integer_in(1, 3600))->capture_default_str();
  cli.add_option("--period-ms", period_ms, "time between rounds, in ms")
      ->check(integer_in(1, 10000))
      ->capture_default_str();
  cli.add_option("--name", name, "participant name (picks the DDS Security identity)")->capture_default_str();
  cli.add_option("--topics", topics, "topics to send on (or, with --spy, to read: trajectory or scan)");
  cli.add_flag("--spy", spy, "read instead of writing, and count what was read");
  cli.add_option("--as-robot", as_robot_arg, "only robot K's per-robot topics (-1: every robot's)")
      ->check(integer_in(-1, 1023));
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
  auto common = read_process_options(process);
  if (!common.ok()) {
    std::cerr << "mapless_inject: " << common.status().message() << "\n";
    return 2;
  }
  try {
    // The participant's name picks its DDS Security identity (<name>.cert.pem).
    Participant p(common->domain_id, common->profile, name);
    const auto& stop = install_stop_handler();
    const int robots = common->experiment.config.world().num_robots();
    // Per-robot topics: every robot's, or --as-robot K's only (an identity that may touch only its
    // own robot's topics).
    if (as_robot_arg >= robots) {
      std::cerr << "mapless_inject: --as-robot " << as_robot_arg << ": outside [-1, " << robots - 1 << "]\n";
      return 2;
    }
    const int as_robot = as_robot_arg;
    if (spy) {
      // Spy: counts the real samples it can read (not the bad ones of an injector beside it) on
      // the trajectory topics (default) or, with --topics scan, the scan topics.
      SampleLimits limits;
      limits.robots = robots;
      limits.trajectory_values = 2 * common->experiment.config.exploration().trajectory_points();
      limits.max_tick = static_cast<std::uint64_t>(common->experiment.config.world().max_episode_steps());
      const std::string what = (topics.empty() ? std::string("trajectory") : topics);
      if (what != "trajectory" && what != "scan") {
        std::cerr << "mapless_inject: --spy reads --topics trajectory or scan, not " << what << "\n";
        return 2;
      }
      const TopicKind kind = what == "scan" ? TopicKind::kScan : TopicKind::kTrajectory;
      std::vector<std::pair<int, fdds::DataReader*>> readers;
      for (int r = 0; r < robots; ++r) {
        if (as_robot >= 0 && r != as_robot) continue;
        fdds::DataReader* reader =
            kind == TopicKind::kScan
                ? p.reader(p.topic<gen::LaserScanBatchPubSubType>(topic_name(kind, r)), reader_qos(kind))
                : p.reader(p.topic<gen::TrajectoryBatchPubSubType>(topic_name(kind, r)), reader_qos(kind));
        readers.emplace_back(r, reader);
      }
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
      long n = 0;
      gen::TrajectoryBatch t;
      gen::LaserScanBatch scan;
      fdds::SampleInfo info;
      // Counts the samples of robot r's reader that are real: valid, well-formed, robot r's (one
      // per environment of a batch).
      auto drain = [&](auto& batch, const auto& elements, fdds::DataReader* reader, int r) {
        while (reader->take_next_sample(&batch, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data || check(batch, limits) != SampleFault::kNone || batch.robot_id() != r) continue;
          for (const auto& e : elements(batch)) n += check(e, limits) == SampleFault::kNone ? 1 : 0;
        }
      };
      while (!stop.load() && std::chrono::steady_clock::now() < until) {
        for (const auto& [r, reader] : readers) {
          if (kind == TopicKind::kScan) {
            drain(
                scan, [](const gen::LaserScanBatch& b) -> const auto& { return b.scans(); }, reader, r);
          } else {
            drain(
                t, [](const gen::TrajectoryBatch& b) -> const auto& { return b.trajectories(); }, reader, r);
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      std::cout << "mapless_inject: received " << n << (kind == TopicKind::kScan ? " scans" : " trajectories")
                << std::endl;
      return 0;
    }
    // Writers on the chosen topics only (--topics scan,policy,...; all by default).
    const std::string only =
        (topics.empty() ? std::string("scan,pose,trajectory,action,feedback,policy,rollout,links,summary") : topics);
    auto wants = [&](const char* t) {
      return ("," + only + ",").find(std::string(",") + t + ",") != std::string::npos;
    };
    using Writers = std::vector<fdds::DataWriter*>;
    auto make = [&](auto pubsub, TopicKind kind, const char* t) -> Writers {
      Writers out(static_cast<size_t>(robots), nullptr);
      if (!wants(t)) return out;
      if (!per_robot(kind)) {
        out.assign(static_cast<size_t>(robots),
                   p.writer(p.topic<decltype(pubsub)>(topic_name(kind)), writer_qos(kind)));
        return out;
      }
      for (int r = 0; r < robots; ++r) {
        if (as_robot >= 0 && r != as_robot) continue;
        out[static_cast<size_t>(r)] = p.writer(p.topic<decltype(pubsub)>(topic_name(kind, r)), writer_qos(kind));
      }
      return out;
    };
    // The step feedback travels in the scan batches ("feedback": batches of feedback alone), on
    // the same writers: a participant has one topic of a name.
    const Writers scan_topic =
        make(gen::LaserScanBatchPubSubType{}, TopicKind::kScan, wants("scan") ? "scan" : "feedback");
    const Writers none(static_cast<size_t>(robots), nullptr);
    const Writers& scan = wants("scan") ? scan_topic : none;
    const Writers& feedback = wants("feedback") ? scan_topic : none;
    const Writers pose = make(gen::PosePubSubType{}, TopicKind::kPose, "pose");
    const Writers traj = make(gen::TrajectoryBatchPubSubType{}, TopicKind::kTrajectory, "trajectory");
    const Writers action = make(gen::ActionBatchPubSubType{}, TopicKind::kAction, "action");
    const Writers policy = make(gen::PolicyUpdatePubSubType{}, TopicKind::kPolicy, "policy");
    const Writers rollout = make(gen::RolloutPubSubType{}, TopicKind::kRollout, "rollout");
    const Writers links = make(gen::LinkStatsPubSubType{}, TopicKind::kLinks, "links");
    const Writers summary = make(gen::EpisodeSummaryPubSubType{}, TopicKind::kSummary, "summary");
    int round_robot = 0;  // the robot whose topics this round's samples go to
    auto write_sample = [&](const Writers& w, auto& sample) {
      if (auto* x = w[static_cast<size_t>(round_robot)]) x->write(&sample);
    };
    // The lockstep's samples travel in batches (one per robot and tick): a bad element goes in a
    // batch of its own, of the element's robot, so that the element's check is what refuses it.
    gen::LaserScanBatch scan_batch;
    gen::TrajectoryBatch traj_batch;
    gen::ActionBatch action_batch;
    gen::LaserScanBatch feedback_batch;
    auto write = [&](const Writers& w, const auto& sample) {
      using T = std::decay_t<decltype(sample)>;
      if constexpr (std::is_same_v<T, gen::LaserScan>) {
        scan_batch.robot_id(sample.robot_id());
        scan_batch.scans({sample});
        write_sample(w, scan_batch);
      } else if constexpr (std::is_same_v<T, gen::Trajectory>) {
        traj_batch.robot_id(sample.robot_id());
        traj_batch.trajectories({sample});
        write_sample(w, traj_batch);
      } else if constexpr (std::is_same_v<T, gen::Action>) {
        action_batch.robot_id(sample.robot_id());
        action_batch.actions({sample});
        write_sample(w, action_batch);
      } else if constexpr (std::is_same_v<T, gen::StepFeedback>) {
        feedback_batch.robot_id(sample.robot_id());
        feedback_batch.feedback({sample});
        write_sample(w, feedback_batch);
      } else {
        auto copy = sample;
        write_sample(w, copy);
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    const int values = 2 * common->experiment.config.exploration().trajectory_points();
    long rounds = 0;
    while (!stop.load() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(seconds)) {
      for (int r = 0; r < robots; ++r) {
        round_robot = r;
        const auto robot = static_cast<std::uint16_t>(r);
        gen::LaserScan s;
        s.robot_id(robot);
        s.ranges_m().fill(1.0f);
        s.ranges_m()[7] = kNaN;
        write(scan, s);  // non-finite range
        s.ranges_m()[7] = -1.0f;
        write(scan, s);  // negative range
        s.ranges_m()[7] = 1.0f;
        s.robot_id(kBadId);
        write(scan, s);  // robot out of range
        s.robot_id(robot);
        s.tick(kFarTick);
        write(scan, s);  // far future
        s.tick(0);
        s.y_m(kNaN);
        write(scan, s);  // non-finite pose
        s.y_m(0.0);
        scan_batch.robot_id(robot);
        scan_batch.scans({});
        write_sample(scan, scan_batch);  // an empty batch
        scan_batch.scans({s, s});
        write_sample(scan, scan_batch);  // the same env twice in one batch
        scan_batch.part(1);
        scan_batch.scans({s});
        write_sample(scan, scan_batch);  // an env outside the batch's part
        scan_batch.part(0);
        gen::Pose q;
        q.robot_id(robot);
        q.x_m(std::numeric_limits<double>::infinity());
        write(pose, q);  // non-finite coordinate
        q.x_m(0.0);
        q.env_id(kBadId);
        write(pose, q);  // env out of range
        gen::Trajectory t;
        t.robot_id(robot);
        t.values_m().assign(static_cast<size_t>(values), 0.0f);
        t.values_m()[0] = kNaN;
        write(traj, t);  // non-finite point
        t.values_m()[0] = 0.0f;
        t.values_m().resize(static_cast<size_t>(values + 2));
        write(traj, t);  // wrong size
        t.values_m().resize(static_cast<size_t>(values));
        t.tick(kFarTick);
        write(traj, t);  // far future
        if (robots > 1) {
          t.tick(1);
          t.robot_id(static_cast<std::uint16_t>((r + 1) % robots));
          write(traj, t);  // another robot's id on this robot's topic
          t.robot_id(robot);
        }
        gen::Action a;
        a.robot_id(robot);
        a.move(9);
        write(action, a);  // no such move
        a.move(0);
        a.robot_id(kBadId);
        write(action, a);  // robot out of range
        a.robot_id(robot);
        a.episode(kFarEpisode);
        write(action, a);  // far future
        gen::StepFeedback f;
        f.robot_id(robot);
        f.reward(kNaN);
        write(feedback, f);  // non-finite reward
        f.reward(0.0f);
        feedback_batch.robot_id(robot);
        feedback_batch.feedback({f, f});
        write_sample(feedback, feedback_batch);  // the same env's feedback twice in one batch
        gen::PolicyUpdate u;
        u.robot_id(robot);
        u.version(kFarEpisode);
        u.sizes({3, 2});
        u.params(std::vector<float>(8, 0.0f));
        write(policy, u);  // wrong shape
        u.params()[0] = kNaN;
        write(policy, u);  // non-finite weight
        gen::Rollout ro;
        ro.robot_id(robot);
        ro.steps(4);
        ro.state_size(3);
        ro.states(std::vector<float>(5, 0.0f));
        write(rollout, ro);  // lengths that disagree (or a size the experiment does not allow)
        ro.robot_id(kBadId);
        write(rollout, ro);  // robot out of range
        gen::LinkStats l;
        l.robot_id(robot);
        l.sender(robot);
        write(links, l);  // a link from a robot to itself
        l.sender(static_cast<std::uint16_t>((r + 1) % robots));
        l.decided(1);
        l.let_through(2);
        write(links, l);  // more let through than decided
        // Summaries that say "last": a receiver that took one would stop the run.
        gen::EpisodeSummary es;
        es.last(true);
        es.path_length_m({1.0f});
        es.missed_deadlines({0});
        write(summary, es);  // not one path length per robot (for a team)
        es.env_id(kBadId);
        write(summary, es);  // env out of range
      }
      ++rounds;
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    }
    std::cerr << "mapless_inject: " << rounds << " rounds of bad samples sent\n";
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless_inject: " << e.what() << "\n";
    return 1;
  }
}
