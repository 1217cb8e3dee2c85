#include "mapless/trainer/ppo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "mapless/trainer/worker_pool.hpp"

namespace mapless {
namespace {

using MatrixD = Eigen::MatrixXd;
using VectorD = Eigen::VectorXd;

double rel_err(double a, double b) { return std::abs(a - b) / std::max({1e-8, std::abs(a), std::abs(b)}); }

MatrixD random_matrix(int r, int c, Rng& rng) {
  MatrixD m(r, c);
  for (int j = 0; j < c; ++j) {
    for (int i = 0; i < r; ++i) m(i, j) = rng.normal();
  }
  return m;
}

TEST(Mlp, BackwardMatchesCentralFiniteDifferences) {
  Rng rng(1);
  Mlp<double> mlp({5, 7, 6, 3});
  mlp.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  for (int i = 0; i < mlp.num_params(); ++i) mlp.params()(i) += 0.1 * rng.normal();  // non-zero biases too
  const MatrixD x = random_matrix(5, 4, rng);
  const MatrixD w = random_matrix(3, 4, rng);  // loss = sum(w .* output)
  Mlp<double>::Cache cache;
  mlp.forward(x, cache);
  VectorD grad;
  mlp.backward(cache, w, grad);
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < mlp.num_params(); ++i) {
    const double keep = mlp.params()(i);
    mlp.params()(i) = keep + h;
    const double up = (mlp.forward(x, cache).array() * w.array()).sum();
    mlp.params()(i) = keep - h;
    const double down = (mlp.forward(x, cache).array() * w.array()).sum();
    mlp.params()(i) = keep;
    worst = std::max(worst, rel_err(grad(i), (up - down) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-6);
  // And with respect to the inputs, for a layer below it.
  MatrixD d_x;
  mlp.forward(x, cache);
  mlp.backward(cache, w, grad, &d_x);
  double worst_x = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    MatrixD xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double up = (mlp.forward(xp, cache).array() * w.array()).sum();
    const double down = (mlp.forward(xm, cache).array() * w.array()).sum();
    worst_x = std::max(worst_x, rel_err(d_x(i), (up - down) / (2 * h)));
  }
  EXPECT_LT(worst_x, 1e-6);
}

TEST(Mlp, OrthogonalInitHasOrthonormalRowsOrColumnsScaledByGain) {
  Rng rng(2);
  Mlp<double> mlp({10, 4, 6});
  mlp.init_orthogonal(rng, 2.0, 0.5);
  const MatrixD w0 = mlp.weight(0);  // 4 x 10: orthonormal rows times 2
  EXPECT_TRUE((w0 * w0.transpose()).isApprox(4.0 * MatrixD::Identity(4, 4), 1e-9));
  const MatrixD w1 = mlp.weight(1);  // 6 x 4: orthonormal columns times 0.5
  EXPECT_TRUE((w1.transpose() * w1).isApprox(0.25 * MatrixD::Identity(4, 4), 1e-9));
  EXPECT_EQ(mlp.bias(0).norm(), 0.0);
}

TEST(Mlp, ForwardOneEqualsTheBatchedForward) {
  Rng rng(3);
  Mlp<float> mlp({6, 8, 8, 4});
  mlp.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(6, 3);
  Mlp<float>::Cache cache;
  const Eigen::MatrixXf y = mlp.forward(x, cache);
  Mlp<float>::Workspace ws;
  std::vector<float> out(4);
  for (int c = 0; c < 3; ++c) {
    mlp.forward_one({x.data() + 6 * c, 6}, out, ws);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(out[static_cast<size_t>(i)], y(i, c), 1e-6);
  }
}

// Loss of the actor and critic on a fixed minibatch, as a function of their parameters.
struct PpoProblem {
  Mlp<double> actor{{6, 8, 8, 4}}, critic{{6, 8, 8, 1}};
  MatrixD states;
  std::vector<int> actions;
  VectorD old_logprob, adv, ret, old_v;
  std::vector<std::int8_t> teacher;  // empty: no teacher
  config::PpoConfig cfg;

  explicit PpoProblem(std::uint64_t seed, int n = 16) {
    Rng rng(seed);
    actor.init_orthogonal(rng, std::sqrt(2.0), 1.0);
    critic.init_orthogonal(rng, std::sqrt(2.0), 1.0);
    states = random_matrix(6, n, rng);
    Mlp<double>::Cache c;
    const MatrixD logp = log_softmax<double>(actor.forward(states, c));
    const MatrixD v = critic.forward(states, c);
    actions.resize(static_cast<size_t>(n));
    old_logprob.resize(n);
    adv.resize(n);
    ret.resize(n);
    old_v.resize(n);
    for (int i = 0; i < n; ++i) {
      actions[static_cast<size_t>(i)] = static_cast<int>(rng.uniform_int(4));
      // Ratios spread over both sides of the clip range; keep away from the kinks at 1 +- 0.2.
      double shift;
      do {
        shift = 0.25 * rng.normal();
      } while (std::abs(std::abs(std::exp(-shift) - 1) - 0.2) < 0.02);  // sd 0.25: some clipped, most not
      old_logprob(i) = logp(actions[static_cast<size_t>(i)], i) + shift;
      adv(i) = rng.normal();
      ret(i) = rng.normal();
      double dv;
      do {
        dv = 0.4 * rng.normal();
      } while (std::abs(std::abs(dv) - 0.2) < 0.02);
      old_v(i) = v(0, i) - dv;
    }
  }
  double loss() const {
    Mlp<double>::Cache c;
    const MatrixD logits = actor.forward(states, c);
    const VectorD values = critic.forward(states, c).row(0).transpose();
    return ppo_loss<double>(logits, values, actions, old_logprob, adv, ret, old_v, cfg, 0, teacher).loss;
  }
};

TEST(PpoLoss, GradientMatchesCentralFiniteDifferences) {
  for (bool clip_vloss : {true, false}) {
    PpoProblem p(4);
    p.cfg.set_clip_vloss(clip_vloss);
    Mlp<double>::Cache ca, cc;
    const MatrixD logits = p.actor.forward(p.states, ca);
    const VectorD values = p.critic.forward(p.states, cc).row(0).transpose();
    const auto l = ppo_loss<double>(logits, values, p.actions, p.old_logprob, p.adv, p.ret, p.old_v, p.cfg);
    EXPECT_GT(l.stats.clip_fraction, 0.1);  // both branches are exercised
    EXPECT_LT(l.stats.clip_fraction, 0.9);
    VectorD ga, gc;
    p.actor.backward(ca, l.d_logits, ga);
    p.critic.backward(cc, l.d_values.transpose(), gc);
    const double h = 1e-6;
    double worst = 0;
    for (auto [net, grad] : {std::pair{&p.actor, &ga}, std::pair{&p.critic, &gc}}) {
      for (int i = 0; i < net->num_params(); ++i) {
        const double keep = net->params()(i);
        net->params()(i) = keep + h;
        const double up = p.loss();
        net->params()(i) = keep - h;
        const double down = p.loss();
        net->params()(i) = keep;
        worst = std::max(worst, rel_err((*grad)(i), (up - down) / (2 * h)));
      }
    }
    EXPECT_LT(worst, 1e-6) << "clip_vloss " << clip_vloss;
  }
}

TEST(PpoLoss, ATeachersCrossEntropyAddsToTheLossWithItsGradient) {
  // Given a minibatch where a teacher labels most transitions (-1: no label),
  PpoProblem p(6);
  Rng rng(17);
  p.teacher.resize(p.actions.size());
  for (auto& t : p.teacher) t = static_cast<std::int8_t>(static_cast<int>(rng.uniform_int(5)) - 1);
  p.cfg.set_teacher_coef(2.0);
  Mlp<double>::Cache ca, cc;
  const MatrixD logits = p.actor.forward(p.states, ca);
  const VectorD values = p.critic.forward(p.states, cc).row(0).transpose();
  // when the loss is computed with and without the teacher,
  const auto with = ppo_loss<double>(logits, values, p.actions, p.old_logprob, p.adv, p.ret, p.old_v, p.cfg, 0, p.teacher);
  const auto without = ppo_loss<double>(logits, values, p.actions, p.old_logprob, p.adv, p.ret, p.old_v, p.cfg);
  // then it gains teacher_coef times the mean cross-entropy of the labelled moves,
  const MatrixD logp = log_softmax<double>(logits);
  double ce = 0, agree = 0;
  int labelled = 0;
  for (size_t i = 0; i < p.teacher.size(); ++i) {
    if (p.teacher[i] < 0) continue;
    ++labelled;
    ce -= logp(p.teacher[i], static_cast<Eigen::Index>(i));
    Eigen::Index best = 0;
    logp.col(static_cast<Eigen::Index>(i)).maxCoeff(&best);
    agree += best == p.teacher[i] ? 1 : 0;
  }
  ASSERT_GT(labelled, 4);
  ASSERT_LT(labelled, 16);
  const double n = static_cast<double>(p.teacher.size());
  EXPECT_NEAR(with.loss - without.loss, 2.0 * ce / n, 1e-12);
  EXPECT_NEAR(with.stats.teacher_loss, ce / n, 1e-12);
  EXPECT_NEAR(with.stats.teacher_agreement, agree / n, 1e-12);
  EXPECT_EQ(without.stats.teacher_loss, 0.0);
  EXPECT_EQ(with.stats.policy_loss, without.stats.policy_loss);
  // and its gradient is the loss's (central finite differences over the actor's parameters).
  VectorD ga;
  p.actor.backward(ca, with.d_logits, ga);
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < p.actor.num_params(); ++i) {
    const double keep = p.actor.params()(i);
    p.actor.params()(i) = keep + h;
    const double up = p.loss();
    p.actor.params()(i) = keep - h;
    const double down = p.loss();
    p.actor.params()(i) = keep;
    // Relative to at least 1e-3: the loss is near 3 here, so a difference quotient carries about
    // 3e-10 of rounding, which a parameter with a tiny gradient would read as a large relative error.
    const double fd = (up - down) / (2 * h);
    worst = std::max(worst, std::abs(ga(i) - fd) / std::max({1e-3, std::abs(ga(i)), std::abs(fd)}));
  }
  EXPECT_LT(worst, 1e-6);
  // A teacher_coef of 0 ignores the labels.
  p.cfg.set_teacher_coef(0.0);
  const auto off = ppo_loss<double>(logits, values, p.actions, p.old_logprob, p.adv, p.ret, p.old_v, p.cfg, 0, p.teacher);
  EXPECT_EQ(off.loss, without.loss);
  EXPECT_EQ(off.d_logits, without.d_logits);
}

TEST(PpoLoss, AtRatioOneThePolicyLossIsMinusTheMeanAdvantage) {
  PpoProblem p(5);
  Mlp<double>::Cache c;
  const MatrixD logits = p.actor.forward(p.states, c);
  const MatrixD logp = log_softmax<double>(logits);
  for (int i = 0; i < p.states.cols(); ++i) p.old_logprob(i) = logp(p.actions[static_cast<size_t>(i)], i);
  p.cfg.set_norm_adv(false);
  const VectorD values = p.critic.forward(p.states, c).row(0).transpose();
  const auto l = ppo_loss<double>(logits, values, p.actions, p.old_logprob, p.adv, p.ret, p.old_v, p.cfg);
  EXPECT_NEAR(l.stats.policy_loss, -p.adv.mean(), 1e-12);
  EXPECT_NEAR(l.stats.approx_kl, 0.0, 1e-12);
  EXPECT_EQ(l.stats.clip_fraction, 0.0);
  EXPECT_GT(l.stats.entropy, 0.0);
  EXPECT_LE(l.stats.entropy, std::log(4.0) + 1e-12);
}

TEST(Gae, MatchesAHandComputedExample) {
  // One env, 3 steps, gamma 0.9, lambda 0.8; the second transition ends its episode.
  const float rewards[] = {1.0f, 0.0f, 2.0f};
  const float values[] = {0.5f, 0.2f, 0.1f};
  const std::uint8_t dones[] = {0, 1, 0};
  const float last[] = {0.4f};
  float adv[3], ret[3];
  compute_gae(3, 1, rewards, values, dones, last, 0.9, 0.8, adv, ret);
  // t=2: 2 + 0.9*0.4 - 0.1 = 2.26; t=1: -0.2 (terminal); t=0: 1 + 0.9*0.2 - 0.5 + 0.72*(-0.2) = 0.536.
  EXPECT_NEAR(adv[2], 2.26, 1e-6);
  EXPECT_NEAR(adv[1], -0.2, 1e-6);
  EXPECT_NEAR(adv[0], 0.536, 1e-6);
  EXPECT_NEAR(ret[0], 1.036, 1e-6);
  EXPECT_NEAR(ret[1], 0.0, 1e-6);
  EXPECT_NEAR(ret[2], 2.36, 1e-6);
}

TEST(Gae, EnvironmentsAreIndependentInStepMajorLayout) {
  // Two envs interleaved: env 0 rewards 1 then 0, env 1 rewards 0 then 1, no dones, gamma 1, lambda 1.
  const float rewards[] = {1, 0, 0, 1};
  const float values[] = {0, 0, 0, 0};
  const std::uint8_t dones[] = {0, 0, 0, 0};
  const float last[] = {0, 0};
  float adv[4], ret[4];
  compute_gae(2, 2, rewards, values, dones, last, 1.0, 1.0, adv, ret);
  EXPECT_FLOAT_EQ(adv[0], 1.0f);  // env 0, t 0
  EXPECT_FLOAT_EQ(adv[2], 0.0f);  // env 0, t 1
  EXPECT_FLOAT_EQ(adv[1], 1.0f);  // env 1, t 0
  EXPECT_FLOAT_EQ(adv[3], 1.0f);  // env 1, t 1
}

TEST(Adam, FirstStepMovesEachParameterByTheLearningRate) {
  Eigen::VectorXf p = Eigen::VectorXf::Zero(3), g(3);
  g << 2.0f, -0.5f, 0.0f;
  Adam adam(3, 1e-8);
  adam.step(p, g, 0.1, 1);
  EXPECT_NEAR(p(0), -0.1f, 1e-5);
  EXPECT_NEAR(p(1), 0.1f, 1e-5);
  EXPECT_EQ(p(2), 0.0f);
}

// A rollout of `n` random transitions, some with masked moves.
Rollout random_rollout(int state_size, int n, Rng& rng) {
  Rollout ro;
  ro.resize(state_size, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < state_size; ++i) ro.states(i, j) = static_cast<float>(rng.normal());
    ro.actions[static_cast<size_t>(j)] = static_cast<int>(rng.uniform_int(4));
    ro.masks[static_cast<size_t>(j)] = j % 3 == 0 ? static_cast<std::uint8_t>(0x1 | (1u << ro.actions[static_cast<size_t>(j)])) : 0xF;
    ro.logprobs(j) = static_cast<float>(-1.4 + 0.3 * rng.normal());
    ro.values(j) = static_cast<float>(rng.normal());
    ro.advantages(j) = static_cast<float>(rng.normal());
    ro.returns(j) = static_cast<float>(5.0 * rng.normal());
  }
  return ro;
}

TEST(Adam, SlicesOfAStepGiveTheWholeStepToTheBit) {
  Rng rng(3);
  Eigen::VectorXf p0(1001), g(1001);
  for (Eigen::Index i = 0; i < p0.size(); ++i) {
    p0(i) = static_cast<float>(rng.normal());
    g(i) = static_cast<float>(rng.normal());
  }
  Adam whole(1001, 1e-5), sliced(1001, 1e-5);
  Eigen::VectorXf pw = p0, ps = p0;
  for (long t = 1; t <= 3; ++t) {
    whole.step(pw, g, 1e-3, t);
    sliced.step(ps, g, 1e-3, t, 0, 400);
    sliced.step(ps, g, 1e-3, t, 400, 601);
  }
  EXPECT_TRUE(pw == ps);
  EXPECT_TRUE(whole.m() == sliced.m());
  EXPECT_TRUE(whole.v() == sliced.v());
  EXPECT_FALSE(pw == p0);
}

TEST(PpoLearner, TheSameThreadCountGivesTheSameWeightsToTheBit) {
  // Given two learners from the same seed, when both make the same updates with their minibatches
  // split over the same number of threads, then every weight, Adam moment and statistic is equal.
  for (int threads : {1, 2, 3}) {
    config::PpoConfig c;
    PpoLearner a(108, c, 11), b(108, c, 11);
    WorkerPool pa(threads), pb(threads);
    Rng data(5);
    for (int u = 0; u < 3; ++u) {
      const Rollout ro = random_rollout(108, 512, data);
      Rng ra(100 + static_cast<std::uint64_t>(u)), rb(100 + static_cast<std::uint64_t>(u));
      const PpoStats sa = a.update(ro, 2.5e-4, ra, &pa), sb = b.update(ro, 2.5e-4, rb, &pb);
      EXPECT_EQ(sa.policy_loss, sb.policy_loss);
      EXPECT_EQ(sa.value_loss, sb.value_loss);
      EXPECT_EQ(sa.grad_norm, sb.grad_norm);
      EXPECT_EQ(sa.approx_kl, sb.approx_kl);
    }
    EXPECT_TRUE(a.actor().params() == b.actor().params()) << threads;
    EXPECT_TRUE(a.critic().params() == b.critic().params()) << threads;
    EXPECT_TRUE(a.actor_adam().m() == b.actor_adam().m()) << threads;
    EXPECT_TRUE(a.critic_adam().v() == b.critic_adam().v()) << threads;
    EXPECT_GT((a.actor().params() - PpoLearner(108, c, 11).actor().params()).norm(), 0.0f);  // it learned
  }
}

TEST(PpoLearner, ACriticWithInputsOfItsOwnLearnsFromThem) {
  // Given returns that only an input the actor does not see explains (critic_states = the state
  // and one more number),
  config::PpoConfig c;
  c.set_learning_rate(3e-3);
  Rng data(7);
  PpoLearner central(6, c, 3, 7);
  EXPECT_EQ(central.actor().inputs(), 6);
  EXPECT_EQ(central.critic().inputs(), 7);
  WorkerPool pool(2);
  auto value_error = [&](const Rollout& ro) {
    Mlp<float>::Cache cache;
    const Eigen::MatrixXf v = central.critic().forward(ro.critic_states, cache);
    return (v.row(0).transpose() - ro.returns).squaredNorm() / static_cast<float>(ro.size());
  };
  auto rollout = [&] {
    Rollout ro = random_rollout(6, 256, data);
    ro.critic_states.resize(7, 256);
    ro.critic_states.topRows(6) = ro.states;
    for (int j = 0; j < 256; ++j) {
      const float hidden = static_cast<float>(data.normal());
      ro.critic_states(6, j) = hidden;
      ro.returns(j) = 3.0f * hidden;
    }
    return ro;
  };
  const Rollout test = rollout();
  const float before = value_error(test);
  // when it updates on such rollouts,
  for (int u = 0; u < 30; ++u) {
    const Rollout ro = rollout();
    Rng r(static_cast<std::uint64_t>(u));
    central.update(ro, 3e-3, r, &pool);
  }
  // then its critic predicts them from that input: a tenth of the error it started with.
  EXPECT_LT(value_error(test), 0.1f * before) << before;
  // A rollout without the critic's inputs is refused, not read past its end.
  Rollout plain = random_rollout(6, 64, data);
  Rng r(1);
  EXPECT_THROW(central.update(plain, 3e-3, r, &pool), std::logic_error);
  // A copied transition takes its critic inputs along.
  Rollout pooled;
  pooled.resize(6, 1, 7);
  pooled.copy_from(test, 5, 0);
  EXPECT_TRUE(pooled.critic_states.col(0) == test.critic_states.col(5));
}

TEST(PpoLearner, ShardsOverThreadsComputeTheUpdateOfOneThread) {
  // Given the same learner and rollout, when the minibatches are split into 2 or 3 shards instead
  // of 1, then the statistics and the weights after the update agree to float rounding: the shards'
  // gradients sum to the minibatch's (only the order of the sums differs).
  config::PpoConfig c;
  Rng data(5);
  const Rollout ro = random_rollout(108, 512, data);
  PpoLearner one(108, c, 11);
  WorkerPool p1(1);
  Rng r1(100);
  const PpoStats s1 = one.update(ro, 2.5e-4, r1, &p1);
  const Eigen::VectorXf start = PpoLearner(108, c, 11).actor().params();
  for (int threads : {2, 3}) {
    PpoLearner many(108, c, 11);
    WorkerPool pn(threads);
    Rng rn(100);
    const PpoStats sn = many.update(ro, 2.5e-4, rn, &pn);
    EXPECT_NEAR(sn.policy_loss, s1.policy_loss, 1e-5 * std::abs(s1.policy_loss) + 1e-7);
    EXPECT_NEAR(sn.value_loss, s1.value_loss, 1e-5 * s1.value_loss);
    EXPECT_NEAR(sn.entropy, s1.entropy, 1e-5 * s1.entropy);
    EXPECT_NEAR(sn.grad_norm, s1.grad_norm, 1e-4 * s1.grad_norm);
    // The update moved the weights; the two moves agree far below their size.
    const double moved = (one.actor().params() - start).norm();
    EXPECT_GT(moved, 0.0);
    EXPECT_LT((many.actor().params() - one.actor().params()).norm(), 1e-3 * moved) << threads;
    EXPECT_LT((many.critic().params() - one.critic().params()).norm(),
              1e-3 * (one.critic().params() - PpoLearner(108, c, 11).critic().params()).norm())
        << threads;
  }
}

// A random rollout of `sequences` whole sequences of `steps` steps for a core of `hidden` states:
// random starting states, an episode start every few steps, every fifth transition inactive.
TEST(PpoLearner, LearnersUpdatedSideBySideGetTheWeightsEachGetsAlone) {
  // Given three learners of their own networks and a rollout and generator each, when update_each
  // runs them side by side on pools of 1, 2 and 3 threads, then each learner's weights, Adam
  // moments and statistics are those of the same learner updated alone on one thread.
  config::PpoConfig c;
  Rng data(9);
  std::vector<Rollout> rollouts;
  for (int k = 0; k < 3; ++k) rollouts.push_back(random_rollout(108, 256, data));
  const std::vector<double> lrs{2.5e-4, 1e-4, 5e-4};
  std::vector<std::unique_ptr<PpoLearner>> alone;
  std::vector<PpoStats> alone_stats;
  WorkerPool one(1);
  for (int k = 0; k < 3; ++k) {
    alone.push_back(std::make_unique<PpoLearner>(108, c, 20 + static_cast<std::uint64_t>(k)));
    Rng r(40 + static_cast<std::uint64_t>(k));
    alone_stats.push_back(alone.back()->update(rollouts[static_cast<size_t>(k)], lrs[static_cast<size_t>(k)], r, &one));
  }
  for (int threads : {1, 2, 3}) {
    std::vector<std::unique_ptr<PpoLearner>> side;
    std::vector<Rng> rngs;
    std::vector<PpoLearner*> learners;
    std::vector<const Rollout*> ros;
    std::vector<Rng*> rng_ptrs;
    for (int k = 0; k < 3; ++k) {
      side.push_back(std::make_unique<PpoLearner>(108, c, 20 + static_cast<std::uint64_t>(k)));
      rngs.emplace_back(40 + static_cast<std::uint64_t>(k));
    }
    for (int k = 0; k < 3; ++k) {
      learners.push_back(side[static_cast<size_t>(k)].get());
      ros.push_back(&rollouts[static_cast<size_t>(k)]);
      rng_ptrs.push_back(&rngs[static_cast<size_t>(k)]);
    }
    WorkerPool pool(threads);
    const std::vector<PpoStats> stats = update_each(learners, ros, lrs, rng_ptrs, pool);
    ASSERT_EQ(stats.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_TRUE(side[k]->actor().params() == alone[k]->actor().params()) << threads << " threads, learner " << k;
      EXPECT_TRUE(side[k]->critic().params() == alone[k]->critic().params()) << threads << " threads, learner " << k;
      EXPECT_TRUE(side[k]->actor_adam().v() == alone[k]->actor_adam().v()) << threads << " threads, learner " << k;
      EXPECT_EQ(stats[k].policy_loss, alone_stats[k].policy_loss);
      EXPECT_EQ(stats[k].learning_rate, alone_stats[k].learning_rate);
    }
  }
  // The learners differ from each other: a mix-up of rollouts or rates would show.
  EXPECT_FALSE(alone[0]->actor().params() == alone[1]->actor().params());
}

TEST(PpoLearner, UpdateEachRefusesSpansOfDifferentLengthsAndPassesOnAnUpdatesError) {
  config::PpoConfig c;
  PpoLearner a(108, c, 1), b(108, c, 2);
  Rng data(3), ra(1), rb(2);
  const Rollout good = random_rollout(108, 64, data), wrong = random_rollout(50, 64, data);
  WorkerPool pool(2);
  std::vector<PpoLearner*> learners{&a, &b};
  std::vector<const Rollout*> one_rollout{&good};
  std::vector<double> lrs{1e-4, 1e-4};
  std::vector<Rng*> rngs{&ra, &rb};
  EXPECT_THROW(update_each(learners, one_rollout, lrs, rngs, pool), std::logic_error);
  // A rollout that does not fit its learner, on a helper thread: the caller gets update()'s error.
  std::vector<const Rollout*> mixed{&good, &wrong};
  EXPECT_THROW(update_each(learners, mixed, lrs, rngs, pool), std::logic_error);
}

Rollout random_recurrent_rollout(int state_size, int hidden, int sequences, int steps, Rng& rng) {
  Rollout ro = random_rollout(state_size, sequences * steps, rng);
  ro.sequences = sequences;
  ro.core_h0.resize(hidden, sequences);
  for (Eigen::Index i = 0; i < ro.core_h0.size(); ++i) ro.core_h0(i) = static_cast<float>(0.3 * rng.normal());
  ro.starts.resize(static_cast<size_t>(ro.size()));
  ro.active.resize(static_cast<size_t>(ro.size()));
  for (int i = 0; i < ro.size(); ++i) {
    ro.starts[static_cast<size_t>(i)] = rng.uniform_int(7) == 0 ? 1 : 0;
    ro.active[static_cast<size_t>(i)] = i % 5 == 4 ? 0 : 1;
  }
  return ro;
}

// A task that takes memory: an episode of kCueSteps steps shows a cue (+1 or -1) at its first
// step only; at its last step (phase 1) move 0 after +1, move 1 after -1 earns 1, anything else 0.
// A feedforward actor cannot see the cue at the last step (half right at best); a recurrent one
// can carry it. Returns the share of the last `tail` episodes that earned the reward.
// With `logprob_gap`, also the largest difference between the log-probabilities recorded while
// acting step by step and the learner's action_logprobs() of the rollout before each update.
double train_on_the_cue_task(PpoLearner& learner, int updates, int tail, double* logprob_gap = nullptr) {
  constexpr int kCueSteps = 4, kEnvs = 8, kSteps = 16;
  Rng env_rng(11), act_rng(12), update_rng(13);
  Rollout ro;
  ro.resize(2, kSteps * kEnvs);
  const int hd = learner.core().hidden();
  ro.sequences = kEnvs;
  ro.core_h0 = Eigen::MatrixXf::Zero(hd, kEnvs);
  Eigen::MatrixXf h = Eigen::MatrixXf::Zero(hd, kEnvs);
  std::vector<int> step_of(kEnvs, 0);
  std::vector<float> cue(kEnvs);
  for (auto& c : cue) c = env_rng.uniform01() < 0.5 ? 1.0f : -1.0f;
  std::vector<float> rewards(static_cast<size_t>(kSteps * kEnvs));
  std::vector<std::uint8_t> dones(rewards.size());
  std::vector<int> results;
  Gru<float>::Workspace core_ws;
  Mlp<float>::Workspace ws;
  std::vector<float> logits(kNumActions), value(1), in;
  for (int u = 0; u < updates; ++u) {
    ro.core_h0 = h;
    for (int t = 0; t < kSteps; ++t) {
      for (int e = 0; e < kEnvs; ++e) {
        const int i = t * kEnvs + e, k = step_of[static_cast<size_t>(e)];
        const float state[2] = {k == 0 ? cue[static_cast<size_t>(e)] : 0.0f, k == kCueSteps - 1 ? 1.0f : 0.0f};
        ro.states(0, i) = state[0];
        ro.states(1, i) = state[1];
        ro.starts[static_cast<size_t>(i)] = k == 0;
        in.assign(state, state + 2);
        if (hd > 0) {
          auto hc = h.col(e);
          if (k == 0) hc.setZero();
          learner.core().step_one({state, 2}, {hc.data(), static_cast<size_t>(hd)}, core_ws);
          in.insert(in.end(), hc.data(), hc.data() + hd);
        }
        learner.actor().forward_one(in, logits, ws);
        learner.critic().forward_one({state, 2}, value, ws);
        const int a = sample_categorical<float>(logits, act_rng);
        const float m = *std::max_element(logits.begin(), logits.end());
        float z = 0;
        for (float l : logits) z += std::exp(l - m);
        ro.actions[static_cast<size_t>(i)] = a;
        ro.logprobs(i) = logits[static_cast<size_t>(a)] - m - std::log(z);
        ro.values(i) = value[0];
        const bool last = k == kCueSteps - 1;
        const bool right = a == (cue[static_cast<size_t>(e)] > 0 ? 0 : 1);
        rewards[static_cast<size_t>(i)] = last && right ? 1.0f : 0.0f;
        dones[static_cast<size_t>(i)] = last;
        if (last) {
          results.push_back(right);
          cue[static_cast<size_t>(e)] = env_rng.uniform01() < 0.5 ? 1.0f : -1.0f;
        }
        step_of[static_cast<size_t>(e)] = last ? 0 : k + 1;
      }
    }
    std::vector<float> last_values(kEnvs, 0.0f);
    for (int e = 0; e < kEnvs; ++e) {
      const int k = step_of[static_cast<size_t>(e)];
      const float state[2] = {k == 0 ? cue[static_cast<size_t>(e)] : 0.0f, k == kCueSteps - 1 ? 1.0f : 0.0f};
      learner.critic().forward_one({state, 2}, value, ws);
      last_values[static_cast<size_t>(e)] = value[0];
    }
    compute_gae(kSteps, kEnvs, rewards, {ro.values.data(), rewards.size()}, dones, last_values, 0.99, 0.95,
                {ro.advantages.data(), rewards.size()}, {ro.returns.data(), rewards.size()});
    if (logprob_gap != nullptr) {
      *logprob_gap = std::max(*logprob_gap, static_cast<double>((learner.action_logprobs(ro) - ro.logprobs).cwiseAbs().maxCoeff()));
    }
    learner.update(ro, learner.config().learning_rate(), update_rng);
  }
  double right = 0;
  for (size_t i = results.size() - static_cast<size_t>(tail); i < results.size(); ++i) right += results[i];
  return right / tail;
}

config::PpoConfig cue_task_config(int gru_hidden) {
  config::PpoConfig c;
  c.set_learning_rate(3e-3);
  c.set_num_minibatches(2);
  c.mutable_network()->add_hidden(16);
  c.mutable_network()->set_gru_hidden(gru_hidden);
  return c;
}

TEST(PpoLearner, ARecurrentActorLearnsWhatOnlyMemoryTells) {
  PpoLearner feedforward(2, cue_task_config(0), 5);
  PpoLearner recurrent(2, cue_task_config(8), 5);
  ASSERT_TRUE(recurrent.recurrent());
  EXPECT_EQ(recurrent.actor().inputs(), 2 + 8);
  EXPECT_EQ(recurrent.state_size(), 2);
  double ff_gap = 0, rec_gap = 0;
  const double ff = train_on_the_cue_task(feedforward, 150, 200, &ff_gap);
  const double rec = train_on_the_cue_task(recurrent, 150, 200, &rec_gap);
  EXPECT_LT(ff, 0.7) << "a feedforward actor cannot know the cue at the last step";
  EXPECT_GT(rec, 0.9) << "feedforward " << ff;
  // The learner replays the rollout's sequences (from their core states, zeroed at the episode
  // starts) into the decisions that were taken step by step.
  EXPECT_LT(ff_gap, 1e-4);
  EXPECT_LT(rec_gap, 1e-4);
}

TEST(PpoLearner, ActionLogprobsReplayTheSequencesFromTheirStarts) {
  // Given a recurrent rollout taken step by step, when its starts are lost, then the replayed
  // log-probabilities no longer match: the check sees the core's state.
  PpoLearner recurrent(2, cue_task_config(8), 5);
  Rng rng(3);
  recurrent.core().init_uniform(rng);
  double gap = 0;
  train_on_the_cue_task(recurrent, 1, 1, &gap);
  EXPECT_LT(gap, 1e-4);
  Rollout ro = random_recurrent_rollout(2, 8, 4, 6, rng);
  const Eigen::VectorXf with_starts = recurrent.action_logprobs(ro);
  std::fill(ro.starts.begin(), ro.starts.end(), 0);
  EXPECT_GT((recurrent.action_logprobs(ro) - with_starts).cwiseAbs().maxCoeff(), 1e-3);
  ro.sequences = 5;  // 24 transitions do not split in 5 sequences
  EXPECT_THROW(recurrent.action_logprobs(ro), std::logic_error);
}

TEST(PpoLearner, ARecurrentUpdateRefusesARolloutWithoutItsSequences) {
  PpoLearner recurrent(2, cue_task_config(4), 5);
  Rollout ro;
  ro.resize(2, 8);
  Rng rng(1);
  EXPECT_THROW(recurrent.update(ro, 1e-3, rng), std::logic_error);  // no sequences
  ro.sequences = 3;                                                  // 8 transitions do not split in 3
  ro.core_h0 = Eigen::MatrixXf::Zero(4, 3);
  EXPECT_THROW(recurrent.update(ro, 1e-3, rng), std::logic_error);
}

TEST(PpoLearner, ARecurrentUpdateSplitOverThreadsComputesTheUpdateOfOneThread) {
  // Given a recurrent learner and a rollout of 12 sequences (minibatches of 6), when the update
  // runs on 1, 2, 3 and 4 threads (shards of whole sequences: 6, 3, 2 and 1 or 2 per thread), then
  // the statistics and the weights of the core, the actor and the critic agree to float rounding,
  // and the same thread count gives the same weights to the bit.
  config::PpoConfig c = cue_task_config(8);
  Rng data(9);
  const Rollout ro = random_recurrent_rollout(6, 8, 12, 16, data);
  const PpoLearner start(6, c, 3);
  PpoLearner one(6, c, 3);
  WorkerPool p1(1);
  Rng r1(200);
  const PpoStats s1 = one.update(ro, 1e-3, r1, &p1);
  const double core_moved = (one.core().params() - start.core().params()).norm();
  const double actor_moved = (one.actor().params() - start.actor().params()).norm();
  const double critic_moved = (one.critic().params() - start.critic().params()).norm();
  ASSERT_GT(core_moved, 0.0);
  for (int threads : {2, 3, 4}) {
    PpoLearner many(6, c, 3), again(6, c, 3);
    WorkerPool pn(threads);
    Rng rn(200), ra(200);
    const PpoStats sn = many.update(ro, 1e-3, rn, &pn);
    again.update(ro, 1e-3, ra, &pn);
    EXPECT_NEAR(sn.policy_loss, s1.policy_loss, 1e-5 * std::abs(s1.policy_loss) + 1e-7) << threads;
    EXPECT_NEAR(sn.value_loss, s1.value_loss, 1e-5 * s1.value_loss) << threads;
    EXPECT_NEAR(sn.entropy, s1.entropy, 1e-5 * s1.entropy) << threads;
    EXPECT_NEAR(sn.grad_norm, s1.grad_norm, 1e-4 * s1.grad_norm) << threads;
    EXPECT_LT((many.core().params() - one.core().params()).norm(), 1e-3 * core_moved) << threads;
    EXPECT_LT((many.actor().params() - one.actor().params()).norm(), 1e-3 * actor_moved) << threads;
    EXPECT_LT((many.critic().params() - one.critic().params()).norm(), 1e-3 * critic_moved) << threads;
    EXPECT_TRUE(again.core().params() == many.core().params()) << threads;
    EXPECT_TRUE(again.actor().params() == many.actor().params()) << threads;
  }
}

TEST(PpoLearner, ARecurrentUpdateOfNoActiveTransitionLeavesTheWeights) {
  // Given a rollout whose transitions are all inactive (robots out of the episode), when updated
  // on two threads, then no weight moves.
  config::PpoConfig c = cue_task_config(4);
  Rng data(4);
  Rollout ro = random_recurrent_rollout(2, 4, 4, 8, data);
  std::fill(ro.active.begin(), ro.active.end(), 0);
  PpoLearner learner(2, c, 1);
  const PpoLearner start(2, c, 1);
  WorkerPool pool(2);
  Rng rng(1);
  learner.update(ro, 1e-3, rng, &pool);
  EXPECT_TRUE(learner.core().params() == start.core().params());
  EXPECT_TRUE(learner.actor().params() == start.actor().params());
}

TEST(WorkerPool, RunsBothTasksEveryTimeOnTwoThreadsOrInOrderOnOne) {
  for (int threads : {1, 2}) {
    WorkerPool pair(threads);
    EXPECT_EQ(pair.threads(), threads);
    long first = 0, second = 0;
    std::thread::id first_on, second_on;
    std::vector<int> order;
    for (int i = 0; i < 10000; ++i) {
      pair.run([&] { ++first; first_on = std::this_thread::get_id(); },
               [&] { ++second; second_on = std::this_thread::get_id(); });
      ASSERT_EQ(first, second);  // both done when run() returns
    }
    EXPECT_EQ(first, 10000);
    EXPECT_EQ(second_on, std::this_thread::get_id());
    EXPECT_EQ(first_on == std::this_thread::get_id(), threads == 1);
    if (threads == 1) {
      pair.run([&] { order.push_back(1); }, [&] { order.push_back(2); });
      EXPECT_EQ(order, (std::vector<int>{1, 2}));
    }
  }
}

TEST(WorkerPool, RunEachRunsTaskIOnItsOwnThreadEveryTime) {
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    std::vector<long> count(static_cast<size_t>(threads), 0);
    std::vector<std::thread::id> on(static_cast<size_t>(threads));
    for (int round = 0; round < 5000; ++round) {
      pool.run_each([&](int i) {
        ++count[static_cast<size_t>(i)];
        const auto id = std::this_thread::get_id();
        if (round > 0) {
          EXPECT_EQ(on[static_cast<size_t>(i)], id);  // the same thread every time
        }
        on[static_cast<size_t>(i)] = id;
      });
      for (int i = 0; i < threads; ++i) ASSERT_EQ(count[static_cast<size_t>(i)], round + 1);  // all done on return
    }
    EXPECT_EQ(on[0], std::this_thread::get_id());
    for (int i = 1; i < threads; ++i) {
      EXPECT_NE(on[static_cast<size_t>(i)], std::this_thread::get_id());
      for (int j = 0; j < i; ++j) EXPECT_NE(on[static_cast<size_t>(i)], on[static_cast<size_t>(j)]);
    }
  }
}

TEST(WorkerPool, LearnerThreadsZeroMeansTwoOnAMachineWithTwoCoresTrainThreadsZeroEveryCore) {
  EXPECT_EQ(resolve_learner_threads(1), 1);
  EXPECT_EQ(resolve_learner_threads(2), 2);
  EXPECT_EQ(resolve_learner_threads(0), std::thread::hardware_concurrency() >= 2 ? 2 : 1);
  EXPECT_EQ(resolve_train_threads(3), 3);
  EXPECT_EQ(resolve_train_threads(0), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

}  // namespace
}  // namespace mapless
