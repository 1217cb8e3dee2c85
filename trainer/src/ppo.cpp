#include "mapless/trainer/ppo.hpp"

#include <algorithm>
#include <numeric>

#include "mapless/common/types.hpp"
#include "mapless/trainer/task_pair.hpp"

namespace mapless {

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
      const double next_value = t == steps - 1 ? last_values[static_cast<size_t>(e)] : values[i + static_cast<size_t>(envs)];
      const double nonterminal = dones[i] ? 0.0 : 1.0;
      const double delta = rewards[i] + gamma * next_value * nonterminal - values[i];
      gae = delta + gamma * lambda * nonterminal * gae;
      advantages[i] = static_cast<float>(gae);
      returns[i] = static_cast<float>(gae + values[i]);
    }
  }
}

void Adam::step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr, long t) {
  const auto b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  m_ = b1 * m_ + (1.0f - b1) * grad;
  v_ = b2 * v_ + (1.0f - b2) * grad.cwiseProduct(grad);
  const double bc1 = 1.0 - std::pow(beta1_, static_cast<double>(t));
  const double bc2 = 1.0 - std::pow(beta2_, static_cast<double>(t));
  const auto step_size = static_cast<float>(lr / bc1);
  const auto denom_scale = static_cast<float>(1.0 / std::sqrt(bc2));
  params.array() -= step_size * m_.array() / (v_.array().sqrt() * denom_scale + static_cast<float>(eps_));
}

PpoLearner::PpoLearner(int state_size, const config::PpoConfig& config, std::uint64_t seed) : config_(config) {
  std::vector<int> sizes{state_size};
  for (int h : hidden_sizes(config)) sizes.push_back(h);
  std::vector<int> actor_sizes = sizes, critic_sizes = sizes;
  actor_sizes.push_back(kNumActions);
  critic_sizes.push_back(1);
  actor_ = Mlp<float>(actor_sizes);
  critic_ = Mlp<float>(critic_sizes);
  Rng rng(seed);
  actor_.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  critic_.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  actor_adam_ = Adam(actor_.num_params(), config.adam_eps());
  critic_adam_ = Adam(critic_.num_params(), config.adam_eps());
}

void PpoLearner::clip_gradients(double global_norm) {
  const double limit = config_.max_grad_norm();
  if (limit <= 0) return;
  auto clip = [limit](Eigen::VectorXf& g, double norm) {
    if (norm > limit) g *= static_cast<float>(limit / (norm + 1e-6));
  };
  if (config_.clip_grad_per_network()) {
    clip(actor_grad_, actor_grad_.norm());
    clip(critic_grad_, critic_grad_.norm());
  } else if (global_norm > limit) {
    clip(actor_grad_, global_norm);
    clip(critic_grad_, global_norm);
  }
}

PpoStats PpoLearner::update(const Rollout& ro, double lr, Rng& rng) {
  const int n = ro.size();
  const int mb = std::max(1, n / config_.num_minibatches());
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  PpoStats total;
  int batches = 0;
  Eigen::MatrixXf states;
  Eigen::VectorXf old_lp, adv, ret, old_v;
  std::vector<int> actions;
  std::vector<std::uint8_t> masks;
  Eigen::MatrixXf masked_logits;
  Eigen::VectorXf values;
  TaskPair pair(resolve_learner_threads(config_.learner_threads()));
  for (int epoch = 0; epoch < config_.update_epochs(); ++epoch) {
    for (int i = n - 1; i > 0; --i) std::swap(order[static_cast<size_t>(i)], order[rng.uniform_int(static_cast<std::uint32_t>(i + 1))]);
    for (int start = 0; start + mb <= n; start += mb) {
      states.resize(ro.states.rows(), mb);
      old_lp.resize(mb);
      adv.resize(mb);
      ret.resize(mb);
      old_v.resize(mb);
      actions.resize(static_cast<size_t>(mb));
      masks.resize(static_cast<size_t>(mb));
      for (int k = 0; k < mb; ++k) {
        const int j = order[static_cast<size_t>(start + k)];
        states.col(k) = ro.states.col(j);
        old_lp(k) = ro.logprobs(j);
        adv(k) = ro.advantages(j);
        ret(k) = ro.returns(j);
        old_v(k) = ro.values(j);
        actions[static_cast<size_t>(k)] = ro.actions[static_cast<size_t>(j)];
        masks[static_cast<size_t>(k)] = ro.masks[static_cast<size_t>(j)];
      }
      // The actor's and the critic's passes are independent but for the loss and the joint
      // gradient norm between them: side by side on two threads where there are two.
      pair.run(
          [&] {
            // Masked moves keep probability 0 in the loss as in the rollout; the gradient with
            // respect to the masked logits is the gradient with respect to the logits.
            masked_logits = actor_.forward(states, actor_cache_);
            for (int k = 0; k < mb; ++k) {
              if (masks[static_cast<size_t>(k)] != 0xF) {
                mask_logits<float>({masked_logits.data() + static_cast<Eigen::Index>(k) * masked_logits.rows(),
                                    static_cast<size_t>(masked_logits.rows())},
                                   masks[static_cast<size_t>(k)]);
              }
            }
          },
          [&] { values = critic_.forward(states, critic_cache_).row(0).transpose(); });
      const Eigen::MatrixXf& logits = masked_logits;
      const auto loss = ppo_loss<float>(logits, values, actions, old_lp, adv, ret, old_v, config_);
      float actor_sq = 0, critic_sq = 0;
      pair.run(
          [&] {
            actor_.backward(actor_cache_, loss.d_logits, actor_grad_);
            actor_sq = actor_grad_.squaredNorm();
          },
          [&] {
            critic_.backward(critic_cache_, loss.d_values.transpose(), critic_grad_);
            critic_sq = critic_grad_.squaredNorm();
          });
      const double norm = std::sqrt(static_cast<double>(actor_sq + critic_sq));
      clip_gradients(norm);
      ++adam_steps_;
      pair.run([&] { actor_adam_.step(actor_.params(), actor_grad_, lr, adam_steps_); },
               [&] { critic_adam_.step(critic_.params(), critic_grad_, lr, adam_steps_); });
      total.policy_loss += loss.stats.policy_loss;
      total.value_loss += loss.stats.value_loss;
      total.entropy += loss.stats.entropy;
      total.approx_kl += loss.stats.approx_kl;
      total.clip_fraction += loss.stats.clip_fraction;
      total.grad_norm += norm;
      ++batches;
    }
  }
  if (batches > 0) {
    total.policy_loss /= batches;
    total.value_loss /= batches;
    total.entropy /= batches;
    total.approx_kl /= batches;
    total.clip_fraction /= batches;
    total.grad_norm /= batches;
  }
  total.learning_rate = lr;
  return total;
}

}  // namespace mapless
