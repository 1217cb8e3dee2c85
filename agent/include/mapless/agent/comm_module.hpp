#pragma once
// The communication module (section 5, Figure 5.1): carries trajectory vectors between robots
// through a configurable loss model. Plain C++: the same module runs in one process and behind DDS.

#include <cstdint>
#include <span>
#include <vector>

#include "mapless/agent/exploration_module.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// Decides which messages of a team's links are lost. Bernoulli decisions depend only on
/// (seed, sender, receiver, episode, tick); Gilbert-Elliott links keep a state stepped once per
/// decision, so each link must be decided once per tick, in tick order.
class LossModel {
 public:
  LossModel(const config::CommConfig& config, std::uint64_t seed, int num_robots);

  /// Starts an episode: Gilbert-Elliott links start in the good state.
  void reset(std::uint32_t episode);
  /// Whether the message `from` sends at `tick` reaches `to`, given their distance in metres and
  /// whether they see each other (used with line_of_sight).
  bool delivered(int from, int to, std::uint64_t tick, double distance_m, bool in_sight = true);

  /// Messages decided and delivered on the link from -> to since construction.
  std::uint64_t decided(int from, int to) const { return decided_[link(from, to)]; }
  std::uint64_t delivered_count(int from, int to) const { return delivered_[link(from, to)]; }

 private:
  size_t link(int from, int to) const { return static_cast<size_t>(from * n_ + to); }
  config::CommConfig config_;
  std::uint64_t seed_;
  int n_;
  std::uint32_t episode_ = 0;
  std::vector<std::uint8_t> bad_;  // Gilbert-Elliott state per link
  std::vector<std::uint64_t> decided_, delivered_;
};

/// One robot's receiving side: applies the loss model and the delay to the trajectories the
/// others send, and hands what arrives to the robot's exploration module.
class CommModule {
 public:
  CommModule(const config::CommConfig& config, std::uint64_t seed, int num_robots, int self);

  void reset(std::uint32_t episode);
  /// Whether the message robot `from` sends at `tick` will arrive (decided once per from and tick).
  bool decide(int from, std::uint64_t tick, double distance_m, bool in_sight = true);
  /// Takes a message that decide() let through; it reaches the module after delay_ticks.
  void accept(int from, std::uint64_t tick, std::span<const float> trajectory);
  /// Gives the exploration module every accepted message due by `tick`.
  void release(std::uint64_t tick, ExplorationModule& module);

  const LossModel& loss() const { return loss_; }
  int self() const { return self_; }
  /// Ticks a message is held before it reaches the module (comm.delay_ticks).
  int delay_ticks() const { return delay_; }

 private:
  struct Pending {
    int from = 0;
    std::uint64_t due = 0;
    std::vector<float> trajectory;  // its capacity is kept when the slot is reused
  };
  LossModel loss_;
  int self_;
  int delay_;
  // Messages in flight, oldest at head_: a ring whose slots are reused, so that once every slot
  // has held a message, accept() and release() allocate nothing (the agent's decision loop).
  std::vector<Pending> ring_;
  size_t head_ = 0;
  size_t count_ = 0;
};

}  // namespace mapless
