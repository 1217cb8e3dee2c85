#pragma once
// A learned choice of where to go next for the map-free explorer: a pointer over the openings of
// its memory of what was seen, as graph-based learned explorers choose among nodes. Each opening
// the explorer may go to (OpeningCandidate) gets a logit from its features, a linear part plus a
// small tanh network, and the choice is the softmax over them; the route to it is the router's.
// With the hand rule's weights in the linear part (teacher()) the most likely choice is the hand
// rule's. Plain C++ and Eigen.

#include <Eigen/Dense>
#include <span>
#include <string>
#include <vector>

#include "mapless/agent/mlp.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/common/status.hpp"
#include "mapless_checkpoint.pb.h"

namespace mapless {

class OpeningScorer {
 public:
  using Matrix = Eigen::MatrixXf;
  using Vector = Eigen::VectorXf;

  /// A scorer with `hidden` tanh units (>= 1, BuildError otherwise); zero weights.
  explicit OpeningScorer(int hidden = 16);
  /// The hand rule of `config` as logits: -cost / temperature_m (> 0; the cost in metres), with a
  /// network of `hidden` units whose output weights are zero. Its most likely choice is
  /// OpeningsExplorer::cheapest()'s.
  static OpeningScorer teacher(const OpeningsExplorerConfig& config, float temperature_m, int hidden = 16);

  int hidden() const { return net_.sizes()[1]; }
  /// Steps between choices (ChoicePacing), >= 1.
  int decision_steps() const { return decision_steps_; }
  void set_decision_steps(int steps);
  /// Linear weights, then the network's parameters.
  int num_params() const { return kOpeningFeatures + net_.num_params(); }
  Vector params() const;
  /// Sets every parameter (num_params() of them; std::logic_error otherwise).
  void set_params(const Vector& params);
  /// Hidden weights drawn orthogonal (gain 1), the output weights left at zero: the logits stay
  /// the linear part's until training moves them.
  void init_hidden(Rng& rng);

  /// Logits of `candidates` into `out` (resized; allocation-free once it has the size).
  void logits(std::span<const OpeningCandidate> candidates, std::vector<float>& out) const;
  /// The index of the most likely candidate (the first on ties), or a draw from the softmax; -1
  /// when there is none. With `logp`, the log-probability of the choice under the softmax.
  int choose(std::span<const OpeningCandidate> candidates, bool greedy, Rng& rng, float* logp = nullptr) const;
  /// The logits of the last choose() (one per candidate).
  std::span<const float> last_logits() const { return scratch_; }

  /// What forward() keeps for backward().
  struct Cache {
    Mlp<float>::Cache net;
    Matrix ones;
  };
  /// Logits (one per column) of a batch of features (kOpeningFeatures x columns).
  Vector forward(const Matrix& features, Cache& cache) const;
  /// Gradient of sum(d_logits .* logits) with respect to params(), for the last forward().
  void backward(Cache& cache, const Vector& d_logits, Vector& grad) const;

  /// As a message (linear and net; critic and env_steps left to the caller).
  checkpoint::OpeningPolicy to_proto() const;
  /// From a message; errors name `path` and what is wrong.
  static Result<OpeningScorer> from_proto(const checkpoint::OpeningPolicy& p, const std::string& path);

 private:
  Vector linear_;
  Mlp<float> net_;
  int decision_steps_ = 1;
  mutable Mlp<float>::Workspace ws_;
  mutable std::vector<float> scratch_;
};

/// When a learned choice of opening is made: at an episode's first step, when the opening in hand
/// is no longer among the candidates (reached, closed, given up) and `period` steps after the last
/// choice; in between the robot keeps the opening in hand (the candidate that is the explorer's
/// goal). With period 1, every step.
class ChoicePacing {
 public:
  explicit ChoicePacing(int period = 1) : period_(period < 1 ? 1 : period), since_(period_) {}
  /// A new episode: the next step chooses.
  void reset() { since_ = period_; }
  /// The candidate to keep this step, or -1 when a choice is due (then call chose() if one is made).
  int keep(std::span<const OpeningCandidate> candidates) {
    if (since_ < period_) {
      for (size_t c = 0; c < candidates.size(); ++c) {
        if (candidates[c].features[3] > 0.5f) {
          ++since_;
          return static_cast<int>(c);
        }
      }
    }
    return -1;
  }
  void chose() { since_ = 1; }
  /// The candidate to walk to this step: the one in hand while it is kept, else `choose()`'s, and
  /// then the period starts again (not when `choose()` returns -1: no candidate).
  template <class Choose>
  int pick(std::span<const OpeningCandidate> candidates, Choose&& choose) {
    if (const int kept = keep(candidates); kept >= 0) return kept;
    const int c = choose();
    if (c >= 0) chose();
    return c;
  }

 private:
  int period_, since_;
};

/// Reads an opening policy file (text format); errors name the file and the field.
Result<checkpoint::OpeningPolicy> load_opening_policy(const std::string& path);

}  // namespace mapless
