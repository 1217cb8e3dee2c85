#include "mapless/agent/comm_module.hpp"

#include <algorithm>

namespace mapless {
namespace {

double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

}  // namespace

LossModel::LossModel(const config::CommConfig& config, std::uint64_t seed, int num_robots)
    : config_(config), seed_(config.seed() != 0 ? config.seed() : seed), n_(num_robots) {
  bad_.assign(static_cast<size_t>(n_ * n_), 0);
  decided_.assign(static_cast<size_t>(n_ * n_), 0);
  delivered_.assign(static_cast<size_t>(n_ * n_), 0);
}

void LossModel::reset(std::uint32_t episode) {
  episode_ = episode;
  std::fill(bad_.begin(), bad_.end(), 0);
}

bool LossModel::delivered(int from, int to, std::uint64_t tick, double distance_m, bool in_sight) {
  const size_t l = link(from, to);
  ++decided_[l];
  const std::uint64_t key = (static_cast<std::uint64_t>(episode_) << 32) ^ tick;
  bool ok = true;
  if (config_.max_range_m() > 0.0 && distance_m > config_.max_range_m()) ok = false;
  if (config_.line_of_sight() && !in_sight) ok = false;
  if (config_.has_bernoulli()) {
    ok = ok && unit(hash_seed(seed_, l, key, 1)) >= config_.bernoulli().p();
  } else if (config_.has_gilbert_elliott()) {
    const auto& g = config_.gilbert_elliott();
    const double flip = unit(hash_seed(seed_, l, key, 2));
    bad_[l] = bad_[l] ? (flip < g.p_bad_to_good() ? 0 : 1) : (flip < g.p_good_to_bad() ? 1 : 0);
    const double loss = bad_[l] ? g.loss_bad() : g.loss_good();
    ok = ok && unit(hash_seed(seed_, l, key, 3)) >= loss;
  }
  delivered_[l] += ok;
  return ok;
}

CommModule::CommModule(const config::CommConfig& config, std::uint64_t seed, int num_robots, int self)
    : loss_(config, seed, num_robots), self_(self), delay_(config.delay_ticks()) {
  // At most one message per sender and tick, each held delay_ticks: this many are ever in flight.
  ring_.resize(static_cast<size_t>(delay_ + 1) * static_cast<size_t>(std::max(1, num_robots - 1)));
}

void CommModule::reset(std::uint32_t episode) {
  loss_.reset(episode);
  head_ = 0;
  count_ = 0;
}

bool CommModule::decide(int from, std::uint64_t tick, double distance_m, bool in_sight) {
  return loss_.delivered(from, self_, tick, distance_m, in_sight);
}

void CommModule::accept(int from, std::uint64_t tick, std::span<const float> trajectory) {
  if (count_ == ring_.size()) {
    // More in flight than the bound above (a sender heard twice in a tick): grow, oldest first.
    std::rotate(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(head_), ring_.end());
    head_ = 0;
    ring_.resize(std::max<size_t>(1, 2 * ring_.size()));
  }
  Pending& slot = ring_[(head_ + count_) % ring_.size()];
  slot.from = from;
  slot.due = tick + static_cast<std::uint64_t>(delay_);
  slot.trajectory.assign(trajectory.begin(), trajectory.end());
  ++count_;
}

void CommModule::release(std::uint64_t tick, ExplorationModule& module) {
  // Messages arrive in send order, so the newest due message of each sender is applied last.
  while (count_ > 0 && ring_[head_].due <= tick) {
    module.receive(ring_[head_].from, ring_[head_].trajectory);
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
}

}  // namespace mapless
