// The learned choice of opening: the scorer's gradients, the PPO loss of a choice, the teacher
// that reproduces the hand rule, the policy file's checks, and the trainer's determinism.
#include "mapless/agent/opening_scorer.hpp"

#include <gtest/gtest.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/opening_trainer.hpp"
#include "mapless/trainer/openings_policy.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

std::vector<OpeningCandidate> random_candidates(int n, Rng& rng) {
  std::vector<OpeningCandidate> c(static_cast<size_t>(n));
  for (auto& k : c) {
    for (auto& f : k.features) f = static_cast<float>(rng.normal());
  }
  return c;
}

Eigen::MatrixXf features_of(const std::vector<OpeningCandidate>& c) {
  Eigen::MatrixXf f(kOpeningFeatures, static_cast<Eigen::Index>(c.size()));
  for (size_t j = 0; j < c.size(); ++j) {
    for (int i = 0; i < kOpeningFeatures; ++i) f(i, static_cast<Eigen::Index>(j)) = c[j].features[static_cast<size_t>(i)];
  }
  return f;
}

OpeningScorer random_scorer(Rng& rng) {
  OpeningScorer s(5);
  Eigen::VectorXf p(s.num_params());
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) = static_cast<float>(0.5 * rng.normal());
  s.set_params(p);
  return s;
}

TEST(OpeningScorer, BackwardMatchesCentralFiniteDifferences) {
  Rng rng(3);
  OpeningScorer s = random_scorer(rng);
  const auto cands = random_candidates(7, rng);
  const Eigen::MatrixXf f = features_of(cands);
  Eigen::VectorXf w(7);
  for (int i = 0; i < 7; ++i) w(i) = static_cast<float>(rng.normal());  // loss = sum(w .* logits)
  OpeningScorer::Cache cache;
  s.forward(f, cache);
  Eigen::VectorXf grad;
  s.backward(cache, w, grad);
  const Eigen::VectorXf p0 = s.params();
  for (int i = 0; i < s.num_params(); ++i) {
    const float eps = 1e-2f;
    Eigen::VectorXf p = p0;
    p(i) += eps;
    s.set_params(p);
    const float up = w.dot(s.forward(f, cache));
    p(i) -= 2 * eps;
    s.set_params(p);
    const float down = w.dot(s.forward(f, cache));
    const float numeric = (up - down) / (2 * eps);
    EXPECT_NEAR(grad(i), numeric, 2e-2f * std::max(1.0f, std::abs(numeric))) << "parameter " << i;
  }
}

TEST(OpeningScorer, TheBatchForwardGivesTheLogitsOfEachCandidate) {
  Rng rng(4);
  const OpeningScorer s = random_scorer(rng);
  const auto cands = random_candidates(5, rng);
  std::vector<float> one;
  s.logits(cands, one);
  OpeningScorer::Cache cache;
  const Eigen::VectorXf batch = s.forward(features_of(cands), cache);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(batch(i), one[static_cast<size_t>(i)], 1e-5f);
}

TEST(OpeningChoiceLoss, GradientMatchesCentralFiniteDifferencesInsideAndOutsideTheClip) {
  Rng rng(5);
  for (const float old_shift : {0.0f, 0.5f, -0.5f}) {  // ratio near 1, clipped above, clipped below
    for (const float adv : {1.3f, -0.7f}) {
      std::vector<float> l = {0.3f, -1.2f, 0.8f, 0.1f};
      std::vector<float> d(4), scratch(4);
      const int chosen = 2;
      const float mx = 0.8f;
      double z = 0;
      for (const float v : l) z += std::exp(v - mx);
      const float old_logp = l[2] - mx - static_cast<float>(std::log(z)) + old_shift;
      opening_choice_loss(l, chosen, old_logp, adv, 0.2f, 0.05f, d);
      for (int i = 0; i < 4; ++i) {
        const float eps = 1e-3f;
        auto up = l, down = l;
        up[static_cast<size_t>(i)] += eps;
        down[static_cast<size_t>(i)] -= eps;
        const float numeric = (opening_choice_loss(up, chosen, old_logp, adv, 0.2f, 0.05f, scratch) -
                               opening_choice_loss(down, chosen, old_logp, adv, 0.2f, 0.05f, scratch)) /
                              (2 * eps);
        EXPECT_NEAR(d[static_cast<size_t>(i)], numeric, 2e-3f) << "logit " << i << ", shift " << old_shift << ", adv " << adv;
      }
    }
  }
}

// A team's episodes by a policy, summarised step for step.
std::vector<EpisodeSummary> episodes_of(const TeamPolicy& policy, int robots, std::uint64_t seed) {
  auto e = test::default_experiment(robots);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(60);
  prepare_openings_experiment(e);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  TeamEnv env(maps.value(), e);
  auto s = evaluate(env, policy, 4, seed);
  if (!s.ok()) throw std::runtime_error(s.status().message());
  return s->per_episode;
}

TEST(OpeningScorer, GivenTheTeacherWhenChoosingGreedilyThenTheTeamWalksAsTheHandRule) {
  const auto teacher = OpeningScorer::teacher(OpeningsExplorerConfig{}, 0.5f);
  const auto hand = episodes_of(openings_policy(7), 2, 7);
  const auto learned = episodes_of(learned_openings_policy(7, teacher, true), 2, 7);
  ASSERT_EQ(hand.size(), learned.size());
  for (size_t i = 0; i < hand.size(); ++i) {
    EXPECT_EQ(hand[i].steps, learned[i].steps) << "episode " << i;
    EXPECT_EQ(hand[i].path_length_m, learned[i].path_length_m) << "episode " << i;
    EXPECT_EQ(hand[i].exploration_rate, learned[i].exploration_rate) << "episode " << i;
  }
}

TEST(OpeningScorer, GivenAnotherScorerThenTheTeamWalksOtherwise) {
  // The greedy choice of a scorer that prefers far openings: the hand rule's episodes change.
  OpeningScorer far(4);
  Eigen::VectorXf p = Eigen::VectorXf::Zero(far.num_params());
  p(0) = 5.0f;  // longer routes first
  far.set_params(p);
  const auto hand = episodes_of(openings_policy(7), 1, 7);
  const auto other = episodes_of(learned_openings_policy(7, far, true), 1, 7);
  bool differs = false;
  for (size_t i = 0; i < hand.size(); ++i) differs = differs || hand[i].path_length_m != other[i].path_length_m;
  EXPECT_TRUE(differs);
}

TEST(ChoicePacing, KeepsTheGoalInHandForItsPeriodAndChoosesWhenItIsGone) {
  ChoicePacing pacing(3);
  std::vector<OpeningCandidate> c(3);
  EXPECT_EQ(pacing.keep(c), -1) << "an episode's first step chooses";
  pacing.chose();
  c[1].features[3] = 1.0f;  // candidate 1 is the goal now
  EXPECT_EQ(pacing.keep(c), 1);
  EXPECT_EQ(pacing.keep(c), 1);
  EXPECT_EQ(pacing.keep(c), -1) << "3 steps after the choice";
  pacing.chose();
  c[1].features[3] = 0.0f;  // reached or closed: no candidate is the goal
  EXPECT_EQ(pacing.keep(c), -1);
  ChoicePacing every(1);
  every.chose();
  c[2].features[3] = 1.0f;
  EXPECT_EQ(every.keep(c), -1) << "period 1 chooses every step";
  pacing.reset();
  EXPECT_EQ(pacing.keep(c), -1) << "a new episode chooses";
}

TEST(OpeningPolicyFile, ARoundTripKeepsEveryWeight) {
  Rng rng(6);
  const OpeningScorer s = random_scorer(rng);
  auto back = OpeningScorer::from_proto(s.to_proto(), "mem");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->params(), s.params());
}

TEST(OpeningPolicyFile, EachBadFieldIsNamed) {
  Rng rng(7);
  const auto good = random_scorer(rng).to_proto();
  auto expect_error = [](const checkpoint::OpeningPolicy& p, const std::string& words) {
    auto r = OpeningScorer::from_proto(p, "x.pbtxt");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("x.pbtxt"), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status().message();
  };
  auto p = good;
  p.set_schema_version(99);
  expect_error(p, "schema_version = 99");
  p = good;
  p.add_linear(1.0f);
  expect_error(p, "linear has 9 weights");
  p = good;
  p.mutable_net()->set_sizes(1, 0);
  expect_error(p, "net.sizes");
  p = good;
  p.mutable_net()->add_params(0.0f);
  expect_error(p, "net has");
  p = good;
  p.set_decision_steps(0);
  expect_error(p, "decision_steps = 0");
  p = good;
  p.set_linear(2, std::nanf(""));
  expect_error(p, "not finite");
}

TEST(OpeningPolicyFile, AMissingOrMalformedFileIsNamed) {
  auto missing = load_opening_policy("/nonexistent/policy.pbtxt");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/policy.pbtxt"), std::string::npos);
  const auto path = std::filesystem::temp_directory_path() / "mapless_bad_opening_policy.pbtxt";
  std::ofstream(path) << "linear: 1\nlinear: oops\n";
  auto bad = load_opening_policy(path.string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("line 2"), std::string::npos) << bad.status().message();
  std::filesystem::remove(path);
}

checkpoint::OpeningPolicy train_small(int threads) {
  auto e = test::default_experiment(2);
  e.mutable_world()->set_success_rate(0.93);
  e.mutable_world()->set_max_path_m(40);
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  if (!maps.ok()) throw std::runtime_error(maps.status().message());
  OpeningTrainConfig c;
  c.env_steps = 1200;
  c.envs = 3;
  c.threads = threads;
  c.rollout_steps = 100;
  c.minibatch = 64;
  auto p = train_opening_scorer(maps.value(), e, c);
  if (!p.ok()) throw std::runtime_error(p.status().message());
  return p.value();
}

TEST(OpeningTrainer, TrainingMovesTheWeightsTheSameWayOnAnyNumberOfThreads) {
  const auto one = train_small(1), two = train_small(2);
  auto a = OpeningScorer::from_proto(one, "one"), b = OpeningScorer::from_proto(two, "two");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->params(), b->params());
  EXPECT_EQ(one.env_steps(), 1200);
  // From the teacher: the linear weights moved.
  const auto teacher = OpeningScorer::teacher(OpeningsExplorerConfig{}, 0.5f);
  EXPECT_GT((a->params().head(kOpeningFeatures) - teacher.params().head(kOpeningFeatures)).norm(), 1e-4f);
  EXPECT_EQ(one.critic().sizes_size(), 3);
}

TEST(OpeningTrainer, ASettingOutOfRangeIsNamed) {
  auto maps = load_map_models({test::source_path("simulator/maps/seed/reference.txt")}, 3.5, 2.0);
  ASSERT_TRUE(maps.ok());
  OpeningTrainConfig c;
  c.envs = 0;
  auto r = train_opening_scorer(maps.value(), test::default_experiment(1), c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("--envs"), std::string::npos);
}

}  // namespace
}  // namespace mapless
