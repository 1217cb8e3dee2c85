// The agent's decision loop allocates no heap memory after start-up: given a warmed-up
// communication module, exploration module and policy, whole episodes of decisions (scan in,
// others' trajectories through the loss model, state, policy, mask, move) make no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "counting_allocator.hpp"
#include "mapless/agent/comm_module.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/policy_file.hpp"
#include "mapless/common/config.hpp"

namespace mapless {
namespace {

std::string source_path(const std::string& relative) { return std::string(MAPLESS_SOURCE_DIR) + "/" + relative; }

// A scan of a robot at (x, y) in a 4 m x 3 m room, for a varied but allocation-free input.
void room_scan(double x, double y, LaserScan& scan) {
  for (int b = 0; b < kNumBeams; ++b) {
    const double a = b * 2.0 * M_PI / kNumBeams, c = std::cos(a), s = std::sin(a);
    double r = 3.5;
    if (c > 1e-9) r = std::min(r, (4.0 - x) / c);
    if (c < -1e-9) r = std::min(r, -x / c);
    if (s > 1e-9) r = std::min(r, (3.0 - y) / s);
    if (s < -1e-9) r = std::min(r, -y / s);
    scan[static_cast<size_t>(b)] = static_cast<float>(r);
  }
}

struct Decider {
  ExplorationModule module;
  CommModule comm;
  Mlp<float> actor;
  Mlp<float>::Workspace ws;
  Rng rng{7};
  LaserScan scan{};
  std::vector<float> other_trajectory;
  float logits[kNumActions]{};

  Decider(const config::Experiment& e, Mlp<float> policy)
      : module(e.exploration(), e.world().num_robots(), 1),
        comm(e.comm(), 11, e.world().num_robots(), 1),
        actor(std::move(policy)),
        other_trajectory(2 * static_cast<size_t>(e.exploration().trajectory_points()), 0.5f) {}

  // One episode of `ticks` decisions, as the agent makes them; returns the moves' sum (used).
  int episode(std::uint32_t number, int ticks) {
    comm.reset(number);
    double x = 1.0, y = 1.0;
    room_scan(x, y, scan);
    module.reset(scan, {x, y, 0.0}, number);
    int sum = 0;
    for (int t = 1; t <= ticks; ++t) {
      const int a = sum % 4;
      x = std::clamp(x + (a == 0 ? 0.2 : a == 2 ? -0.2 : 0.0), 0.2, 3.8);
      y = std::clamp(y + (a == 1 ? 0.2 : a == 3 ? -0.2 : 0.0), 0.2, 2.8);
      room_scan(x, y, scan);
      module.step(scan, {x, y, 0.0});
      other_trajectory[static_cast<size_t>(t) % other_trajectory.size()] = static_cast<float>(t) * 0.01f;
      if (comm.decide(0, static_cast<std::uint64_t>(t), 0.0)) comm.accept(0, static_cast<std::uint64_t>(t), other_trajectory);
      comm.release(static_cast<std::uint64_t>(t), module);
      const auto state = module.state();
      actor.forward_one(state, logits, ws);
      mask_logits<float>(logits, module.action_mask());
      sum += sample_categorical<float>(logits, rng);
    }
    return sum;
  }
};

config::Experiment two_robot_experiment(double loss, int delay_ticks) {
  auto e = load_experiment(source_path("deploy/experiments/reference_2robots.pbtxt"));
  if (!e.ok()) throw std::runtime_error(e.status().message());
  config::Experiment c = e->config;
  c.mutable_comm()->mutable_bernoulli()->set_p(loss);
  c.mutable_comm()->set_delay_ticks(delay_ticks);
  return c;
}

TEST(DecisionLoop, AllocatesNothingAfterStartUp) {
  for (const auto& [loss, delay] : {std::pair{0.0, 0}, {0.25, 0}, {0.25, 3}}) {
    SCOPED_TRACE("loss " + std::to_string(loss) + ", delay " + std::to_string(delay) + " ticks");
    const auto experiment = two_robot_experiment(loss, delay);
    auto actor = load_actor(source_path("deploy/policies/reference_2robots/robot1.ckpt"), 208);
    ASSERT_TRUE(actor.ok()) << actor.status().message();
    Decider d(experiment, std::move(actor).value());
    d.episode(0, 200);  // start-up: every buffer reaches its size
    test::start_counting_allocations();
    int moves = 0;
    for (std::uint32_t e = 1; e <= 3; ++e) moves += d.episode(e, 400);
    const auto allocations = test::stop_counting_allocations();
    EXPECT_EQ(allocations.total(), 0u) << "allocations in 1,200 decisions: " << allocations.own << " own, "
                                       << allocations.other << " by other libraries";
    EXPECT_GT(moves, 0);
  }
}

TEST(DecisionLoop, CounterSeesAndAttributesAllocations) {
  // The counter itself works: a vector, an Eigen matrix and a string are this executable's; a
  // Protobuf string field is set inside libprotobuf.
  test::start_counting_allocations();
  std::vector<int> v(100, 1);
  Eigen::MatrixXf m = Eigen::MatrixXf::Ones(30, 30);
  std::string s(100, 'x');
  const auto own = test::counted_allocations();
  config::Experiment e;
  e.set_name("a name too long for the small-string buffer of std::string");
  const auto n = test::stop_counting_allocations();
  EXPECT_EQ(own.own, 3u);
  EXPECT_EQ(own.middleware + own.other, 0u);
  EXPECT_GE(n.other, 1u);  // the name's string, allocated inside libprotobuf
  EXPECT_EQ(v[0] + static_cast<int>(m(0, 0)) + (s[0] == 'x') + static_cast<int>(e.name().size() > 20), 4);
}

TEST(DecisionLoop, CounterEverywhereSeesOtherThreads) {
  // Counting in every thread: an allocation on a thread started later is counted (the agent decides
  // on Fast DDS's receive threads), and nothing after the stop is.
  test::start_counting_allocations_everywhere();
  std::vector<int> seen;
  std::thread t([&seen] { seen.assign(64, 7); });
  t.join();
  const auto during = test::stop_counting_allocations_everywhere();
  std::vector<int> after(64, 1);
  const auto n = test::counted_allocations_everywhere();
  EXPECT_GE(during.own, 1u);  // the vector's buffer (std::thread's own state is libstdc++'s or ours)
  EXPECT_EQ(n.own, during.own);
  EXPECT_EQ(seen[0] + after[0], 8);
}

}  // namespace
}  // namespace mapless
