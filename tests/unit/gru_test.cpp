#include "mapless/agent/gru.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mapless {
namespace {

using MatrixD = Eigen::MatrixXd;
using VectorD = Eigen::VectorXd;

MatrixD random_matrix(int rows, int cols, Rng& rng) {
  MatrixD m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = rng.normal();
  }
  return m;
}

double rel_err(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(a) + std::abs(b)); }

// Three sequences of five steps; sequence 1 starts an episode at step 2, sequence 2 at step 0.
struct Sequences {
  static constexpr int kBatch = 3, kSteps = 5;
  std::vector<std::uint8_t> starts = std::vector<std::uint8_t>(kBatch * kSteps, 0);
  Sequences() {
    starts[2 * kBatch + 1] = 1;
    starts[0 * kBatch + 2] = 1;
  }
};

TEST(Gru, BackwardThroughTimeMatchesCentralFiniteDifferences) {
  Rng rng(1);
  Gru<double> gru(4, 6);
  gru.init_uniform(rng);
  for (int i = 0; i < gru.num_params(); ++i) gru.params()(i) += 0.3 * rng.normal();  // off the small-weight regime
  const Sequences seq;
  const MatrixD x = random_matrix(4, Sequences::kBatch * Sequences::kSteps, rng);
  const MatrixD h0 = random_matrix(6, Sequences::kBatch, rng);
  const MatrixD w = random_matrix(6, Sequences::kBatch * Sequences::kSteps, rng);  // loss = sum(w .* states)
  Gru<double>::Cache cache;
  auto loss = [&](const MatrixD& in) { return (gru.forward(in, h0, seq.starts, cache).array() * w.array()).sum(); };
  loss(x);
  VectorD grad;
  MatrixD d_x;
  gru.backward(cache, w, grad, &d_x);
  const double h = 1e-6;
  double worst = 0;
  for (int i = 0; i < gru.num_params(); ++i) {
    const double keep = gru.params()(i);
    gru.params()(i) = keep + h;
    const double up = loss(x);
    gru.params()(i) = keep - h;
    const double down = loss(x);
    gru.params()(i) = keep;
    worst = std::max(worst, rel_err(grad(i), (up - down) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-6);
  double worst_x = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    MatrixD xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    worst_x = std::max(worst_x, rel_err(d_x(i), (loss(xp) - loss(xm)) / (2 * h)));
  }
  EXPECT_LT(worst_x, 1e-6);
}

TEST(Gru, AStartCutsTheSequenceFromWhatCameBefore) {
  Rng rng(2);
  Gru<double> gru(3, 5);
  gru.init_uniform(rng);
  const Sequences seq;
  MatrixD x = random_matrix(3, Sequences::kBatch * Sequences::kSteps, rng);
  const MatrixD h0 = random_matrix(5, Sequences::kBatch, rng);
  Gru<double>::Cache cache;
  const MatrixD before = gru.forward(x, h0, seq.starts, cache);
  // Sequence 1 restarts at step 2: its inputs before that, and h0, leave its later states alone;
  // sequence 0 has no start, so the same change reaches its last state.
  MatrixD x2 = x;
  MatrixD h02 = h0;
  for (int t = 0; t < 2; ++t) {
    x2.col(t * Sequences::kBatch + 1).array() += 1.0;
    x2.col(t * Sequences::kBatch + 0).array() += 1.0;
  }
  h02.col(1).array() += 1.0;
  h02.col(2).array() += 1.0;  // sequence 2 starts at step 0: h0 never counts
  const MatrixD after = gru.forward(x2, h02, seq.starts, cache);
  for (int t = 2; t < Sequences::kSteps; ++t) {
    EXPECT_TRUE(after.col(t * Sequences::kBatch + 1).isApprox(before.col(t * Sequences::kBatch + 1))) << t;
  }
  for (int t = 0; t < Sequences::kSteps; ++t) {
    EXPECT_TRUE(after.col(t * Sequences::kBatch + 2).isApprox(before.col(t * Sequences::kBatch + 2))) << t;
  }
  EXPECT_GT((after.col(4 * Sequences::kBatch) - before.col(4 * Sequences::kBatch)).norm(), 1e-6);
  // And no gradient crosses the start: sequence 1's inputs before step 2 get none from later losses.
  MatrixD w = MatrixD::Zero(5, Sequences::kBatch * Sequences::kSteps);
  for (int t = 2; t < Sequences::kSteps; ++t) w.col(t * Sequences::kBatch + 1).setOnes();
  gru.forward(x, h0, seq.starts, cache);
  VectorD grad;
  MatrixD d_x;
  gru.backward(cache, w, grad, &d_x);
  EXPECT_EQ(d_x.col(0 * Sequences::kBatch + 1).norm(), 0.0);
  EXPECT_EQ(d_x.col(1 * Sequences::kBatch + 1).norm(), 0.0);
  EXPECT_GT(d_x.col(2 * Sequences::kBatch + 1).norm(), 0.0);
}

TEST(Gru, StepOneEqualsTheBatchedForward) {
  Rng rng(3);
  Gru<float> gru(7, 8);
  gru.init_uniform(rng);
  const Sequences seq;
  const int cols = Sequences::kBatch * Sequences::kSteps;
  Eigen::MatrixXf x(7, cols);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = static_cast<float>(rng.normal());
  Eigen::MatrixXf h0(8, Sequences::kBatch);
  for (Eigen::Index i = 0; i < h0.size(); ++i) h0(i) = static_cast<float>(rng.normal());
  Gru<float>::Cache cache;
  const Eigen::MatrixXf batched = gru.forward(x, h0, seq.starts, cache);
  Gru<float>::Workspace ws;
  for (int b = 0; b < Sequences::kBatch; ++b) {
    Eigen::VectorXf h = h0.col(b);
    for (int t = 0; t < Sequences::kSteps; ++t) {
      const int c = t * Sequences::kBatch + b;
      if (seq.starts[static_cast<size_t>(c)]) h.setZero();
      gru.step_one({x.col(c).data(), 7}, {h.data(), 8}, ws);
      EXPECT_LT((h - batched.col(c)).cwiseAbs().maxCoeff(), 1e-5f) << b << " " << t;
    }
  }
}

TEST(Gru, BadSizesAreRefused) {
  EXPECT_THROW(Gru<float>(0, 4), BuildError);
  EXPECT_THROW(Gru<float>(4, 0), BuildError);
  Gru<float> gru(2, 3);
  Gru<float>::Cache cache;
  const std::vector<std::uint8_t> starts(4, 0);
  EXPECT_THROW(gru.forward(Eigen::MatrixXf::Zero(2, 4), Eigen::MatrixXf::Zero(3, 3), starts, cache), std::logic_error);
  EXPECT_THROW(gru.forward(Eigen::MatrixXf::Zero(2, 4), Eigen::MatrixXf::Zero(3, 2), std::vector<std::uint8_t>(3, 0), cache),
               std::logic_error);
  EXPECT_EQ(gru.num_params(), 3 * 3 * (2 + 3 + 2));
}

}  // namespace
}  // namespace mapless
