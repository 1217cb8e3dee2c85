#include "mapless/agent/point_encoder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "mapless/agent/actor.hpp"
#include "mapless/trainer/ppo.hpp"

namespace mapless {
namespace {

using MatrixD = Eigen::MatrixXd;
using VectorD = Eigen::VectorXd;

MatrixD random_matrix(int rows, int cols, Rng& rng, double scale = 1.0) {
  MatrixD m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = scale * rng.normal();
  }
  return m;
}

double rel_err(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(a) + std::abs(b)); }

// A state of 3 numbers, 4 own points from number 3, 5 others' points from number 11, 2 more numbers.
std::vector<PointSet> two_sets() { return {{3, 4}, {11, 5}}; }
constexpr int kState = 3 + 8 + 10 + 2;

TEST(PointEncoder, BackwardMatchesCentralFiniteDifferences) {
  Rng rng(1);
  PointEncoder<double> enc(two_sets(), 3);
  enc.init_orthogonal(rng);
  for (int i = 0; i < enc.num_params(); ++i) enc.params()(i) += 0.1 * rng.normal();  // non-zero biases too
  const MatrixD x = random_matrix(kState, 4, rng, 10.0);                               // points of metres
  const MatrixD w = random_matrix(enc.outputs(), 4, rng);                              // loss = sum(w .* features)
  PointEncoder<double>::Cache cache;
  auto loss = [&] { return (enc.forward(x, cache).array() * w.array()).sum(); };
  loss();
  VectorD grad;
  enc.backward(cache, w, grad);
  ASSERT_EQ(grad.size(), enc.num_params());
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < enc.num_params(); ++i) {
    const double keep = enc.params()(i);
    enc.params()(i) = keep + h;
    const double up = loss();
    enc.params()(i) = keep - h;
    const double down = loss();
    enc.params()(i) = keep;
    worst = std::max(worst, rel_err(grad(i), (up - down) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PointEncoder, TheActorsWholeLossGradientThroughHeadAndEncoderMatchesFiniteDifferences) {
  // The PPO loss of a minibatch through an MLP head over [state | point features], as
  // PpoLearner::update computes it: d loss / d encoder parameters from the head's input gradient.
  Rng rng(2);
  PointEncoder<double> enc(two_sets(), 2);
  enc.init_orthogonal(rng);
  Mlp<double> head({kState + enc.outputs(), 7, kNumActions});
  head.init_orthogonal(rng, std::sqrt(2.0), 1.0);
  for (int i = 0; i < enc.num_params(); ++i) enc.params()(i) += 0.1 * rng.normal();
  const int n = 6;
  const MatrixD x = random_matrix(kState, n, rng, 5.0);
  std::vector<int> actions;
  VectorD old_lp(n), adv(n), ret(n), old_v(n), values(n);
  for (int i = 0; i < n; ++i) {
    actions.push_back(static_cast<int>(rng.uniform_int(kNumActions)));
    old_lp(i) = std::log(0.25) + 0.3 * rng.normal();
    adv(i) = rng.normal();
    ret(i) = rng.normal();
    old_v(i) = values(i) = rng.normal();
  }
  config::PpoConfig c;
  c.set_norm_adv(false);
  PointEncoder<double>::Cache pc;
  Mlp<double>::Cache hc;
  MatrixD in(kState + enc.outputs(), n);
  auto logits = [&] {
    in.topRows(kState) = x;
    in.bottomRows(enc.outputs()) = enc.forward(x, pc);
    return MatrixD(head.forward(in, hc));
  };
  auto loss_of = [&] { return ppo_loss<double>(logits(), values, actions, old_lp, adv, ret, old_v, c).loss; };
  const auto loss = ppo_loss<double>(logits(), values, actions, old_lp, adv, ret, old_v, c);
  VectorD head_grad, grad;
  MatrixD d_in;
  head.backward(hc, loss.d_logits, head_grad, &d_in);
  enc.backward(pc, d_in.bottomRows(enc.outputs()), grad);
  const double h = 1e-6;
  double worst = 0, largest = 0;
  for (int i = 0; i < enc.num_params(); ++i) {
    const double keep = enc.params()(i);
    enc.params()(i) = keep + h;
    const double up = loss_of();
    enc.params()(i) = keep - h;
    const double down = loss_of();
    enc.params()(i) = keep;
    worst = std::max(worst, rel_err(grad(i), (up - down) / (2 * h)));
    largest = std::max(largest, std::abs(grad(i)));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(largest, 1e-4);  // the loss does reach the encoder
}

TEST(PointEncoder, FeaturesDoNotDependOnTheOrderOfPointsWithinASetButOnWhichSetHoldsThem) {
  Rng rng(3);
  PointEncoder<double> enc(two_sets(), 4);
  enc.init_orthogonal(rng);
  const MatrixD x = random_matrix(kState, 1, rng, 5.0);
  PointEncoder<double>::Cache cache;
  const MatrixD before = enc.forward(x, cache);
  // Given the own points reversed and the others' rotated by two,
  MatrixD shuffled = x;
  for (int p = 0; p < 4; ++p) shuffled.block(3 + 2 * p, 0, 2, 1) = x.block(3 + 2 * (3 - p), 0, 2, 1);
  for (int p = 0; p < 5; ++p) shuffled.block(11 + 2 * p, 0, 2, 1) = x.block(11 + 2 * ((p + 2) % 5), 0, 2, 1);
  // then the features are the same;
  EXPECT_LT((enc.forward(shuffled, cache) - before).cwiseAbs().maxCoeff(), 1e-12);
  // a point swapped between the sets changes both sets' features;
  MatrixD swapped = x;
  swapped.block(3, 0, 2, 1) = x.block(11, 0, 2, 1);
  swapped.block(11, 0, 2, 1) = x.block(3, 0, 2, 1);
  const MatrixD after = enc.forward(swapped, cache);
  EXPECT_GT((after.topRows(4) - before.topRows(4)).norm(), 1e-6);
  EXPECT_GT((after.bottomRows(4) - before.bottomRows(4)).norm(), 1e-6);
  // and the numbers outside the sets are not read.
  MatrixD outside = x;
  outside(0, 0) += 1;
  outside(kState - 1, 0) -= 1;
  EXPECT_EQ(enc.forward(outside, cache), before);
}

TEST(PointEncoder, RefusesBadShapesWithAMessage) {
  EXPECT_THROW(PointEncoder<float>({}, 4), BuildError);
  EXPECT_THROW(PointEncoder<float>({{0, 0}}, 4), BuildError);
  EXPECT_THROW(PointEncoder<float>({{-1, 2}}, 4), BuildError);
  EXPECT_THROW(PointEncoder<float>({{0, 2}}, 0), BuildError);
  EXPECT_THROW(PointEncoder<float>({{0, 2}, {4, 1}, {6, 1}, {8, 1}, {10, 1}}, 4), BuildError);
  PointEncoder<float> enc({{2, 3}}, 2);
  EXPECT_EQ(enc.reads_up_to(), 8);
  EXPECT_EQ(enc.outputs(), 2);
  PointEncoder<float>::Cache cache;
  EXPECT_THROW(enc.forward(Eigen::MatrixXf::Zero(7, 1), cache), std::logic_error);
  EXPECT_TRUE(PointEncoder<float>().empty());
  EXPECT_EQ(PointEncoder<float>().outputs(), 0);
}

TEST(PointEncoder, AnActorsDecisionIsTheLearnersBatchedLogitsAndTheUpdateTrainsTheEncoder) {
  // Given a learner of 208 inputs (the two-robot state) with a point encoder over its own 50 and
  // the others' 50 points,
  config::PpoConfig c;
  c.mutable_network()->set_point_features(8);
  const std::vector<PointSet> sets{{8, 50}, {108, 50}};
  PpoLearner learner(208, c, 7, 0, sets);
  ASSERT_EQ(learner.actor().inputs(), 208 + 16);
  Rng rng(4);
  Rollout ro;
  ro.resize(208, 64);
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 208; ++j) ro.states(j, i) = static_cast<float>(j < 8 ? 1 + rng.uniform_int(4) : 3 * rng.normal());
    ro.actions[static_cast<size_t>(i)] = static_cast<int>(rng.uniform_int(kNumActions));
    ro.logprobs(i) = std::log(0.25f);
    ro.values(i) = 0;
    ro.advantages(i) = static_cast<float>(rng.normal());
    ro.returns(i) = static_cast<float>(rng.normal());
  }
  // when an actor of the same weights decides one state at a time,
  Actor actor{learner.actor(), {}, learner.points()};
  Actor::Workspace ws;
  Mlp<float>::Cache hc;
  PointEncoder<float>::Cache pc;
  Eigen::MatrixXf head_in;
  const Eigen::MatrixXf batched = learner.feedforward_logits(ro.states, hc, pc, head_in);
  std::vector<float> logits(kNumActions);
  for (int i = 0; i < 64; ++i) {
    actor.decide({ro.states.col(i).data(), 208}, {}, logits, ws);
    for (int a = 0; a < kNumActions; ++a) EXPECT_NEAR(logits[static_cast<size_t>(a)], batched(a, i), 1e-5) << i;
  }
  EXPECT_EQ(actor.state_size(), 208);
  // then its logits are the learner's, and an update moves the encoder's weights as well.
  const Eigen::VectorXf before = learner.points().params();
  Rng update_rng(5);
  learner.update(ro, 1e-3, update_rng);
  EXPECT_GT((learner.points().params() - before).norm(), 0.0f);
}

TEST(PointEncoder, AnUpdateSplitOverThreadsComputesTheUpdateOfOneThread) {
  config::PpoConfig c;
  c.mutable_network()->set_point_features(4);
  const std::vector<PointSet> sets{{8, 50}};
  Rng data(6);
  Rollout ro;
  ro.resize(108, 256);
  for (int i = 0; i < 256; ++i) {
    for (int j = 0; j < 108; ++j) ro.states(j, i) = static_cast<float>(2 * data.normal());
    ro.actions[static_cast<size_t>(i)] = static_cast<int>(data.uniform_int(kNumActions));
    ro.logprobs(i) = std::log(0.25f);
    ro.values(i) = 0;
    ro.advantages(i) = static_cast<float>(data.normal());
    ro.returns(i) = static_cast<float>(data.normal());
  }
  const Eigen::VectorXf start = PpoLearner(108, c, 11, 0, sets).points().params();
  PpoLearner one(108, c, 11, 0, sets);
  WorkerPool p1(1);
  Rng r1(100);
  one.update(ro, 1e-3, r1, &p1);
  const double moved = (one.points().params() - start).norm();
  ASSERT_GT(moved, 0.0);
  for (int threads : {2, 3}) {
    PpoLearner many(108, c, 11, 0, sets);
    WorkerPool pn(threads);
    Rng rn(100);
    many.update(ro, 1e-3, rn, &pn);
    EXPECT_LT((many.points().params() - one.points().params()).norm(), 1e-3 * moved) << threads;
    EXPECT_LT((many.actor().params() - one.actor().params()).norm(),
              1e-3 * (one.actor().params() - PpoLearner(108, c, 11, 0, sets).actor().params()).norm())
        << threads;
  }
}

TEST(PointEncoder, ALearnerRefusesAnEncoderWithoutPointsOrWithACore) {
  config::PpoConfig c;
  c.mutable_network()->set_point_features(4);
  EXPECT_THROW(PpoLearner(108, c, 1), BuildError);
  EXPECT_THROW(PpoLearner(108, c, 1, 0, {{60, 50}}), BuildError);  // past the state's end
  c.mutable_network()->set_gru_hidden(8);
  EXPECT_THROW(PpoLearner(108, c, 1, 0, {{8, 50}}), BuildError);
}

}  // namespace
}  // namespace mapless
