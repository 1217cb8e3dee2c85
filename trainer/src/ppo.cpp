#include "mapless/trainer/ppo.hpp"

#include <algorithm>
#include <exception>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "mapless/common/types.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mapless {
namespace {

// The figures of an update: the sums over its `batches` minibatches made means.
PpoStats averaged(PpoStats total, int batches, double lr) {
  if (batches > 0) {
    total.policy_loss /= batches;
    total.value_loss /= batches;
    total.entropy /= batches;
    total.approx_kl /= batches;
    total.clip_fraction /= batches;
    total.teacher_loss /= batches;
    total.teacher_agreement /= batches;
    total.grad_norm /= batches;
  }
  total.learning_rate = lr;
  return total;
}

// Adds the shards' loss figures of one minibatch (each its share of the minibatch's) to `total`.
template <class Shards>
void add_losses(const Shards& shards, PpoStats& total) {
  for (const auto& sh : shards) {
    total.policy_loss += sh.stats.policy_loss;
    total.value_loss += sh.stats.value_loss;
    total.entropy += sh.stats.entropy;
    total.approx_kl += sh.stats.approx_kl;
    total.clip_fraction += sh.stats.clip_fraction;
    total.teacher_loss += sh.stats.teacher_loss;
    total.teacher_agreement += sh.stats.teacher_agreement;
  }
}

// Masks column k of `logits` (the logits of one transition) to the moves in `allowed`.
void mask_column(Eigen::MatrixXf& logits, Eigen::Index k, std::uint8_t allowed) {
  const unsigned every = (1u << logits.rows()) - 1u;
  if ((allowed & every) == every) return;
  mask_logits<float>({logits.data() + k * logits.rows(), static_cast<size_t>(logits.rows())}, allowed);
}

}  // namespace

std::vector<int> hidden_sizes(const config::PpoConfig& config) {
  if (config.network().hidden_size() == 0) return {64, 64};
  return {config.network().hidden().begin(), config.network().hidden().end()};
}

void compute_gae(int steps, int envs, std::span<const float> rewards, std::span<const float> values,
                 std::span<const std::uint8_t> dones, std::span<const float> last_values, double gamma, double lambda,
                 std::span<float> advantages, std::span<float> returns) {
  for (int e = 0; e < envs; ++e) {
    double gae = 0.0;
    for (int t = steps - 1; t >= 0; --t) {
      const auto i = static_cast<size_t>(t) * static_cast<size_t>(envs) + static_cast<size_t>(e);
      const double next_value =
          t == steps - 1 ? last_values[static_cast<size_t>(e)] : values[i + static_cast<size_t>(envs)];
      const double nonterminal = dones[i] ? 0.0 : 1.0;
      const double delta = rewards[i] + gamma * next_value * nonterminal - values[i];
      gae = delta + gamma * lambda * nonterminal * gae;
      advantages[i] = static_cast<float>(gae);
      returns[i] = static_cast<float>(gae + values[i]);
    }
  }
}

void Adam::step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr, long t) {
  step(params, grad, lr, t, 0, params.size());
}

void Adam::step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr, long t, Eigen::Index begin,
                Eigen::Index size) {
  const auto b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  auto m = m_.segment(begin, size), v = v_.segment(begin, size);
  const auto g = grad.segment(begin, size);
  m = b1 * m + (1.0f - b1) * g;
  v = b2 * v + (1.0f - b2) * g.cwiseProduct(g);
  const double bc1 = 1.0 - std::pow(beta1_, static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(beta2_, static_cast<double>(t));
  const auto step_size = static_cast<float>(lr / bc1);
  const auto denom_scale = static_cast<float>(1.0 / std::sqrt(bc2));
  params.segment(begin, size).array() -=
      step_size * m.array() / (v.array().sqrt() * denom_scale + static_cast<float>(eps_));
}

PpoLearner::PpoLearner(int state_size, const config::PpoConfig& config, std::uint64_t seed, int critic_inputs,
                       std::vector<PointSet> point_sets, int actions)
    : config_(config), state_size_(state_size) {
  if (actions != kNumActions && actions != kNumActions + 1) {
    throw BuildError("an actor of " + std::to_string(actions) + " outputs: " + std::to_string(kNumActions) +
                     " moves, or one more for the opening action");
  }
  const int point_features = config.network().point_features();
  if (point_features > 0) {
    if (point_sets.empty())
      throw BuildError("ppo.network.point_features: the learner was given no trajectory points to encode");
    if (config.network().gru_hidden() > 0)
      throw BuildError("ppo.network: point_features and gru_hidden cannot be used together");
    points_ = PointEncoder<float>(std::move(point_sets), point_features);
    if (points_.reads_up_to() > state_size) {
      throw BuildError("ppo.network.point_features: point sets up to number " + std::to_string(points_.reads_up_to()) +
                       " of a state of " + std::to_string(state_size));
    }
  }
  std::vector<int> sizes{state_size};
  for (int h : hidden_sizes(config)) sizes.push_back(h);
  std::vector<int> actor_sizes = sizes, critic_sizes = sizes;
  if (critic_inputs > 0) critic_sizes.front() = critic_inputs;
  const int core_size = config.network().gru_hidden();
  if (core_size > 0) actor_sizes.front() = state_size + core_size;
  actor_sizes.front() += points_.outputs();
  actor_sizes.push_back(actions);
  critic_sizes.push_back(1);
  actor_ = Mlp<float>(actor_sizes);
  critic_ = Mlp<float>(critic_sizes);
  Rng rng(seed);
  actor_.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  critic_.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  actor_adam_ = Adam(actor_.num_params(), config.adam_eps());
  critic_adam_ = Adam(critic_.num_params(), config.adam_eps());
  if (core_size > 0) {
    // Drawn after both MLPs, so that a feedforward learner of the same seed starts the same.
    core_ = Gru<float>(state_size, core_size);
    core_.init_uniform(rng);
    core_adam_ = Adam(core_.num_params(), config.adam_eps());
  }
  if (!points_.empty()) {
    // Drawn after both MLPs too.
    points_.init_orthogonal(rng);
    points_adam_ = Adam(points_.num_params(), config.adam_eps());
  }
}

const Eigen::MatrixXf& PpoLearner::feedforward_logits(const Eigen::Ref<const Eigen::MatrixXf>& states,
                                                      Mlp<float>::Cache& head_cache,
                                                      PointEncoder<float>::Cache& points_cache,
                                                      Eigen::MatrixXf& head_in) const {
  if (recurrent()) throw std::logic_error("PpoLearner::feedforward_logits: a recurrent actor");
  if (points_.empty()) return actor_.forward(states, head_cache);
  const Eigen::MatrixXf& f = points_.forward(states, points_cache);
  head_in.resize(states.rows() + f.rows(), states.cols());
  head_in.topRows(states.rows()) = states;
  head_in.bottomRows(f.rows()) = f;
  return actor_.forward(head_in, head_cache);
}

std::pair<float, float> PpoLearner::clip_scales(float actor_sq, float critic_sq) const {
  const double limit = config_.max_grad_norm();
  if (limit <= 0) return {1.0f, 1.0f};
  auto scale = [limit](double norm) { return norm > limit ? static_cast<float>(limit / (norm + 1e-6)) : 1.0f; };
  if (config_.clip_grad_per_network()) return {scale(std::sqrt(actor_sq)), scale(std::sqrt(critic_sq))};
  const double global = std::sqrt(static_cast<double>(actor_sq + critic_sq));
  return {scale(global), scale(global)};
}

void PpoLearner::Shard::take_targets(const Rollout& ro, int i, int k) {
  old_lp(k) = ro.logprobs(i);
  ret(k) = ro.returns(i);
  old_v(k) = ro.values(i);
  actions[static_cast<size_t>(k)] = ro.actions[static_cast<size_t>(i)];
  if (ro.teacher.empty()) {
    teacher.clear();
  } else {
    if (teacher.size() != actions.size()) teacher.assign(actions.size(), -1);
    teacher[static_cast<size_t>(k)] = ro.teacher[static_cast<size_t>(i)];
  }
}

void PpoLearner::Shard::mask_as(const Rollout& ro, int i, int k) {
  // Masked moves keep probability 0 in the loss as in the rollout; the gradient with respect to
  // the masked logits is the gradient with respect to the logits.
  mask_column(logits, k, ro.masks[static_cast<size_t>(i)]);
}

PpoStats PpoLearner::update(const Rollout& ro, double lr, Rng& rng, WorkerPool* pool) {
  // A rollout of other shapes would be read past its ends (Eigen does not check in release builds).
  const Eigen::Index critic_rows = ro.critic_states.rows() > 0 ? ro.critic_states.rows() : ro.states.rows();
  if (ro.states.rows() != state_size_ || critic_rows != critic_.inputs() || ro.states.cols() != ro.size() ||
      (ro.critic_states.rows() > 0 && ro.critic_states.cols() != ro.size())) {
    throw std::logic_error("PpoLearner::update: a rollout of " + std::to_string(ro.states.rows()) + " x " +
                           std::to_string(ro.states.cols()) + " states and " + std::to_string(ro.critic_states.rows()) +
                           " critic inputs for an actor of " + std::to_string(state_size_) + " and a critic of " +
                           std::to_string(critic_.inputs()) + " inputs");
  }
  std::unique_ptr<WorkerPool> own_pool;
  if (pool == nullptr) {
    own_pool = std::make_unique<WorkerPool>(resolve_learner_threads(config_.learner_threads()));
    pool = own_pool.get();
  }
  if (recurrent()) return update_recurrent(ro, lr, rng, *pool);
  const int n = ro.size();
  const int mb = std::max(1, n / config_.num_minibatches());
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  PpoStats total;
  int batches = 0;
  Eigen::VectorXf adv;
  const int num_shards = std::min(pool->threads(), mb);
  shards_.resize(static_cast<size_t>(num_shards));
  // The shards see advantages normalised over the whole minibatch.
  config::PpoConfig shard_config = config_;
  shard_config.set_norm_adv(false);
  for (int epoch = 0; epoch < config_.update_epochs(); ++epoch) {
    for (int i = n - 1; i > 0; --i)
      std::swap(order[static_cast<size_t>(i)], order[rng.uniform_int(static_cast<std::uint32_t>(i + 1))]);
    for (int start = 0; start + mb <= n; start += mb) {
      adv.resize(mb);
      for (int k = 0; k < mb; ++k) adv(k) = ro.advantages(order[static_cast<size_t>(start + k)]);
      if (config_.norm_adv()) normalize_advantages<float>(adv);
      // Each shard gathers its samples of the minibatch, runs both networks, the loss and both
      // backward passes; the caller waits only for the slowest shard.
      pool->run_each([&](int s) {
        if (s >= num_shards) return;
        Shard& sh = shards_[static_cast<size_t>(s)];
        const int c0 = mb * s / num_shards, cols = mb * (s + 1) / num_shards - c0;
        sh.states.resize(ro.states.rows(), cols);
        const bool central = ro.critic_states.rows() > 0;
        sh.critic_states.resize(ro.critic_states.rows(), central ? cols : 0);
        sh.old_lp.resize(cols);
        sh.adv = adv.segment(c0, cols);
        sh.ret.resize(cols);
        sh.old_v.resize(cols);
        sh.actions.resize(static_cast<size_t>(cols));
        for (int k = 0; k < cols; ++k) {
          const int j = order[static_cast<size_t>(start + c0 + k)];
          sh.states.col(k) = ro.states.col(j);
          if (central) sh.critic_states.col(k) = ro.critic_states.col(j);
          sh.take_targets(ro, j, k);
        }
        sh.logits = feedforward_logits(sh.states, sh.actor_cache, sh.points_cache, sh.head_in);
        for (int k = 0; k < cols; ++k) sh.mask_as(ro, order[static_cast<size_t>(start + c0 + k)], k);
        sh.values = critic_.forward(central ? sh.critic_states : sh.states, sh.critic_cache).row(0).transpose();
        const auto loss = ppo_loss<float>(sh.logits, sh.values, sh.actions, sh.old_lp, sh.adv, sh.ret, sh.old_v,
                                          shard_config, mb, sh.teacher);
        if (points_.empty()) {
          actor_.backward(sh.actor_cache, loss.d_logits, sh.actor_grad);
        } else {
          actor_.backward(sh.actor_cache, loss.d_logits, sh.actor_grad, &sh.d_head_in);
          points_.backward(sh.points_cache, sh.d_head_in.bottomRows(points_.outputs()), sh.points_grad);
        }
        critic_.backward(sh.critic_cache, loss.d_values.transpose(), sh.critic_grad);
        sh.stats = loss.stats;
      });
      // The minibatch's gradient, slice by slice of the parameters: the shards' summed in shard
      // order, clipped, and the Adam step, each thread on its slice.
      const int slices = pool->threads();
      const Eigen::Index na = actor_.num_params(), nc = critic_.num_params(), np = points_.num_params();
      actor_grad_.resize(na);
      critic_grad_.resize(nc);
      points_grad_.resize(np);
      slice_sq_.assign(static_cast<size_t>(slices), {0.0f, 0.0f});
      pool->run_each([&](int s) {
        const Eigen::Index a0 = na * s / slices, an = na * (s + 1) / slices - a0;
        const Eigen::Index c0 = nc * s / slices, cn = nc * (s + 1) / slices - c0;
        const Eigen::Index p0 = np * s / slices, pn = np * (s + 1) / slices - p0;
        auto ga = actor_grad_.segment(a0, an);
        auto gc = critic_grad_.segment(c0, cn);
        auto gp = points_grad_.segment(p0, pn);
        ga = shards_[0].actor_grad.segment(a0, an);
        gc = shards_[0].critic_grad.segment(c0, cn);
        if (pn > 0) gp = shards_[0].points_grad.segment(p0, pn);
        for (int k = 1; k < num_shards; ++k) {
          ga += shards_[static_cast<size_t>(k)].actor_grad.segment(a0, an);
          gc += shards_[static_cast<size_t>(k)].critic_grad.segment(c0, cn);
          if (pn > 0) gp += shards_[static_cast<size_t>(k)].points_grad.segment(p0, pn);
        }
        // The point encoder is part of the actor: its gradient is clipped with the actor's.
        slice_sq_[static_cast<size_t>(s)] = {ga.squaredNorm() + gp.squaredNorm(), gc.squaredNorm()};
      });
      float actor_sq = 0, critic_sq = 0;
      for (const auto& [a, c] : slice_sq_) {
        actor_sq += a;
        critic_sq += c;
      }
      const double norm = std::sqrt(static_cast<double>(actor_sq + critic_sq));
      const std::pair<float, float> scales = clip_scales(actor_sq, critic_sq);
      const float actor_scale = scales.first, critic_scale = scales.second;
      ++adam_steps_;
      pool->run_each([&](int s) {
        const Eigen::Index a0 = na * s / slices, an = na * (s + 1) / slices - a0;
        const Eigen::Index c0 = nc * s / slices, cn = nc * (s + 1) / slices - c0;
        const Eigen::Index p0 = np * s / slices, pn = np * (s + 1) / slices - p0;
        if (actor_scale != 1.0f) actor_grad_.segment(a0, an) *= actor_scale;
        if (critic_scale != 1.0f) critic_grad_.segment(c0, cn) *= critic_scale;
        actor_adam_.step(actor_.params(), actor_grad_, lr, adam_steps_, a0, an);
        critic_adam_.step(critic_.params(), critic_grad_, lr, adam_steps_, c0, cn);
        if (pn > 0) {
          if (actor_scale != 1.0f) points_grad_.segment(p0, pn) *= actor_scale;
          points_adam_.step(points_.params(), points_grad_, lr, adam_steps_, p0, pn);
        }
      });
      add_losses(shards_, total);
      total.grad_norm += norm;
      ++batches;
    }
  }
  return averaged(total, batches, lr);
}

Eigen::VectorXf PpoLearner::action_logprobs(const Rollout& ro) const {
  const int n = ro.size();
  if (ro.states.rows() != state_size_ || ro.states.cols() != n) {
    throw std::logic_error("PpoLearner::action_logprobs: a rollout of " + std::to_string(ro.states.rows()) +
                           "-number states for an actor of " + std::to_string(state_size_));
  }
  Mlp<float>::Cache cache;
  Eigen::MatrixXf logits;
  if (recurrent()) {
    const int seqs = ro.sequences, hd = core_.hidden();
    if (seqs < 1 || n % seqs != 0 || ro.core_h0.rows() != hd || ro.core_h0.cols() != seqs ||
        ro.starts.size() != static_cast<size_t>(n)) {
      throw std::logic_error("PpoLearner::action_logprobs: a recurrent actor needs a rollout of whole sequences");
    }
    // The rollout is step-major (t * sequences + s), as the core runs its batches.
    Gru<float>::Cache core_cache;
    const Eigen::MatrixXf& h = core_.forward(ro.states, ro.core_h0, ro.starts, core_cache);
    Eigen::MatrixXf in(state_size_ + hd, n);
    in.topRows(state_size_) = ro.states;
    in.bottomRows(hd) = h;
    logits = actor_.forward(in, cache);
  } else {
    PointEncoder<float>::Cache points_cache;
    Eigen::MatrixXf head_in;
    logits = feedforward_logits(ro.states, cache, points_cache, head_in);
  }
  for (int i = 0; i < n; ++i) mask_column(logits, i, ro.masks[static_cast<size_t>(i)]);
  const Eigen::MatrixXf logp = log_softmax<float>(logits);
  Eigen::VectorXf out(n);
  for (int i = 0; i < n; ++i) out(i) = logp(ro.actions[static_cast<size_t>(i)], i);
  return out;
}

PpoStats PpoLearner::update_recurrent(const Rollout& ro, double lr, Rng& rng, WorkerPool& pool) {
  const int n = ro.size(), seqs = ro.sequences, hd = core_.hidden();
  if (seqs < 1 || n % seqs != 0 || ro.core_h0.rows() != hd || ro.core_h0.cols() != seqs ||
      ro.starts.size() != static_cast<size_t>(n) || ro.active.size() != static_cast<size_t>(n)) {
    throw std::logic_error("PpoLearner::update: a recurrent actor needs a rollout of whole sequences (" +
                           std::to_string(n) + " transitions in " + std::to_string(seqs) + " sequences, core states " +
                           std::to_string(ro.core_h0.rows()) + " x " + std::to_string(ro.core_h0.cols()) + ")");
  }
  const int steps = n / seqs;
  const int per_mb = std::max(1, seqs / config_.num_minibatches());
  const bool central = ro.critic_states.rows() > 0;
  const int num_shards = std::min(pool.threads(), per_mb);
  shards_.resize(static_cast<size_t>(num_shards));
  // Advantages are normalised over the whole minibatch, before it is split.
  config::PpoConfig shard_config = config_;
  shard_config.set_norm_adv(false);
  // Shard s takes the minibatch's sequences [first_seq(s), first_seq(s + 1)).
  auto first_seq = [&](int s) { return per_mb * s / num_shards; };
  std::vector<int> order(static_cast<size_t>(seqs));
  std::iota(order.begin(), order.end(), 0);
  PpoStats total;
  int batches = 0;
  Eigen::VectorXf adv;
  for (int epoch = 0; epoch < config_.update_epochs(); ++epoch) {
    for (int i = seqs - 1; i > 0; --i)
      std::swap(order[static_cast<size_t>(i)], order[rng.uniform_int(static_cast<std::uint32_t>(i + 1))]);
    for (int first = 0; first + per_mb <= seqs; first += per_mb) {
      // The transitions the loss counts (the active ones), shard by shard: their columns in the
      // shard's step-major block and their indices in the rollout.
      int counted = 0;
      for (int s = 0; s < num_shards; ++s) {
        Shard& sh = shards_[static_cast<size_t>(s)];
        const int j0 = first_seq(s), m = first_seq(s + 1) - j0;
        sh.cols.clear();
        sh.rows.clear();
        sh.adv_offset = counted;
        for (int t = 0; t < steps; ++t) {
          for (int j = 0; j < m; ++j) {
            const int i = t * seqs + order[static_cast<size_t>(first + j0 + j)];
            if (!ro.active[static_cast<size_t>(i)]) continue;
            sh.cols.push_back(t * m + j);
            sh.rows.push_back(i);
          }
        }
        counted += static_cast<int>(sh.rows.size());
      }
      if (counted == 0) continue;
      adv.resize(counted);
      for (const Shard& sh : shards_) {
        for (size_t a = 0; a < sh.rows.size(); ++a)
          adv(sh.adv_offset + static_cast<int>(a)) = ro.advantages(sh.rows[a]);
      }
      if (config_.norm_adv()) normalize_advantages<float>(adv);
      // Each shard runs the core over its sequences, both networks over its counted transitions,
      // the loss as its share of the minibatch's, and all three backward passes.
      pool.run_each([&](int s) {
        if (s >= num_shards) return;
        Shard& sh = shards_[static_cast<size_t>(s)];
        const int j0 = first_seq(s), m = first_seq(s + 1) - j0, width = steps * m;
        const int k = static_cast<int>(sh.rows.size());
        sh.stats = PpoStats{};
        if (k == 0) {
          sh.actor_grad.setZero(actor_.num_params());
          sh.core_grad.setZero(core_.num_params());
          sh.critic_grad.setZero(critic_.num_params());
          return;
        }
        sh.states.resize(state_size_, width);
        sh.h0.resize(hd, m);
        sh.starts.resize(static_cast<size_t>(width));
        for (int j = 0; j < m; ++j) sh.h0.col(j) = ro.core_h0.col(order[static_cast<size_t>(first + j0 + j)]);
        for (int t = 0; t < steps; ++t) {
          for (int j = 0; j < m; ++j) {
            const int i = t * seqs + order[static_cast<size_t>(first + j0 + j)], c = t * m + j;
            sh.states.col(c) = ro.states.col(i);
            sh.starts[static_cast<size_t>(c)] = ro.starts[static_cast<size_t>(i)];
          }
        }
        const Eigen::MatrixXf& core_out = core_.forward(sh.states, sh.h0, sh.starts, sh.core_cache);
        sh.head_in.resize(state_size_ + hd, k);
        sh.critic_states.resize(critic_.inputs(), k);
        sh.old_lp.resize(k);
        sh.adv = adv.segment(sh.adv_offset, k);
        sh.ret.resize(k);
        sh.old_v.resize(k);
        sh.actions.resize(static_cast<size_t>(k));
        for (int a = 0; a < k; ++a) {
          const int c = sh.cols[static_cast<size_t>(a)], i = sh.rows[static_cast<size_t>(a)];
          sh.head_in.col(a).head(state_size_) = sh.states.col(c);
          sh.head_in.col(a).tail(hd) = core_out.col(c);
          sh.critic_states.col(a) = central ? ro.critic_states.col(i) : ro.states.col(i);
          sh.take_targets(ro, i, a);
        }
        sh.logits = actor_.forward(sh.head_in, sh.actor_cache);
        for (int a = 0; a < k; ++a) sh.mask_as(ro, sh.rows[static_cast<size_t>(a)], a);
        sh.values = critic_.forward(sh.critic_states, sh.critic_cache).row(0).transpose();
        const auto loss = ppo_loss<float>(sh.logits, sh.values, sh.actions, sh.old_lp, sh.adv, sh.ret, sh.old_v,
                                          shard_config, counted, sh.teacher);
        actor_.backward(sh.actor_cache, loss.d_logits, sh.actor_grad, &sh.d_head_in);
        critic_.backward(sh.critic_cache, loss.d_values.transpose(), sh.critic_grad);
        sh.d_core_out.setZero(hd, width);
        for (int a = 0; a < k; ++a) sh.d_core_out.col(sh.cols[static_cast<size_t>(a)]) = sh.d_head_in.col(a).tail(hd);
        core_.backward(sh.core_cache, sh.d_core_out, sh.core_grad);
        sh.stats = loss.stats;
      });
      // The minibatch's gradient: the shards' summed in shard order (the same sums whatever the
      // timing), then clipped, the core with the actor it is part of.
      actor_grad_ = shards_[0].actor_grad;
      core_grad_ = shards_[0].core_grad;
      critic_grad_ = shards_[0].critic_grad;
      for (int s = 1; s < num_shards; ++s) {
        actor_grad_ += shards_[static_cast<size_t>(s)].actor_grad;
        core_grad_ += shards_[static_cast<size_t>(s)].core_grad;
        critic_grad_ += shards_[static_cast<size_t>(s)].critic_grad;
      }
      const float actor_sq = actor_grad_.squaredNorm() + core_grad_.squaredNorm(),
                  critic_sq = critic_grad_.squaredNorm();
      const std::pair<float, float> scales = clip_scales(actor_sq, critic_sq);
      actor_grad_ *= scales.first;
      core_grad_ *= scales.first;
      critic_grad_ *= scales.second;
      ++adam_steps_;
      actor_adam_.step(actor_.params(), actor_grad_, lr, adam_steps_);
      core_adam_.step(core_.params(), core_grad_, lr, adam_steps_);
      critic_adam_.step(critic_.params(), critic_grad_, lr, adam_steps_);
      add_losses(shards_, total);
      total.grad_norm += std::sqrt(static_cast<double>(actor_sq + critic_sq));
      ++batches;
    }
  }
  return averaged(total, batches, lr);
}

std::vector<PpoStats> update_each(std::span<PpoLearner* const> learners, std::span<const Rollout* const> rollouts,
                                  std::span<const double> lrs, std::span<Rng* const> rngs, WorkerPool& pool) {
  const size_t n = learners.size();
  if (rollouts.size() != n || lrs.size() != n || rngs.size() != n) {
    throw std::logic_error("update_each: " + std::to_string(n) + " learners, " + std::to_string(rollouts.size()) +
                           " rollouts, " + std::to_string(lrs.size()) + " learning rates, " +
                           std::to_string(rngs.size()) + " generators");
  }
  std::vector<PpoStats> stats(n);
  const size_t threads = static_cast<size_t>(pool.threads());
  if (n < 2 || threads < 2) {
    for (size_t k = 0; k < n; ++k) stats[k] = learners[k]->update(*rollouts[k], lrs[k], *rngs[k], &pool);
    return stats;
  }
  std::vector<std::exception_ptr> errors(threads);
  pool.run_each([&](int t) {
    WorkerPool alone(1);
    try {
      for (size_t k = static_cast<size_t>(t); k < n; k += threads)
        stats[k] = learners[k]->update(*rollouts[k], lrs[k], *rngs[k], &alone);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();  // a pool's task may not throw
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return stats;
}

bool keep_freed_memory() {
#if defined(__GLIBC__)
  // Fixed thresholds also turn off glibc's own adjustment of them.
  return mallopt(M_TRIM_THRESHOLD, 256 << 20) == 1 && mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
#else
  return false;
#endif
}

}  // namespace mapless
