#pragma once
// A permutation-invariant encoder of the trajectory points in a robot's state (deep sets, Zaheer
// et al. 2017): one layer of tanh units, phi, reads each point (x, y) on its own, and the mean of
// its outputs over a set of points is that set's features. The robot's own points and the others'
// merged points are two sets, each pooled on its own, through the same phi. So the features do not
// depend on the order of the points, and more points cost a pass of phi each, not a wider first
// layer. One layer, because phi runs once per point: a second would cost its width squared per
// point (measured: 22 times slower training with 32-16 units than without an encoder). Exact
// backward pass. Templated on the scalar, as Mlp.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapless/agent/mlp.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/common/status.hpp"

namespace mapless {

/// Where a set of points lies in a state vector: `points` (x, y) pairs from number `offset` on.
struct PointSet {
  int offset = 0;
  int points = 0;
  friend bool operator==(const PointSet&, const PointSet&) = default;
};

/// Points are divided by this before phi reads them (metres: a 100 x 60 building is 20 m x 12 m,
/// so phi's inputs stay near [-2, 2] and its tanh units start unsaturated).
inline constexpr double kPointScale_m = 10.0;

template <class S>
class PointEncoder {
 public:
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  /// What forward() keeps for backward().
  struct Cache {
    Matrix x;    // 2 x (batch * points per sample): every point, sample by sample
    Matrix t;    // features x (batch * points): phi's outputs
    Matrix d;    // backward()'s scratch: features x points of one set
    Vector share, ux;  // backward()'s scratch: features each (kept, so that it allocates once)
    Matrix out;  // outputs() x batch
  };

  PointEncoder() = default;
  /// An encoder of the sets `sets` (each with points >= 1; at most 4 sets) through a phi of
  /// `features` tanh units, >= 1; zero weights. BuildError otherwise.
  PointEncoder(std::vector<PointSet> sets, int features) : sets_(std::move(sets)) {
    if (sets_.empty() || sets_.size() > 4) throw BuildError("point encoder: needs 1 to 4 point sets");
    for (const PointSet& s : sets_) {
      if (s.points < 1 || s.offset < 0) throw BuildError("point encoder: a set needs >= 1 point at an offset >= 0");
      points_ += s.points;
    }
    if (features < 1) throw BuildError("point encoder: features must be >= 1");
    phi_ = Mlp<S>({2, features});
  }

  bool empty() const { return sets_.empty(); }
  const std::vector<PointSet>& sets() const { return sets_; }
  /// Numbers of state the encoder reads from (the last point's end).
  int reads_up_to() const {
    int end = 0;
    for (const PointSet& s : sets_) end = std::max(end, s.offset + 2 * s.points);
    return end;
  }
  int features() const { return empty() ? 0 : phi_.outputs(); }
  /// Features of all sets: features() per set, in the order of sets().
  int outputs() const { return features() * static_cast<int>(sets_.size()); }
  int num_params() const { return empty() ? 0 : phi_.num_params(); }
  /// phi's weights and biases, as a one-layer Mlp (whose own forward() is linear: tanh is applied here).
  Mlp<S>& phi() { return phi_; }
  const Mlp<S>& phi() const { return phi_; }
  Vector& params() { return phi_.params(); }
  const Vector& params() const { return phi_.params(); }

  /// Orthogonal weights of gain sqrt 2, zero biases; then each unit's bias spread in [-1, 1], so
  /// that the units cut the plane along lines that do not all pass through the robot.
  void init_orthogonal(Rng& rng) {
    phi_.init_orthogonal(rng, std::sqrt(2.0), std::sqrt(2.0));
    for (Eigen::Index i = 0; i < phi_.bias(0).size(); ++i) phi_.bias(0)(i) = static_cast<S>(2.0 * rng.uniform01() - 1.0);
  }

  /// The features (outputs() x batch) of a batch of states (state numbers x batch), kept in
  /// `cache`. States shorter than reads_up_to(): std::logic_error.
  const Matrix& forward(const Eigen::Ref<const Matrix>& states, Cache& cache) const {
    if (states.rows() < reads_up_to()) throw std::logic_error("point encoder: states too short for its point sets");
    const Eigen::Index batch = states.cols();
    cache.x.resize(2, batch * points_);
    const S inv_scale = S(1) / static_cast<S>(kPointScale_m);
    for (Eigen::Index b = 0; b < batch; ++b) {
      Eigen::Index c = b * points_;
      for (const PointSet& s : sets_) {
        // A set's points lie one after the other in the state's column: read as a 2 x points block.
        cache.x.middleCols(c, s.points) = Eigen::Map<const Matrix>(states.col(b).data() + s.offset, 2, s.points) * inv_scale;
        c += s.points;
      }
    }
    const auto w = phi_.weight(0);
    cache.t.resize(features(), cache.x.cols());
    cache.t.noalias() = w.col(0) * cache.x.row(0);
    cache.t.noalias() += w.col(1) * cache.x.row(1);
    cache.t.colwise() += phi_.bias(0);
    cache.t = cache.t.array().tanh().matrix();
    const Matrix& y = cache.t;
    const int f = features();
    cache.out.resize(outputs(), batch);
    for (Eigen::Index b = 0; b < batch; ++b) {
      Eigen::Index c = b * points_;
      for (size_t k = 0; k < sets_.size(); ++k) {
        const int n = sets_[k].points;
        cache.out.col(b).segment(static_cast<Eigen::Index>(k) * f, f) = y.middleCols(c, n).rowwise().sum() / static_cast<S>(n);
        c += n;
      }
    }
    return cache.out;
  }

  /// Gradient of sum(d_out .* features) with respect to phi's parameters, written to `grad`
  /// (num_params), for the batch of the last forward() that filled `cache`. (No gradient flows
  /// into the states: they are observations.)
  void backward(Cache& cache, const Eigen::Ref<const Matrix>& d_out, Vector& grad) const {
    const Eigen::Index batch = d_out.cols();
    const int f = features();
    grad.setZero(num_params());
    Eigen::Map<Matrix> g_w(grad.data(), f, 2);
    auto g_b = grad.tail(f);
    // Every point of a set shares its set's d features / n, so the sums over the set's points
    // are taken first, in one pass over (1 - t^2) per set: d (W x + b) is never stored whole.
    Matrix& u = cache.d;
    for (Eigen::Index b = 0; b < batch; ++b) {
      Eigen::Index c = b * points_;
      for (size_t k = 0; k < sets_.size(); ++k) {
        const int n = sets_[k].points;
        u = (S(1) - cache.t.middleCols(c, n).array().square()).matrix();
        Vector& share = cache.share;
        Vector& ux = cache.ux;
        share = d_out.col(b).segment(static_cast<Eigen::Index>(k) * f, f) / static_cast<S>(n);
        g_b += share.cwiseProduct(u.rowwise().sum());
        ux.noalias() = u * cache.x.row(0).segment(c, n).transpose();
        g_w.col(0) += share.cwiseProduct(ux);
        ux.noalias() = u * cache.x.row(1).segment(c, n).transpose();
        g_w.col(1) += share.cwiseProduct(ux);
        c += n;
      }
    }
  }

 private:
  std::vector<PointSet> sets_;
  Eigen::Index points_ = 0;  // over all sets
  Mlp<S> phi_;
};

}  // namespace mapless
