// mapless_inject (test only): a participant that publishes malformed and out-of-range samples on
// every mapless topic, for the bad-sample test. Each round sends one sample of each bad kind, for
// every robot; runs until --seconds pass or a signal.
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

#include "mapless/dds/process.hpp"
#include "mapless/dds/qos.hpp"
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
  auto args = Args::parse({argv + 1, argv + argc}, with_process_options({{"seconds", true}, {"period-ms", true}}));
  if (!args.ok()) {
    std::cerr << "mapless_inject: " << args.status().message() << "\n";
    return 2;
  }
  auto common = read_process_options(args.value());
  if (!common.ok()) {
    std::cerr << "mapless_inject: " << common.status().message() << "\n";
    return 2;
  }
  const auto seconds = args->get_int("seconds", 30, 1, 3600);
  const auto period = args->get_int("period-ms", 20, 1, 10000);
  if (!seconds.ok() || !period.ok()) {
    std::cerr << "mapless_inject: bad --seconds or --period-ms\n";
    return 2;
  }
  try {
    Participant p(common->domain_id, common->profile, "mapless-inject");
    auto* scan =
        p.writer(p.topic<gen::LaserScanPubSubType>(topic_name(TopicKind::kScan)), writer_qos(TopicKind::kScan));
    auto* pose = p.writer(p.topic<gen::PosePubSubType>(topic_name(TopicKind::kPose)), writer_qos(TopicKind::kPose));
    auto* traj = p.writer(p.topic<gen::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory)),
                          writer_qos(TopicKind::kTrajectory));
    auto* action =
        p.writer(p.topic<gen::ActionPubSubType>(topic_name(TopicKind::kAction)), writer_qos(TopicKind::kAction));
    auto* feedback = p.writer(p.topic<gen::StepFeedbackPubSubType>(topic_name(TopicKind::kFeedback)),
                              writer_qos(TopicKind::kFeedback));
    auto* policy =
        p.writer(p.topic<gen::PolicyUpdatePubSubType>(topic_name(TopicKind::kPolicy)), writer_qos(TopicKind::kPolicy));
    auto* rollout =
        p.writer(p.topic<gen::RolloutPubSubType>(topic_name(TopicKind::kRollout)), writer_qos(TopicKind::kRollout));
    const auto& stop = install_stop_handler();
    const auto t0 = std::chrono::steady_clock::now();
    const int robots = common->experiment.config.world().num_robots();
    const int values = 2 * common->experiment.config.exploration().trajectory_points();
    long rounds = 0;
    while (!stop.load() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(*seconds)) {
      for (int r = 0; r < robots; ++r) {
        const auto robot = static_cast<std::uint16_t>(r);
        gen::LaserScan s;
        s.robot_id(robot);
        s.ranges_m().fill(1.0f);
        s.ranges_m()[7] = kNaN;
        scan->write(&s);  // non-finite range
        s.ranges_m()[7] = -1.0f;
        scan->write(&s);  // negative range
        s.ranges_m()[7] = 1.0f;
        s.robot_id(kBadId);
        scan->write(&s);  // robot out of range
        s.robot_id(robot);
        s.tick(kFarTick);
        scan->write(&s);  // far future
        gen::Pose q;
        q.robot_id(robot);
        q.x_m(std::numeric_limits<double>::infinity());
        pose->write(&q);  // non-finite coordinate
        q.x_m(0.0);
        q.env_id(kBadId);
        pose->write(&q);  // env out of range
        gen::Trajectory t;
        t.robot_id(robot);
        t.num_values(static_cast<std::uint16_t>(values));
        t.values_m()[0] = kNaN;
        traj->write(&t);  // non-finite point
        t.values_m()[0] = 0.0f;
        t.num_values(static_cast<std::uint16_t>(values + 2));
        traj->write(&t);  // wrong size
        t.num_values(static_cast<std::uint16_t>(values));
        t.tick(kFarTick);
        traj->write(&t);  // far future
        gen::Action a;
        a.robot_id(robot);
        a.action(9);
        action->write(&a);  // no such move
        a.action(0);
        a.robot_id(kBadId);
        action->write(&a);  // robot out of range
        a.robot_id(robot);
        a.episode(kFarEpisode);
        action->write(&a);  // far future
        gen::StepFeedback f;
        f.robot_id(robot);
        f.reward(kNaN);
        feedback->write(&f);  // non-finite reward
        gen::PolicyUpdate u;
        u.robot_id(robot);
        u.version(kFarEpisode);
        u.sizes({3, 2});
        u.params(std::vector<float>(8, 0.0f));
        policy->write(&u);  // wrong shape
        u.params()[0] = kNaN;
        policy->write(&u);  // non-finite weight
        gen::Rollout ro;
        ro.robot_id(robot);
        ro.steps(4);
        ro.state_size(3);
        ro.states(std::vector<float>(5, 0.0f));
        rollout->write(&ro);  // lengths that disagree (or a size the experiment does not allow)
        ro.robot_id(kBadId);
        rollout->write(&ro);  // robot out of range
      }
      ++rounds;
      std::this_thread::sleep_for(std::chrono::milliseconds(*period));
    }
    std::cerr << "mapless_inject: " << rounds << " rounds of bad samples sent\n";
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless_inject: " << e.what() << "\n";
    return 1;
  }
}
