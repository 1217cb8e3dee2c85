#pragma once
// A gated recurrent unit (Cho et al. 2014, in PyTorch's form) over Eigen, with its exact backward
// pass through time: the recurrent core a policy can carry between decisions. Parameters live in
// one flat vector, like Mlp's. Templated on the scalar: float for training and inference, double
// for gradient checks.

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "mapless/common/rng.hpp"
#include "mapless/common/status.hpp"

namespace mapless {

/// h' = (1 - z) * n + z * h, with r = sigmoid(W_r x + b_r + U_r h + c_r), z = sigmoid(W_z x + b_z +
/// U_z h + c_z), n = tanh(W_n x + b_n + r * (U_n h + c_n)); gates stacked r, z, n.
template <class S>
class Gru {
 public:
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  /// What forward() keeps for backward(); columns step-major (t * batch + b).
  struct Cache {
    Eigen::Index batch = 0;
    std::vector<std::uint8_t> starts;
    Matrix x;       // inputs x steps*batch
    Matrix h_prev;  // hidden x steps*batch: the state each step started from, after resets
    Matrix r, z, n, hn;  // gates, candidate and U_n h + c_n, hidden x steps*batch
    Matrix h;       // hidden x steps*batch: the states after each step
    Matrix gh;      // scratch, 3 hidden x batch
  };

  /// Scratch for step_one(), allocated once.
  struct Workspace {
    Vector gx, gh, h;
  };

  Gru() = default;
  /// A unit of `inputs` inputs and `hidden` states, both >= 1 (BuildError otherwise); zero weights.
  Gru(int inputs, int hidden) : inputs_(inputs), hidden_(hidden) {
    if (inputs < 1 || hidden < 1) throw BuildError("gru: inputs and hidden size must be >= 1");
    params_ = Vector::Zero(num_params());
  }

  int inputs() const { return inputs_; }
  int hidden() const { return hidden_; }
  int num_params() const { return 3 * hidden_ * (inputs_ + hidden_ + 2); }
  Vector& params() { return params_; }
  const Vector& params() const { return params_; }

  // Layout of the flat vector: W (3H x I), U (3H x H), b (3H), c (3H).
  ConstMatrixMap w_x() const { return {params_.data(), 3 * hidden_, inputs_}; }
  MatrixMap w_x() { return {params_.data(), 3 * hidden_, inputs_}; }
  ConstMatrixMap w_h() const { return {params_.data() + u_offset(), 3 * hidden_, hidden_}; }
  MatrixMap w_h() { return {params_.data() + u_offset(), 3 * hidden_, hidden_}; }
  ConstVectorMap b_x() const { return {params_.data() + b_offset(), 3 * hidden_}; }
  VectorMap b_x() { return {params_.data() + b_offset(), 3 * hidden_}; }
  ConstVectorMap b_h() const { return {params_.data() + c_offset(), 3 * hidden_}; }
  VectorMap b_h() { return {params_.data() + c_offset(), 3 * hidden_}; }

  /// PyTorch's initialisation: every parameter uniform in [-1/sqrt(hidden), 1/sqrt(hidden)].
  void init_uniform(Rng& rng) {
    const double k = 1.0 / std::sqrt(static_cast<double>(hidden_));
    for (Eigen::Index i = 0; i < params_.size(); ++i) params_(i) = static_cast<S>((2.0 * rng.uniform01() - 1.0) * k);
  }

  /// Runs `batch` sequences side by side: x is inputs x (steps * batch), columns step-major;
  /// h0 (hidden x batch) the states before step 0; starts[t * batch + b] != 0 zeroes sequence b's
  /// state before step t (an episode's first step). Returns the states after each step,
  /// hidden x (steps * batch), kept in `cache`. Mismatched sizes: std::logic_error.
  const Matrix& forward(const Eigen::Ref<const Matrix>& x, const Eigen::Ref<const Matrix>& h0, std::span<const std::uint8_t> starts,
                        Cache& cache) const {
    const Eigen::Index batch = h0.cols(), cols = x.cols(), hd = hidden_;
    if (cols % batch != 0 || starts.size() != static_cast<size_t>(cols) || h0.rows() != hd || x.rows() != inputs_) {
      throw std::logic_error("gru: forward of mismatched sizes");
    }
    cache.batch = batch;
    cache.starts.assign(starts.begin(), starts.end());
    cache.x = x;
    Matrix gx = w_x() * x;  // 3H x cols, every step's input part at once
    gx.colwise() += b_x();
    cache.h_prev.resize(hd, cols);
    cache.r.resize(hd, cols);
    cache.z.resize(hd, cols);
    cache.n.resize(hd, cols);
    cache.hn.resize(hd, cols);
    cache.h.resize(hd, cols);
    for (Eigen::Index t0 = 0; t0 < cols; t0 += batch) {
      auto hp = cache.h_prev.middleCols(t0, batch);
      hp = t0 == 0 ? Matrix(h0) : Matrix(cache.h.middleCols(t0 - batch, batch));
      for (Eigen::Index b = 0; b < batch; ++b) {
        if (starts[static_cast<size_t>(t0 + b)]) hp.col(b).setZero();
      }
      cache.gh.noalias() = w_h() * hp;
      cache.gh.colwise() += b_h();
      auto r = cache.r.middleCols(t0, batch);
      auto z = cache.z.middleCols(t0, batch);
      auto n = cache.n.middleCols(t0, batch);
      r = sigmoid(gx.block(0, t0, hd, batch) + cache.gh.topRows(hd));
      z = sigmoid(gx.block(hd, t0, hd, batch) + cache.gh.middleRows(hd, hd));
      cache.hn.middleCols(t0, batch) = cache.gh.bottomRows(hd);
      n = (gx.block(2 * hd, t0, hd, batch).array() + r.array() * cache.gh.bottomRows(hd).array()).tanh().matrix();
      cache.h.middleCols(t0, batch) = ((S(1) - z.array()) * n.array() + z.array() * hp.array()).matrix();
    }
    return cache.h;
  }

  /// Gradient of sum(d_h .* h) over the states of the last forward() with respect to the
  /// parameters, written to `grad` (num_params), and with respect to the inputs into *d_x
  /// (inputs x steps*batch) when given. h0 is a constant: no gradient flows into it, and none
  /// flows back across a start.
  void backward(const Cache& cache, const Eigen::Ref<const Matrix>& d_h, Vector& grad, Matrix* d_x = nullptr) const {
    const Eigen::Index batch = cache.batch, cols = cache.h.cols(), hd = hidden_;
    grad = Vector::Zero(num_params());
    MatrixMap g_wx(grad.data(), 3 * hd, inputs_);
    MatrixMap g_wh(grad.data() + u_offset(), 3 * hd, hd);
    VectorMap g_bx(grad.data() + b_offset(), 3 * hd);
    VectorMap g_bh(grad.data() + c_offset(), 3 * hd);
    Matrix d_gx(3 * hd, cols);  // the input part's gradient, every step, for one product at the end
    Matrix carry = Matrix::Zero(hd, batch);  // d loss / d h_t through step t + 1
    Matrix d_gh(3 * hd, batch);
    for (Eigen::Index t0 = cols - batch; t0 >= 0; t0 -= batch) {
      const auto hp = cache.h_prev.middleCols(t0, batch);
      const auto r = cache.r.middleCols(t0, batch).array();
      const auto z = cache.z.middleCols(t0, batch).array();
      const auto n = cache.n.middleCols(t0, batch).array();
      const auto hn = cache.hn.middleCols(t0, batch).array();
      const Matrix dh = d_h.middleCols(t0, batch) + carry;
      const auto dha = dh.array();
      const Matrix dn_pre = (dha * (S(1) - z) * (S(1) - n.square())).matrix();
      const Matrix dz_pre = (dha * (hp.array() - n) * z * (S(1) - z)).matrix();
      const Matrix dr_pre = (dn_pre.array() * hn * r * (S(1) - r)).matrix();
      d_gx.block(0, t0, hd, batch) = dr_pre;
      d_gx.block(hd, t0, hd, batch) = dz_pre;
      d_gx.block(2 * hd, t0, hd, batch) = dn_pre;
      d_gh.topRows(hd) = dr_pre;
      d_gh.middleRows(hd, hd) = dz_pre;
      d_gh.bottomRows(hd) = (dn_pre.array() * r).matrix();
      g_wh.noalias() += d_gh * hp.transpose();
      g_bh += d_gh.rowwise().sum();
      carry = (dha * z).matrix();
      carry.noalias() += w_h().transpose() * d_gh;
      // A start zeroed the state: nothing before it shaped this step.
      for (Eigen::Index b = 0; b < batch; ++b) {
        if (cache.starts[static_cast<size_t>(t0 + b)]) carry.col(b).setZero();
      }
    }
    g_wx.noalias() = d_gx * cache.x.transpose();
    g_bx = d_gx.rowwise().sum();
    if (d_x) d_x->noalias() = w_x().transpose() * d_gx;
  }

  /// One step of one sequence, allocation-free once `ws` has been used: h <- GRU(x, h).
  void step_one(std::span<const S> x, std::span<S> h, Workspace& ws) const {
    const Eigen::Index hd = hidden_;
    VectorMap hv(h.data(), hd);
    ws.gx.resize(3 * hd);
    ws.gh.resize(3 * hd);
    ws.h.resize(hd);
    ws.gx.noalias() = w_x() * ConstVectorMap(x.data(), inputs_);
    ws.gx += b_x();
    ws.gh.noalias() = w_h() * hv;
    ws.gh += b_h();
    for (Eigen::Index i = 0; i < hd; ++i) {
      const S r = S(1) / (S(1) + std::exp(-(ws.gx(i) + ws.gh(i))));
      const S z = S(1) / (S(1) + std::exp(-(ws.gx(hd + i) + ws.gh(hd + i))));
      const S n = std::tanh(ws.gx(2 * hd + i) + r * ws.gh(2 * hd + i));
      ws.h(i) = (S(1) - z) * n + z * hv(i);
    }
    hv = ws.h;
  }

 private:
  template <class E>
  static Matrix sigmoid(const Eigen::MatrixBase<E>& v) {
    return (S(1) / (S(1) + (-v.array()).exp())).matrix();
  }
  Eigen::Index u_offset() const { return static_cast<Eigen::Index>(3) * hidden_ * inputs_; }
  Eigen::Index b_offset() const { return u_offset() + static_cast<Eigen::Index>(3) * hidden_ * hidden_; }
  Eigen::Index c_offset() const { return b_offset() + static_cast<Eigen::Index>(3) * hidden_; }

  int inputs_ = 0, hidden_ = 0;
  Vector params_;
};

}  // namespace mapless
