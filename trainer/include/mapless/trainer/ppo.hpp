#pragma once
// PPO (clipped surrogate, CleanRL-style details) over two Eigen MLPs: an actor giving logits of
// the kNumActions moves and a critic giving the state value. Plain C++, no middleware.

#include <Eigen/Dense>
#include <cmath>
#include <span>
#include <vector>

#include "mapless/agent/actor.hpp"
#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/point_encoder.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/trainer/worker_pool.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// Hidden widths of config.network (two layers of 64 when none are given).
std::vector<int> hidden_sizes(const config::PpoConfig& config);

/// Figures of one PPO update, averaged over its minibatches.
struct PpoStats {
  double policy_loss = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;
  double approx_kl = 0.0;  // mean of (ratio - 1) - log ratio
  double clip_fraction = 0.0;
  double learning_rate = 0.0;
  double grad_norm = 0.0;  // before clipping
  /// With a teacher (ppo.teacher): the cross-entropy of its moves and the share of transitions
  /// whose most likely move is the teacher's, each summed over the labelled transitions and
  /// divided by all of them.
  double teacher_loss = 0.0;
  double teacher_agreement = 0.0;
};

/// The PPO loss of a minibatch and its gradient with respect to the network outputs.
template <class S>
struct PpoLoss {
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  S loss = 0;
  PpoStats stats;
  Matrix d_logits;  // actions x batch
  Vector d_values;  // batch
};

/// Normalises advantages to mean 0 and (unbiased, as torch.std) standard deviation 1; a single one
/// is left as it is.
template <class S>
void normalize_advantages(Eigen::Matrix<S, Eigen::Dynamic, 1>& adv) {
  const Eigen::Index n = adv.size();
  if (n <= 1) return;
  const S mean = adv.mean();
  const S var = (adv.array() - mean).square().sum() / static_cast<S>(n - 1);
  adv = (adv.array() - mean) / (std::sqrt(var) + S(1e-8));
}

/// Computes loss = policy_loss - entropy_coef * entropy + value_coef * value_loss for a
/// minibatch: `logits` (actions x n) and `values` (n) from the current networks; the rest from
/// the rollout. Advantages are normalised here if config.norm_adv(). With `batch_n` > 0 the n
/// samples are a shard of a minibatch of batch_n: means, statistics and gradients are then its
/// share of the minibatch's (sum the shards' to get the minibatch's). With config.teacher_coef()
/// > 0, `teacher` holds the teacher's move of each sample (-1: none) and the loss gains
/// teacher_coef * -log p(teacher's move).
template <class S>
PpoLoss<S> ppo_loss(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& logits,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& values, std::span<const int> actions,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& old_logprob,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& advantages,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& returns,
                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& old_values, const config::PpoConfig& config,
                    Eigen::Index batch_n = 0, std::span<const std::int8_t> teacher = {}) {
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Eigen::Index n = logits.cols();
  const S inv_n = S(1) / static_cast<S>(batch_n > 0 ? batch_n : n);
  const S clip = static_cast<S>(config.clip_coef());
  PpoLoss<S> out;
  out.d_logits.resize(logits.rows(), n);
  out.d_values.resize(n);

  Vector adv = advantages;
  if (config.norm_adv()) normalize_advantages<S>(adv);
  const auto logp = log_softmax<S>(logits);
  S pg = 0, ent = 0, vl = 0, kl = 0, clipped = 0, tl = 0, agree = 0;
  const S tc = teacher.empty() ? S(0) : static_cast<S>(config.teacher_coef());
  for (Eigen::Index i = 0; i < n; ++i) {
    const int a = actions[static_cast<size_t>(i)];
    const auto p = logp.col(i).array().exp();
    const S h = -(p * logp.col(i).array()).sum();
    ent += h;
    const S log_ratio = logp(a, i) - old_logprob(i);
    const S ratio = std::exp(log_ratio);
    kl += (ratio - 1) - log_ratio;
    if (std::abs(ratio - 1) > clip) clipped += 1;
    const S unclipped_term = -adv(i) * ratio;
    const S clipped_term = -adv(i) * std::clamp(ratio, 1 - clip, 1 + clip);
    // d(policy term)/d(logp_a): the unclipped branch carries the gradient; the clipped one is flat.
    S d_logp = 0;
    if (unclipped_term >= clipped_term) {
      pg += unclipped_term;
      d_logp = -adv(i) * ratio * inv_n;
    } else {
      pg += clipped_term;
    }
    // d logp_a / d z_j = [j == a] - p_j ; d H / d z_j = -p_j (logp_j + H).
    const S ec = static_cast<S>(config.entropy_coef());
    for (Eigen::Index j = 0; j < logits.rows(); ++j) {
      const S pj = p(j);
      out.d_logits(j, i) = d_logp * ((j == a ? S(1) : S(0)) - pj) + ec * inv_n * pj * (logp(j, i) + h);
    }
    if (tc > 0 && teacher[static_cast<size_t>(i)] >= 0 && std::isfinite(logp(teacher[static_cast<size_t>(i)], i))) {
      // d(-logp_t)/d z_j = p_j - [j == t].
      const int te = teacher[static_cast<size_t>(i)];
      tl -= logp(te, i);
      Eigen::Index best = 0;
      logp.col(i).maxCoeff(&best);
      if (best == te) agree += 1;
      for (Eigen::Index j = 0; j < logits.rows(); ++j)
        out.d_logits(j, i) += tc * inv_n * (p(j) - (j == te ? S(1) : S(0)));
    }
    // Value loss 0.5 * max((v - R)^2, (v_old + clip(v - v_old) - R)^2), or 0.5 (v - R)^2.
    const S v = values(i), r = returns(i);
    const S u = (v - r) * (v - r);
    S dv = (v - r);
    S term = u;
    if (config.clip_vloss()) {
      const S vc = old_values(i) + std::clamp(v - old_values(i), -clip, clip);
      const S c = (vc - r) * (vc - r);
      if (c > u) {
        term = c;
        dv = std::abs(v - old_values(i)) < clip ? (vc - r) : S(0);
      }
    }
    vl += S(0.5) * term;
    out.d_values(i) = static_cast<S>(config.value_coef()) * dv * inv_n;
  }
  out.stats.policy_loss = static_cast<double>(pg * inv_n);
  out.stats.entropy = static_cast<double>(ent * inv_n);
  out.stats.value_loss = static_cast<double>(vl * inv_n);
  out.stats.approx_kl = static_cast<double>(kl * inv_n);
  out.stats.clip_fraction = static_cast<double>(clipped * inv_n);
  out.stats.teacher_loss = static_cast<double>(tl * inv_n);
  out.stats.teacher_agreement = static_cast<double>(agree * inv_n);
  out.loss = pg * inv_n - static_cast<S>(config.entropy_coef()) * ent * inv_n +
             static_cast<S>(config.value_coef()) * vl * inv_n + tc * tl * inv_n;
  return out;
}

/// Generalised advantage estimation over `steps` x `envs` transitions stored step-major
/// (index t * envs + e). done[t*envs+e] = the transition ended its episode (a time-limit cut
/// should fold gamma * V(final state) into its reward). `last_values` = V of the states after
/// the last step. Writes advantages and returns (= advantages + values).
void compute_gae(int steps, int envs, std::span<const float> rewards, std::span<const float> values,
                 std::span<const std::uint8_t> dones, std::span<const float> last_values, double gamma, double lambda,
                 std::span<float> advantages, std::span<float> returns);

/// Adam over one flat parameter vector.
class Adam {
 public:
  Adam() = default;
  Adam(int num_params, double eps)
      : m_(Eigen::VectorXf::Zero(num_params)), v_(Eigen::VectorXf::Zero(num_params)), eps_(eps) {}
  /// One step with learning rate `lr` and step count `t` (>= 1, shared by every Adam of a learner).
  void step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr, long t);
  /// The same for the parameters [begin, begin + size) alone (the rest untouched): slices of one
  /// step, done apart, give the whole step's values.
  void step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr, long t, Eigen::Index begin,
            Eigen::Index size);
  Eigen::VectorXf& m() { return m_; }
  Eigen::VectorXf& v() { return v_; }
  const Eigen::VectorXf& m() const { return m_; }
  const Eigen::VectorXf& v() const { return v_; }

 private:
  Eigen::VectorXf m_, v_;
  double eps_ = 1e-5;
  double beta1_ = 0.9, beta2_ = 0.999;
};

/// One rollout of one robot: `size` transitions, states as columns.
struct Rollout {
  Eigen::MatrixXf states;  // state_size x size
  /// The critic's inputs, critic_size x size, when they are not the states (a centralised critic);
  /// empty (0 rows) otherwise.
  Eigen::MatrixXf critic_states;
  std::vector<int> actions;
  Eigen::VectorXf logprobs, values, advantages, returns;
  /// Allowed moves of each transition (bit a = move a); 0xF everywhere when nothing is masked.
  std::vector<std::uint8_t> masks;
  /// The teacher's move of each transition (ppo.teacher), -1 where it has none; empty without a
  /// teacher.
  std::vector<std::int8_t> teacher;
  /// For a recurrent actor: the rollout is `sequences` sequences of size() / sequences steps,
  /// transition t * sequences + s; starts[i] = 1 where an episode began (the core's state zeroed
  /// before that step), core_h0 (core size x sequences) the core's states before step 0, and
  /// active[i] = 0 for a slot outside its episode's team (left out of the loss).
  int sequences = 0;
  std::vector<std::uint8_t> starts, active;
  Eigen::MatrixXf core_h0;
  void resize(int state_size, int size, int critic_size = 0) {
    starts.assign(static_cast<size_t>(size), 0);
    active.assign(static_cast<size_t>(size), 1);
    states.resize(state_size, size);
    critic_states.resize(critic_size, size);
    actions.resize(static_cast<size_t>(size));
    masks.assign(static_cast<size_t>(size), 0xF);
    if (!teacher.empty()) teacher.assign(static_cast<size_t>(size), -1);
    logprobs.resize(size);
    values.resize(size);
    advantages.resize(size);
    returns.resize(size);
  }
  int size() const { return static_cast<int>(actions.size()); }
  /// Copies transition i of `from` (same state size) into slot j: what pooling several robots'
  /// rollouts into one update takes.
  void copy_from(const Rollout& from, int i, int j) {
    states.col(j) = from.states.col(i);
    if (critic_states.rows() > 0) critic_states.col(j) = from.critic_states.col(i);
    actions[static_cast<size_t>(j)] = from.actions[static_cast<size_t>(i)];
    masks[static_cast<size_t>(j)] = from.masks[static_cast<size_t>(i)];
    if (!from.teacher.empty()) {
      teacher.resize(static_cast<size_t>(size()), -1);
      teacher[static_cast<size_t>(j)] = from.teacher[static_cast<size_t>(i)];
    }
    logprobs(j) = from.logprobs(i);
    values(j) = from.values(i);
    advantages(j) = from.advantages(i);
    returns(j) = from.returns(i);
    starts[static_cast<size_t>(j)] = from.starts[static_cast<size_t>(i)];
    active[static_cast<size_t>(j)] = from.active[static_cast<size_t>(i)];
  }
};

/// Actor, critic and their optimiser for one robot.
class PpoLearner {
 public:
  /// An actor of state_size inputs and a critic of critic_inputs (0: state_size; more for a
  /// centralised critic, whose rollouts then carry critic_states); orthogonal init drawn from
  /// `seed`. With config.network().gru_hidden() > 0 the actor is recurrent: a GRU core over the
  /// state and an MLP over the state and the core's state. With config.network().point_features()
  /// > 0 a point encoder pools the trajectory points at `point_sets` of the state (see
  /// robot_point_sets) and the actor's MLP reads its features after the state. Throws BuildError
  /// on bad sizes, and on a point encoder without point sets or with a recurrent core. The actor
  /// has `actions` outputs: kNumActions moves, or one more for the opening action
  /// (exploration.seen.opening_action).
  PpoLearner(int state_size, const config::PpoConfig& config, std::uint64_t seed, int critic_inputs = 0,
             std::vector<PointSet> point_sets = {}, int actions = kNumActions);

  /// Numbers of the robot's state the actor reads (actor().inputs() less the core's state).
  int state_size() const { return state_size_; }
  bool recurrent() const { return core_.hidden() > 0; }
  /// The recurrent core (hidden() == 0 when the actor is feedforward).
  Gru<float>& core() { return core_; }
  const Gru<float>& core() const { return core_; }
  Adam& core_adam() { return core_adam_; }
  const Adam& core_adam() const { return core_adam_; }
  /// The point encoder (empty() when the actor has none).
  PointEncoder<float>& points() { return points_; }
  const PointEncoder<float>& points() const { return points_; }
  Adam& points_adam() { return points_adam_; }
  const Adam& points_adam() const { return points_adam_; }

  /// The logits (kNumActions x batch) of a feedforward actor for a batch of states (state_size()
  /// x batch): its MLP over the states and, with a point encoder, their point features after them.
  /// The caches and `head_in` are scratch, kept for a backward pass. A recurrent actor:
  /// std::logic_error (its logits need the core's states).
  const Eigen::MatrixXf& feedforward_logits(const Eigen::Ref<const Eigen::MatrixXf>& states,
                                            Mlp<float>::Cache& head_cache, PointEncoder<float>::Cache& points_cache,
                                            Eigen::MatrixXf& head_in) const;

  Mlp<float>& actor() { return actor_; }
  Mlp<float>& critic() { return critic_; }
  const Mlp<float>& actor() const { return actor_; }
  const Mlp<float>& critic() const { return critic_; }
  Adam& actor_adam() { return actor_adam_; }
  Adam& critic_adam() { return critic_adam_; }
  const Adam& actor_adam() const { return actor_adam_; }
  const Adam& critic_adam() const { return critic_adam_; }
  long adam_steps() const { return adam_steps_; }
  void set_adam_steps(long t) { adam_steps_ = t; }
  const config::PpoConfig& config() const { return config_; }

  /// update_epochs passes over shuffled minibatches of `rollout` with learning rate `lr`. Each
  /// minibatch is split into one shard per thread of `pool` (or of a pool of ppo.learner_threads
  /// made for the update when none is given): forward, loss and backward of both networks per
  /// shard, side by side, then the shards' gradients summed in shard order, clipped, and one Adam
  /// step. The same thread count gives the same result to the bit; another count sums in another
  /// order (and multiplies smaller matrices), so its weights differ in the last bits.
  /// The rollout must fit the networks (states of the actor's inputs, critic_states of the
  /// critic's when they differ): std::logic_error otherwise, a programming error.
  /// A recurrent actor's update takes minibatches of whole sequences (the rollout's `sequences`),
  /// runs the core over each and backpropagates through it; its shards are whole sequences, the
  /// minibatch's split over the threads as evenly as they divide.
  PpoStats update(const Rollout& rollout, double lr, Rng& rng, WorkerPool* pool = nullptr);

  /// The log-probability of each transition's action under the actor now, its moves masked as in
  /// the rollout; a recurrent actor runs its core over the rollout's sequences from core_h0,
  /// zeroed at the starts. Before an update these are the rollout's own logprobs, to float
  /// rounding, when the rollout was taken with these weights and its sequences were kept whole.
  /// A rollout that does not fit: std::logic_error, as update().
  Eigen::VectorXf action_logprobs(const Rollout& rollout) const;

 private:
  // The factors (actor, critic) that clip the gradients of these squared norms to max_grad_norm:
  // per network, or by their joint norm (clip_grad_per_network false).
  std::pair<float, float> clip_scales(float actor_sq, float critic_sq) const;
  // One shard's share of a minibatch: its networks' passes, loss and gradients.
  struct Shard {
    Eigen::MatrixXf states, critic_states;
    Eigen::VectorXf old_lp, adv, ret, old_v;
    std::vector<int> actions;
    std::vector<std::int8_t> teacher;  // empty without a teacher
    Mlp<float>::Cache actor_cache, critic_cache;
    Eigen::MatrixXf logits;
    Eigen::VectorXf values, actor_grad, critic_grad;
    PpoStats stats;
    // A recurrent update's shard: whole sequences, `states` step-major as the core runs them.
    Eigen::MatrixXf h0, head_in, d_head_in, d_core_out;
    std::vector<std::uint8_t> starts;
    std::vector<int> cols, rows;  // counted transitions: column in `states`, index in the rollout
    int adv_offset = 0;           // where the counted transitions' advantages start in the minibatch's
    Gru<float>::Cache core_cache;
    Eigen::VectorXf core_grad;
    PointEncoder<float>::Cache points_cache;
    Eigen::VectorXf points_grad;
    // Slot k of the shard takes transition i's old log-probability, return, old value and action.
    void take_targets(const Rollout& ro, int i, int k);
    // Masks slot k's logits as transition i's moves were masked.
    void mask_as(const Rollout& ro, int i, int k);
  };

  PpoStats update_recurrent(const Rollout& rollout, double lr, Rng& rng, WorkerPool& pool);

  config::PpoConfig config_;
  int state_size_ = 0;
  Mlp<float> actor_, critic_;
  Gru<float> core_;
  PointEncoder<float> points_;
  Adam actor_adam_, critic_adam_, core_adam_, points_adam_;
  long adam_steps_ = 0;
  std::vector<Shard> shards_;
  std::vector<std::pair<float, float>> slice_sq_;  // per parameter slice: squared gradient norms
  Eigen::VectorXf actor_grad_, critic_grad_, core_grad_, points_grad_;
};

/// One update of several learners of their own networks: learners[k] from rollouts[k], learning
/// rate lrs[k], minibatch order from rngs[k]. Two or more update side by side on the threads of
/// `pool`, one learner per thread at a time and each on that thread alone: no learner's minibatch
/// then waits for a thread that other work holds (a busy machine; measured in docs/performance.md).
/// Their weights are the same whatever the pool's size. A single learner is split over the pool,
/// as update() does. The spans have one entry per learner; update()'s errors are passed on.
std::vector<PpoStats> update_each(std::span<PpoLearner* const> learners, std::span<const Rollout* const> rollouts,
                                  std::span<const double> lrs, std::span<Rng* const> rngs, WorkerPool& pool);

/// Asks the C library's allocator to keep freed memory for reuse rather than hand it back to the
/// system (glibc: the trim threshold raised to 256 MiB and the mmap threshold to 32 MiB), so that
/// the temporaries of every update, Eigen's matrix-product buffers among them, reuse warm pages
/// instead of faulting in new ones. Call first thing in a process that trains; true when the
/// allocator took both settings (false elsewhere than glibc: nothing changes).
bool keep_freed_memory();

}  // namespace mapless
