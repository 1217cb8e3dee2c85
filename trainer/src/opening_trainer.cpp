#include "mapless/trainer/opening_trainer.hpp"

#include <algorithm>
#include <cmath>

#include "mapless/agent/openings_explorer.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/trainer/ppo.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless/trainer/worker_pool.hpp"

namespace mapless {
namespace {

// One decision of one robot: its candidates are columns [col, col + n) of the rollout's features.
struct Decision {
  int col = 0, n = 0, chosen = 0;
  float logp = 0.0f, value = 0.0f, reward = 0.0f;
  bool done = false;
  int robot = 0;
  int steps = 0;  // world steps until the robot's next choice (or the episode's end)
  float advantage = 0.0f, ret = 0.0f;
};

// An environment stepped by the learned choice, and what its rollout collected.
struct Slot {
  std::unique_ptr<TeamEnv> env;
  std::vector<OpeningsRobot> robots;
  Rng rng{1};
  std::uint64_t seed = 0;
  int episode = 0;
  std::vector<int> last;  // per robot: its latest decision in `decisions`, -1 none
  std::vector<ChoicePacing> pacing;  // per robot
  OpeningScorer scorer;
  Mlp<float> critic;
  Mlp<float>::Workspace critic_ws;
  std::vector<float> features;  // kOpeningFeatures a candidate
  std::vector<float> value_in;  // kOpeningValueFeatures a decision
  std::vector<Decision> decisions;
  int episodes = 0;
  double explored = 0.0, path_m = 0.0, successes = 0.0;
  Status status;
};

std::uint64_t episode_seed(const Slot& s) { return hash_seed(s.seed, 0x4f504e54ULL, static_cast<std::uint64_t>(s.episode)); }

void start_episode(Slot& s, const OpeningTrainConfig& cfg) {
  const std::uint64_t seed = episode_seed(s);
  s.env->reset(seed);
  s.robots.clear();
  for (int r = 0; r < s.env->num_robots(); ++r) s.robots.emplace_back(seed, r);
  s.last.assign(static_cast<size_t>(s.env->num_robots()), -1);
  s.pacing.assign(static_cast<size_t>(s.env->num_robots()), ChoicePacing(cfg.decision_steps));
}

void collect(Slot& s, const OpeningTrainConfig& cfg) {
  const auto gamma = static_cast<float>(cfg.gamma);
  s.features.clear();
  s.value_in.clear();
  s.decisions.clear();
  s.episodes = 0;
  s.explored = s.path_m = s.successes = 0.0;
  std::fill(s.last.begin(), s.last.end(), -1);
  std::vector<Action> actions;
  std::vector<double> path_before;
  for (int t = 0; t < cfg.rollout_steps; ++t) {
    TeamEnv& env = *s.env;
    const int n = env.num_robots();
    actions.assign(static_cast<size_t>(n), Action::kStay);
    path_before.assign(static_cast<size_t>(n), 0.0);
    for (int r = 0; r < n; ++r) {
      const auto& scan = env.last().robots[static_cast<size_t>(r)].scan;
      path_before[static_cast<size_t>(r)] = env.last().robots[static_cast<size_t>(r)].path_length_m;
      OpeningsRobot& robot = s.robots[static_cast<size_t>(r)];
      const auto cands = robot.candidates(env.module(r), scan);
      const int choice = s.pacing[static_cast<size_t>(r)].pick(cands, [&] {
        if (cands.empty()) return -1;
        float logp = 0.0f;
        const int chosen = s.scorer.choose(cands, false, s.rng, &logp);
        Decision d;
        d.col = static_cast<int>(s.features.size() / kOpeningFeatures);
        d.n = static_cast<int>(cands.size());
        d.chosen = chosen;
        d.robot = r;
        d.logp = logp;
        for (const auto& c : cands) s.features.insert(s.features.end(), c.features.begin(), c.features.end());
        const auto vf = opening_value_features(cands, *env.module(r).seen_memory(), env.last().step,
                                               static_cast<int>(robot.mates.size()));
        s.value_in.insert(s.value_in.end(), vf.begin(), vf.end());
        std::array<float, 16> v{};  // one output, a packet's room
        s.critic.forward_one(vf, std::span<float>(v.data(), 1), s.critic_ws);
        d.value = v[0];
        s.last[static_cast<size_t>(r)] = static_cast<int>(s.decisions.size());
        s.decisions.push_back(d);
        return chosen;
      });
      actions[static_cast<size_t>(r)] = robot.walk(env.module(r), scan, choice);
    }
    if (Status st = env.step(actions); !st.is_ok()) {
      s.status = st;
      return;
    }
    const StepResult& out = env.last();
    for (int r = 0; r < n; ++r) {
      const auto& rs = out.robots[static_cast<size_t>(r)];
      const float walked = static_cast<float>(rs.path_length_m - path_before[static_cast<size_t>(r)]);
      if (const int k = s.last[static_cast<size_t>(r)]; k >= 0) {
        // A choice's reward: its steps' rewards, discounted from the step it was made.
        Decision& d = s.decisions[static_cast<size_t>(k)];
        const float cells = cfg.team_cells ? static_cast<float>(out.team_new_cells) / static_cast<float>(n)
                                           : static_cast<float>(rs.new_cells);
        d.reward += std::pow(gamma, static_cast<float>(d.steps)) * (cfg.cell_reward * cells - cfg.metre_cost * walked);
        ++d.steps;
      }
    }
    if (out.done) {
      double path = 0.0;
      for (int r = 0; r < n; ++r) {
        path += out.robots[static_cast<size_t>(r)].path_length_m;
        if (const int k = s.last[static_cast<size_t>(r)]; k >= 0) s.decisions[static_cast<size_t>(k)].done = true;
      }
      ++s.episodes;
      s.explored += out.team_exploration_rate;
      s.path_m += path / n;
      s.successes += out.success ? 1.0 : 0.0;
      ++s.episode;
      start_episode(s, cfg);
    }
  }
}

// Advantages and returns of one slot's decisions, robot by robot (each robot's decisions are a
// sequence; a robot's last one of the rollout bootstraps from its own value).
void advantages(Slot& s, double gamma, double lambda) {
  std::vector<int> next_of(s.decisions.size(), -1);
  std::vector<int> latest(16, -1);
  for (int i = static_cast<int>(s.decisions.size()) - 1; i >= 0; --i) {
    Decision& d = s.decisions[static_cast<size_t>(i)];
    if (latest.size() <= static_cast<size_t>(d.robot)) latest.resize(static_cast<size_t>(d.robot) + 1, -1);
    int& after = latest[static_cast<size_t>(d.robot)];
    // A done decision ends its robot's sequence: the one after it belongs to the next episode.
    const int nx = d.done ? -1 : after;
    float next_value = d.value, next_adv = 0.0f;
    if (nx >= 0) {
      next_value = s.decisions[static_cast<size_t>(nx)].value;
      next_adv = s.decisions[static_cast<size_t>(nx)].advantage;
    }
    const float nonterminal = d.done ? 0.0f : 1.0f;
    // The next choice comes d.steps world steps later: discounted by as many steps.
    const auto k = static_cast<float>(std::max(1, d.steps));
    const float delta = d.reward + std::pow(static_cast<float>(gamma), k) * next_value * nonterminal - d.value;
    d.advantage = delta + std::pow(static_cast<float>(gamma * lambda), k) * nonterminal * (nx >= 0 ? next_adv : 0.0f);
    d.ret = d.advantage + d.value;
    after = i;
  }
}

Status check(const OpeningTrainConfig& c) {
  auto bad = [](const std::string& what) { return Status::invalid_argument("train-openings: " + what); };
  if (c.env_steps < 1) return bad("--steps must be >= 1");
  if (c.envs < 1 || c.envs > 256) return bad("--envs must be in [1, 256]");
  if (c.threads < 1 || c.threads > 256) return bad("--threads must be in [1, 256]");
  if (c.rollout_steps < 1) return bad("rollout steps must be >= 1");
  if (c.epochs < 1 || c.minibatch < 1) return bad("epochs and minibatch must be >= 1");
  if (!(c.learning_rate > 0.0 && c.learning_rate < 1.0)) return bad("--learning-rate must be in (0, 1)");
  if (!(c.gamma > 0.0 && c.gamma < 1.0) || !(c.lambda >= 0.0 && c.lambda <= 1.0)) return bad("gamma in (0, 1), lambda in [0, 1]");
  if (!(c.temperature_m > 0.0f)) return bad("--temperature-m must be > 0");
  if (c.hidden < 1 || c.hidden > 4096) return bad("--hidden must be in [1, 4096]");
  if (c.decision_steps < 1 || c.decision_steps > 1000) return bad("--decision-steps must be in [1, 1000]");
  if (!(c.cell_reward >= 0.0f) || !(c.metre_cost >= 0.0f)) return bad("--cell-reward and --metre-cost must be >= 0");
  return Status::ok();
}

}  // namespace

float opening_choice_loss(std::span<const float> logits, int chosen, float old_logp, float advantage, float clip,
                          float entropy_coef, std::span<float> d_logits, float* entropy) {
  const auto n = static_cast<Eigen::Index>(logits.size());
  const Eigen::Map<const Eigen::VectorXf> l(logits.data(), n);
  const float mx = l.maxCoeff();
  const Eigen::ArrayXf e = (l.array() - mx).exp();
  const float z = e.sum();
  const Eigen::ArrayXf prob = e / z;
  const Eigen::ArrayXf logp = l.array() - mx - std::log(z);
  const float h = -(prob * logp).sum();
  if (entropy != nullptr) *entropy = h;
  const float ratio = std::exp(logp(chosen) - old_logp);
  const float clipped = std::clamp(ratio, 1.0f - clip, 1.0f + clip);
  const float loss = -std::min(ratio * advantage, clipped * advantage) - entropy_coef * h;
  // d(-min(r a, clip(r) a)) / d logp: -r a while the unclipped term is the smaller, else 0.
  const float g = ratio * advantage <= clipped * advantage ? -ratio * advantage : 0.0f;
  for (Eigen::Index c = 0; c < n; ++c) {
    const float onehot = c == chosen ? 1.0f : 0.0f;
    // The entropy bonus: d(-coef H) / d logit_c = coef p_c (log p_c + H).
    d_logits[static_cast<size_t>(c)] = g * (onehot - prob(c)) + entropy_coef * prob(c) * (logp(c) + h);
  }
  return loss;
}

std::array<float, kOpeningValueFeatures> opening_value_features(std::span<const OpeningCandidate> candidates,
                                                                const SeenMemory& memory, int step, int teammates) {
  float utility = 0.0f, nearest = 1.0f, mean = 0.0f, goal = 0.0f;
  for (const auto& c : candidates) {
    utility += c.features[1];
    nearest = std::min(nearest, c.features[0]);
    mean += c.features[0];
    goal = std::max(goal, c.features[3]);
  }
  mean = candidates.empty() ? 1.0f : mean / static_cast<float>(candidates.size());
  return {static_cast<float>(candidates.size()) / 32.0f,
          utility / 10.0f,
          nearest,
          mean,
          goal,
          static_cast<float>(step) / 1000.0f,
          static_cast<float>(memory.viewpoint_count()) / static_cast<float>(memory.capacity()),
          static_cast<float>(teammates) / 8.0f};
}

Result<checkpoint::OpeningPolicy> train_opening_scorer(std::vector<std::shared_ptr<const MapModel>> maps,
                                                       config::Experiment experiment, const OpeningTrainConfig& cfg,
                                                       const std::function<void(const OpeningTrainProgress&)>& progress,
                                                       const std::atomic<bool>* stop) {
  if (Status s = check(cfg); !s.is_ok()) return s;
  prepare_openings_experiment(experiment);
  experiment.mutable_exploration()->set_move_cells(1);
  const auto [min_robots, max_robots] = team_sizes(experiment);
  Rng learner_rng(hash_seed(cfg.seed, 0x4c524e52ULL));
  OpeningScorer scorer = OpeningScorer::teacher(OpeningsExplorerConfig{}, cfg.temperature_m, cfg.hidden);
  scorer.set_decision_steps(cfg.decision_steps);
  scorer.init_hidden(learner_rng);
  Mlp<float> critic({kOpeningValueFeatures, cfg.hidden, 1});
  critic.init_orthogonal(learner_rng, std::sqrt(2.0), 1.0);
  std::vector<Slot> slots(static_cast<size_t>(cfg.envs));
  try {
    for (int e = 0; e < cfg.envs; ++e) {
      Slot& s = slots[static_cast<size_t>(e)];
      s.env = std::make_unique<TeamEnv>(maps, experiment, TeamSizes{min_robots, max_robots});
      s.seed = hash_seed(cfg.seed, 0x534c4f54ULL, static_cast<std::uint64_t>(e));
      s.rng = Rng(hash_seed(s.seed, 0x43484f53ULL));
      start_episode(s, cfg);
    }
  } catch (const BuildError& e) {
    return Status::invalid_argument(std::string("train-openings: ") + e.what());
  }
  WorkerPool pool(std::min(cfg.threads, cfg.envs));
  Adam actor_adam(scorer.num_params(), 1e-5), critic_adam(critic.num_params(), 1e-5);
  const long long per_update = static_cast<long long>(cfg.envs) * cfg.rollout_steps;
  const int updates = static_cast<int>(std::max<long long>(1, (cfg.env_steps + per_update - 1) / per_update));
  long adam_t = 0;
  int done_updates = 0;
  OpeningScorer::Cache cache;
  Mlp<float>::Cache critic_cache;
  for (int u = 0; u < updates; ++u) {
    const int threads = pool.threads();
    pool.run_each([&](int i) {
      for (int e = i; e < cfg.envs; e += threads) {
        Slot& s = slots[static_cast<size_t>(e)];
        s.scorer = scorer;
        s.critic = critic;
        try {
          collect(s, cfg);
          advantages(s, cfg.gamma, cfg.lambda);
        } catch (const std::exception& ex) {
          s.status = Status::internal(std::string("train-openings: ") + ex.what());
        }
      }
    });
    for (const Slot& s : slots) {
      if (!s.status.is_ok()) return s.status;
    }
    // Every slot's decisions, in slot order (the same batch for any number of threads).
    struct Ref {
      int slot, decision;
    };
    std::vector<Ref> all;
    OpeningTrainProgress p;
    p.update = u + 1;
    p.updates = updates;
    p.env_steps = per_update * (u + 1);
    double reward = 0.0;
    for (int e = 0; e < cfg.envs; ++e) {
      const Slot& s = slots[static_cast<size_t>(e)];
      for (int k = 0; k < static_cast<int>(s.decisions.size()); ++k) {
        all.push_back({e, k});
        reward += s.decisions[static_cast<size_t>(k)].reward;
      }
      p.episodes += s.episodes;
      p.exploration_rate += s.explored;
      p.path_length_m += s.path_m;
      p.success_rate += s.successes;
    }
    if (p.episodes > 0) {
      p.exploration_rate /= p.episodes;
      p.path_length_m /= p.episodes;
      p.success_rate /= p.episodes;
    }
    p.mean_reward = all.empty() ? 0.0 : reward / static_cast<double>(all.size());
    const double lr = cfg.learning_rate * (1.0 - static_cast<double>(u) / updates);
    double entropy_sum = 0.0;
    long entropy_n = 0;
    for (int epoch = 0; epoch < cfg.epochs && !all.empty(); ++epoch) {
      for (size_t i = all.size(); i-- > 1;) std::swap(all[i], all[learner_rng.uniform_int(static_cast<std::uint32_t>(i + 1))]);
      for (size_t b = 0; b < all.size(); b += static_cast<size_t>(cfg.minibatch)) {
        const size_t m = std::min(all.size() - b, static_cast<size_t>(cfg.minibatch));
        int cols = 0;
        for (size_t k = 0; k < m; ++k) cols += slots[static_cast<size_t>(all[b + k].slot)].decisions[static_cast<size_t>(all[b + k].decision)].n;
        Eigen::MatrixXf f(kOpeningFeatures, cols), vin(kOpeningValueFeatures, static_cast<Eigen::Index>(m));
        Eigen::VectorXf adv(static_cast<Eigen::Index>(m)), ret(static_cast<Eigen::Index>(m));
        int c0 = 0;
        for (size_t k = 0; k < m; ++k) {
          const Slot& s = slots[static_cast<size_t>(all[b + k].slot)];
          const Decision& d = s.decisions[static_cast<size_t>(all[b + k].decision)];
          f.middleCols(c0, d.n) = Eigen::Map<const Eigen::MatrixXf>(s.features.data() + static_cast<size_t>(d.col) * kOpeningFeatures, kOpeningFeatures, d.n);
          vin.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXf>(
              s.value_in.data() + static_cast<size_t>(all[b + k].decision) * kOpeningValueFeatures, kOpeningValueFeatures);
          adv(static_cast<Eigen::Index>(k)) = d.advantage;
          ret(static_cast<Eigen::Index>(k)) = d.ret;
          c0 += d.n;
        }
        normalize_advantages(adv);
        const Eigen::VectorXf logits = scorer.forward(f, cache);
        Eigen::VectorXf d_logits = Eigen::VectorXf::Zero(cols);
        c0 = 0;
        const float inv_m = 1.0f / static_cast<float>(m);
        for (size_t k = 0; k < m; ++k) {
          const Decision& d = slots[static_cast<size_t>(all[b + k].slot)].decisions[static_cast<size_t>(all[b + k].decision)];
          float h = 0.0f;
          opening_choice_loss(std::span<const float>(logits.data() + c0, static_cast<size_t>(d.n)), d.chosen, d.logp,
                              adv(static_cast<Eigen::Index>(k)), static_cast<float>(cfg.clip),
                              static_cast<float>(cfg.entropy_coef),
                              std::span<float>(d_logits.data() + c0, static_cast<size_t>(d.n)), &h);
          d_logits.segment(c0, d.n) *= inv_m;
          entropy_sum += h;
          ++entropy_n;
          c0 += d.n;
        }
        Eigen::VectorXf g_actor;
        scorer.backward(cache, d_logits, g_actor);
        const Eigen::MatrixXf& v = critic.forward(vin, critic_cache);
        const Eigen::MatrixXf d_v = (static_cast<float>(cfg.value_coef) * inv_m) * (v.row(0).transpose() - ret).transpose();
        Eigen::VectorXf g_critic;
        critic.backward(critic_cache, d_v, g_critic);
        const float norm = std::sqrt(g_actor.squaredNorm() + g_critic.squaredNorm());
        if (norm > cfg.max_grad_norm) {
          const float scale = static_cast<float>(cfg.max_grad_norm) / norm;
          g_actor *= scale;
          g_critic *= scale;
        }
        ++adam_t;
        Eigen::VectorXf params = scorer.params();
        actor_adam.step(params, g_actor, lr, adam_t);
        scorer.set_params(params);
        critic_adam.step(critic.params(), g_critic, lr, adam_t);
      }
    }
    p.entropy = entropy_n > 0 ? entropy_sum / static_cast<double>(entropy_n) : 0.0;
    if (progress) progress(p);
    done_updates = u + 1;
    if (stop != nullptr && stop->load()) break;
  }
  checkpoint::OpeningPolicy out = scorer.to_proto();
  for (const int s : critic.sizes()) out.mutable_critic()->add_sizes(s);
  for (Eigen::Index i = 0; i < critic.params().size(); ++i) out.mutable_critic()->add_params(critic.params()(i));
  out.set_env_steps(per_update * done_updates);
  return out;
}

}  // namespace mapless
