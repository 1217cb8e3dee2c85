#pragma once
// A multi-layer perceptron with tanh hidden layers and a linear head, over Eigen, with its
// exact backward pass. Parameters live in one flat vector (for Adam, norm clipping, checkpoints).
// Templated on the scalar: float for training and inference, double for gradient checks.

#include <Eigen/Dense>
#include <Eigen/QR>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "mapless/common/rng.hpp"
#include "mapless/common/status.hpp"

namespace mapless {

template <class S>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  /// Activations kept by forward() for backward(): layer inputs and the output.
  struct Cache {
    std::vector<Matrix> a;  // a[0] = input (in x batch), a[l] = output of layer l
    // backward()'s deltas, d[l] = gradient at layer l's output (outputs of l x batch): kept so
    // that a batch of the size of the last allocates nothing (fresh pages fault on every update).
    std::vector<Matrix> d;
  };

  /// Scratch for single-sample forward passes, allocated once.
  struct Workspace {
    std::vector<Vector> a;
  };

  Mlp() = default;
  /// `sizes` = {inputs, hidden..., outputs}; every size >= 1. Throws BuildError otherwise.
  explicit Mlp(std::vector<int> sizes) : sizes_(std::move(sizes)) {
    if (sizes_.size() < 2) throw BuildError("mlp: needs at least an input and an output size");
    int offset = 0;
    for (size_t l = 0; l + 1 < sizes_.size(); ++l) {
      if (sizes_[l] < 1 || sizes_[l + 1] < 1) throw BuildError("mlp: layer sizes must be >= 1");
      w_offset_.push_back(offset);
      offset += sizes_[l + 1] * sizes_[l];
      b_offset_.push_back(offset);
      offset += sizes_[l + 1];
    }
    params_ = Vector::Zero(offset);
  }

  const std::vector<int>& sizes() const { return sizes_; }
  int inputs() const { return sizes_.front(); }
  int outputs() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  int num_params() const { return static_cast<int>(params_.size()); }
  Vector& params() { return params_; }
  const Vector& params() const { return params_; }

  ConstMatrixMap weight(int l) const { return {params_.data() + w_offset_[l], sizes_[l + 1], sizes_[l]}; }
  MatrixMap weight(int l) { return {params_.data() + w_offset_[l], sizes_[l + 1], sizes_[l]}; }
  ConstVectorMap bias(int l) const { return {params_.data() + b_offset_[l], sizes_[l + 1]}; }
  VectorMap bias(int l) { return {params_.data() + b_offset_[l], sizes_[l + 1]}; }

  /// Orthogonal weights (scaled by `hidden_gain` for hidden layers, `head_gain` for the last),
  /// zero biases: the usual PPO initialisation.
  void init_orthogonal(Rng& rng, double hidden_gain, double head_gain) {
    for (int l = 0; l < num_layers(); ++l) {
      const int rows = sizes_[l + 1], cols = sizes_[l];
      const int n = std::max(rows, cols), m = std::min(rows, cols);
      Eigen::MatrixXd g(n, m);
      for (int j = 0; j < m; ++j) {
        for (int i = 0; i < n; ++i) g(i, j) = rng.normal();
      }
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
      Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, m);
      const Eigen::MatrixXd r = qr.matrixQR().topLeftCorner(m, m);
      for (int j = 0; j < m; ++j) {
        if (r(j, j) < 0) q.col(j) = -q.col(j);
      }
      const double gain = l + 1 == num_layers() ? head_gain : hidden_gain;
      Eigen::MatrixXd w = rows >= cols ? Eigen::MatrixXd(q) : Eigen::MatrixXd(q.transpose());
      weight(l) = (gain * w).template cast<S>();
      bias(l).setZero();
    }
  }

  /// Batches of at most this many columns are multiplied without blocking (see forward()).
  static constexpr Eigen::Index kFewColumns = 16;

  /// Forward pass of a batch (inputs x batch); returns outputs x batch, kept in `cache`.
  const Matrix& forward(const Eigen::Ref<const Matrix>& x, Cache& cache) const {
    cache.a.resize(static_cast<size_t>(num_layers()) + 1);
    cache.a[0] = x;
    for (int l = 0; l < num_layers(); ++l) {
      Matrix& out = cache.a[static_cast<size_t>(l) + 1];
      // A few columns (a rollout's step over a chunk of environments): a matrix-vector product
      // per column; packing the weights for a blocked product would cost more than it saves.
      if (x.cols() <= kFewColumns) {
        out.resize(sizes_[l + 1], x.cols());
        for (Eigen::Index j = 0; j < x.cols(); ++j) out.col(j).noalias() = weight(l) * cache.a[static_cast<size_t>(l)].col(j);
      } else {
        out.noalias() = weight(l) * cache.a[static_cast<size_t>(l)];
      }
      out.colwise() += bias(l);
      if (l + 1 < num_layers()) out = out.array().tanh().matrix();
    }
    return cache.a.back();
  }

  /// Gradient of sum(d_out .* output) with respect to the parameters, written to `grad`
  /// (num_params), for the batch of the last forward() that filled `cache`; with respect to the
  /// inputs too, into *d_in (inputs x batch), when given (a layer below to train). Allocates
  /// nothing once `cache` has seen a batch of this size.
  void backward(Cache& cache, const Eigen::Ref<const Matrix>& d_out, Vector& grad, Matrix* d_in = nullptr) const {
    grad.resize(num_params());
    cache.d.resize(static_cast<size_t>(num_layers()));
    cache.d.back() = d_out;
    for (int l = num_layers() - 1; l >= 0; --l) {
      const Matrix& in = cache.a[static_cast<size_t>(l)];
      const Matrix& delta = cache.d[static_cast<size_t>(l)];
      MatrixMap(grad.data() + w_offset_[l], sizes_[l + 1], sizes_[l]).noalias() = delta * in.transpose();
      VectorMap(grad.data() + b_offset_[l], sizes_[l + 1]) = delta.rowwise().sum();
      if (l > 0) {
        Matrix& below = cache.d[static_cast<size_t>(l) - 1];
        below.resize(sizes_[l], delta.cols());
        below.noalias() = weight(l).transpose() * delta;
        below.array() *= S(1) - in.array().square();
      } else if (d_in) {
        d_in->noalias() = weight(0).transpose() * delta;
      }
    }
  }

  /// Allocation-free forward pass of one sample once `ws` has been used once.
  void forward_one(std::span<const S> x, std::span<S> out, Workspace& ws) const {
    ws.a.resize(static_cast<size_t>(num_layers()));
    ConstVectorMap in(x.data(), inputs());
    for (int l = 0; l < num_layers(); ++l) {
      Vector& h = ws.a[static_cast<size_t>(l)];
      if (h.size() != sizes_[l + 1]) h.resize(sizes_[l + 1]);
      if (l == 0) {
        h.noalias() = weight(0) * in;
      } else {
        h.noalias() = weight(l) * ws.a[static_cast<size_t>(l) - 1];
      }
      h += bias(l);
      if (l + 1 < num_layers()) h = h.array().tanh().matrix();
    }
    VectorMap(out.data(), outputs()) = ws.a.back();
  }

 private:
  std::vector<int> sizes_;
  std::vector<int> w_offset_, b_offset_;
  Vector params_;
};

/// Log-softmax of each column of `logits` (actions x batch) into `out`, resized to match
/// (allocation-free once it has that size).
template <class S>
void log_softmax_into(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& logits,
                      Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& out) {
  out.resize(logits.rows(), logits.cols());
  for (Eigen::Index j = 0; j < logits.cols(); ++j) {
    const S m = logits.col(j).maxCoeff();
    const S lse = m + std::log((logits.col(j).array() - m).exp().sum());
    out.col(j) = logits.col(j).array() - lse;
  }
}

/// Log-softmax of each column of `logits` (actions x batch).
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> log_softmax(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& logits) {
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out;
  log_softmax_into<S>(logits, out);
  return out;
}

/// Draws an index from the categorical distribution with the given logits.
template <class S>
int sample_categorical(std::span<const S> logits, Rng& rng) {
  S m = logits[0];
  for (S v : logits) m = std::max(m, v);
  double total = 0;
  double p[16];
  const size_t n = std::min<size_t>(logits.size(), 16);
  for (size_t i = 0; i < n; ++i) total += p[i] = std::exp(static_cast<double>(logits[i] - m));
  double u = rng.uniform01() * total;
  for (size_t i = 0; i < n; ++i) {
    if ((u -= p[i]) < 0) return static_cast<int>(i);
  }
  return static_cast<int>(n) - 1;
}

/// Index of the largest logit (the first on ties).
template <class S>
int argmax(std::span<const S> logits) {
  size_t best = 0;
  for (size_t i = 1; i < logits.size(); ++i) {
    if (logits[i] > logits[best]) best = i;
  }
  return static_cast<int>(best);
}

}  // namespace mapless
