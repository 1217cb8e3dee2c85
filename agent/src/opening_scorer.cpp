#include "mapless/agent/opening_scorer.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mapless/agent/policy_file.hpp"

namespace mapless {
namespace {

// Collects a text-format parser's errors as "line L column C: message".
class ParseErrors : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    text_ += "line " + std::to_string(line + 1) + " column " + std::to_string(column + 1) + ": " + message + "\n";
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace

OpeningScorer::OpeningScorer(int hidden) : linear_(Vector::Zero(kOpeningFeatures)) {
  if (hidden < 1) throw BuildError("opening scorer: hidden units must be >= 1");
  net_ = Mlp<float>({kOpeningFeatures, hidden, 1});
  scratch_.reserve(256);  // seen.openings is at most 256: choose() allocates nothing
}

OpeningScorer OpeningScorer::teacher(const OpeningsExplorerConfig& config, float temperature_m, int hidden) {
  if (!(temperature_m > 0.0f)) throw BuildError("opening scorer: the teacher's temperature must be > 0 m");
  OpeningScorer s(hidden);
  // cost = 10 f0 - w f1 + penalty f2 - bonus f3 (OpeningsExplorer::candidates), logit = -cost / T.
  s.linear_(0) = -10.0f / temperature_m;
  s.linear_(1) = config.utility_weight_m_per_m2 / temperature_m;
  s.linear_(2) = -config.teammate_penalty_m / temperature_m;
  s.linear_(3) = config.goal_bonus_m / temperature_m;
  return s;
}

void OpeningScorer::set_decision_steps(int steps) {
  if (steps < 1 || steps > 1000) throw BuildError("opening scorer: decision_steps must be in [1, 1000]");
  decision_steps_ = steps;
}

OpeningScorer::Vector OpeningScorer::params() const {
  Vector p(num_params());
  p.head(kOpeningFeatures) = linear_;
  p.tail(net_.num_params()) = net_.params();
  return p;
}

void OpeningScorer::set_params(const Vector& p) {
  if (p.size() != num_params()) throw std::logic_error("opening scorer: wrong number of parameters");
  linear_ = p.head(kOpeningFeatures);
  net_.params() = p.tail(net_.num_params());
}

void OpeningScorer::init_hidden(Rng& rng) {
  Mlp<float> first({kOpeningFeatures, hidden()});
  first.init_orthogonal(rng, 1.0, 1.0);
  net_.weight(0) = first.weight(0);
  net_.bias(0).setZero();
  net_.weight(1).setZero();
  net_.bias(1).setZero();
}

void OpeningScorer::logits(std::span<const OpeningCandidate> candidates, std::vector<float>& out) const {
  out.resize(candidates.size());
  // One output; a whole packet's room, since Eigen may store it as one.
  std::array<float, 16> net_out{};
  for (size_t c = 0; c < candidates.size(); ++c) {
    const auto& f = candidates[c].features;
    net_.forward_one(f, std::span<float>(net_out.data(), 1), ws_);
    out[c] = linear_.dot(Eigen::Map<const Vector>(f.data(), kOpeningFeatures)) + net_out[0];
  }
}

int OpeningScorer::choose(std::span<const OpeningCandidate> candidates, bool greedy, Rng& rng, float* logp) const {
  if (candidates.empty()) return -1;
  logits(candidates, scratch_);
  const auto& l = scratch_;
  const float m = *std::max_element(l.begin(), l.end());
  double total = 0.0;
  for (const float v : l) total += std::exp(static_cast<double>(v - m));
  int c = static_cast<int>(l.size()) - 1;
  if (greedy) {
    c = static_cast<int>(std::max_element(l.begin(), l.end()) - l.begin());
  } else {
    double u = rng.uniform01() * total;
    for (size_t k = 0; k < l.size(); ++k) {
      if ((u -= std::exp(static_cast<double>(l[k] - m))) < 0.0) {
        c = static_cast<int>(k);
        break;
      }
    }
  }
  if (logp != nullptr) *logp = l[static_cast<size_t>(c)] - m - static_cast<float>(std::log(total));
  return c;
}

OpeningScorer::Vector OpeningScorer::forward(const Matrix& features, Cache& cache) const {
  const Matrix& net = net_.forward(features, cache.net);
  return (linear_.transpose() * features).transpose() + net.row(0).transpose();
}

void OpeningScorer::backward(Cache& cache, const Vector& d_logits, Vector& grad) const {
  grad.resize(num_params());
  grad.head(kOpeningFeatures) = cache.net.a[0] * d_logits;
  Vector g;
  net_.backward(cache.net, d_logits.transpose(), g);
  grad.tail(net_.num_params()) = g;
}

checkpoint::OpeningPolicy OpeningScorer::to_proto() const {
  checkpoint::OpeningPolicy p;
  p.set_schema_version(kCheckpointSchemaVersion);
  p.set_decision_steps(decision_steps_);
  for (Eigen::Index i = 0; i < linear_.size(); ++i) p.add_linear(linear_(i));
  for (const int s : net_.sizes()) p.mutable_net()->add_sizes(s);
  for (Eigen::Index i = 0; i < net_.params().size(); ++i) p.mutable_net()->add_params(net_.params()(i));
  return p;
}

Result<OpeningScorer> OpeningScorer::from_proto(const checkpoint::OpeningPolicy& p, const std::string& path) {
  if (p.schema_version() != kCheckpointSchemaVersion) {
    return Status::invalid_argument(path + ": schema_version = " + std::to_string(p.schema_version()) + ", expected " +
                                    std::to_string(kCheckpointSchemaVersion));
  }
  if (p.linear_size() != kOpeningFeatures) {
    return Status::invalid_argument(path + ": linear has " + std::to_string(p.linear_size()) + " weights, expected " +
                                    std::to_string(kOpeningFeatures) + " (one per opening feature)");
  }
  const auto& n = p.net();
  if (n.sizes_size() != 3 || n.sizes(0) != kOpeningFeatures || n.sizes(2) != 1 || n.sizes(1) < 1 || n.sizes(1) > 4096) {
    return Status::invalid_argument(path + ": net.sizes must be {" + std::to_string(kOpeningFeatures) +
                                    ", hidden in [1, 4096], 1}");
  }
  if (p.decision_steps() < 1 || p.decision_steps() > 1000) {
    return Status::invalid_argument(path + ": decision_steps = " + std::to_string(p.decision_steps()) +
                                    ": expected 1 to 1000");
  }
  OpeningScorer s(n.sizes(1));
  s.decision_steps_ = p.decision_steps();
  if (n.params_size() != s.net_.num_params()) {
    return Status::invalid_argument(path + ": net has " + std::to_string(n.params_size()) + " parameters, expected " +
                                    std::to_string(s.net_.num_params()) + " for its sizes");
  }
  for (int i = 0; i < kOpeningFeatures; ++i) s.linear_(i) = p.linear(i);
  std::copy(n.params().begin(), n.params().end(), s.net_.params().data());
  if (!s.params().allFinite()) return Status::invalid_argument(path + ": a weight is not finite");
  return s;
}

Result<checkpoint::OpeningPolicy> load_opening_policy(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::not_found(path + ": cannot open the opening policy");
  std::stringstream text;
  text << in.rdbuf();
  google::protobuf::TextFormat::Parser parser;
  ParseErrors errors;
  parser.RecordErrorsTo(&errors);
  checkpoint::OpeningPolicy p;
  if (!parser.ParseFromString(text.str(), &p)) {
    return Status::invalid_argument(path + ": not an opening policy:\n" + errors.text());
  }
  if (auto s = OpeningScorer::from_proto(p, path); !s.ok()) return s.status();
  return p;
}

}  // namespace mapless
