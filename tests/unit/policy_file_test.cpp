// Reading policy files back, as the agent alone (an inference-only build) does.
#include "mapless/agent/policy_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace mapless {
namespace {

const std::string kReference = std::string(MAPLESS_SOURCE_DIR) + "/deploy/policies/reference/robot0.ckpt";

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(PolicyFile, ShippedPolicyLoadsAndActs) {
  auto actor = load_actor(kReference, 108);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  EXPECT_EQ(actor->sizes(), (std::vector<int>{108, 64, 64, 4}));
  std::vector<float> state(108, 0.5f), logits(4);
  Mlp<float>::Workspace ws;
  actor->forward_one(state, logits, ws);
  for (float v : logits) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NE(logits[0], logits[1]);  // trained weights, not zeros
}

TEST(PolicyFile, AnotherStateSizeIsRefusedNamingBoth) {
  auto actor = load_actor(kReference, 208);
  ASSERT_FALSE(actor.ok());
  EXPECT_TRUE(contains(actor.status().message(), "takes 108 inputs, the robot's state has 208"))
      << actor.status().message();
  EXPECT_TRUE(contains(actor.status().message(), "robot0.ckpt"));
}

TEST(PolicyFile, TruncatedOrForeignBytesAreRefused) {
  const std::string bytes = bytes_of(kReference);
  ASSERT_GT(bytes.size(), 1000u);
  for (const size_t keep : {size_t{0}, size_t{3}, bytes.size() / 2, bytes.size() - 1}) {
    SCOPED_TRACE(keep);
    const auto c = parse_checkpoint(bytes.substr(0, keep), "cut.ckpt");
    ASSERT_FALSE(c.ok());
    EXPECT_TRUE(contains(c.status().message(), "cut.ckpt")) << c.status().message();
  }
  EXPECT_FALSE(parse_checkpoint("this is not a checkpoint at all", "text.ckpt").ok());
  EXPECT_TRUE(contains(load_checkpoint("/nonexistent/robot0.ckpt").status().message(), "cannot open"));
}

TEST(PolicyFile, OtherSchemaVersionIsRefused) {
  auto c = parse_checkpoint(bytes_of(kReference), "ok.ckpt");
  ASSERT_TRUE(c.ok()) << c.status().message();
  c->set_schema_version(kCheckpointSchemaVersion + 1);
  const auto again = parse_checkpoint(c->SerializeAsString(), "v2.ckpt");
  ASSERT_FALSE(again.ok());
  EXPECT_TRUE(contains(again.status().message(), "schema version " + std::to_string(kCheckpointSchemaVersion + 1)))
      << again.status().message();
}

// The shipped reference checkpoint, inference-only, with its actor replaced by a random MLP of
// `inputs` inputs (64-64 hidden, as shipped).
checkpoint::Checkpoint reference_with_head(int inputs, Rng& rng) {
  auto c = parse_checkpoint(bytes_of(kReference), "ok.ckpt").value();
  Mlp<float> head({inputs, 64, 64, 4});
  head.init_orthogonal(rng, 1.0, 1.0);
  auto* actor = c.mutable_actor();
  actor->clear_sizes();
  for (int s : head.sizes()) actor->add_sizes(s);
  actor->clear_params();
  actor->mutable_params()->Add(head.params().data(), head.params().data() + head.num_params());
  c.clear_critic();
  return c;
}

// The shipped reference actor made the head of a recurrent actor with a core of 3 states.
checkpoint::Checkpoint recurrent_checkpoint() {
  Rng rng(1);
  auto c = reference_with_head(108 + 3, rng);
  Gru<float> core(108, 3);
  core.init_uniform(rng);
  auto* net = c.mutable_actor_core();
  net->add_sizes(108);
  net->add_sizes(3);
  net->mutable_params()->Add(core.params().data(), core.params().data() + core.num_params());
  return c;
}

TEST(PolicyFile, ARecurrentPolicyLoadsWithItsCoreAndFeedforwardReadersRefuseIt) {
  const auto c = parse_checkpoint(recurrent_checkpoint().SerializeAsString(), "gru.ckpt");
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto actor = policy_of(c.value(), "gru.ckpt", 108);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  EXPECT_TRUE(actor->recurrent());
  EXPECT_EQ(actor->state_size(), 108);
  EXPECT_EQ(actor->core_size(), 3);
  // It carries its state: the same state twice gives other logits the second time.
  std::vector<float> state(108, 0.5f), h(3, 0.0f), first(4), second(4);
  Actor::Workspace ws;
  actor->decide(state, h, first, ws);
  actor->decide(state, h, second, ws);
  EXPECT_NE(first, second);
  EXPECT_FALSE(policy_of(c.value(), "gru.ckpt", 208).ok());
  const auto ff = actor_of(c.value(), "gru.ckpt", 108);
  ASSERT_FALSE(ff.ok());
  EXPECT_TRUE(contains(ff.status().message(), "gru.ckpt: a recurrent policy (a GRU core of 3 states)"))
      << ff.status().message();
  // The actor alone keeps the core.
  EXPECT_TRUE(actor_only(c.value()).has_actor_core());
}

TEST(PolicyFile, ACorruptRecurrentCoreIsRefusedByName) {
  auto short_core = recurrent_checkpoint();
  short_core.mutable_actor_core()->mutable_params()->RemoveLast();
  auto r = parse_checkpoint(short_core.SerializeAsString(), "short.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(
      contains(r.status().message(), "short.ckpt: recurrent core 108-3 needs 1017 parameters, the file has 1016"))
      << r.status().message();
  auto bad_sizes = recurrent_checkpoint();
  bad_sizes.mutable_actor_core()->add_sizes(7);
  r = parse_checkpoint(bad_sizes.SerializeAsString(), "sizes.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "recurrent core sizes 108-3-7 are not valid")) << r.status().message();
  auto wrong_head = recurrent_checkpoint();
  wrong_head.mutable_actor_core()->set_sizes(1, 2);
  wrong_head.mutable_actor_core()->mutable_params()->Truncate(3 * 2 * (108 + 2 + 2));
  r = parse_checkpoint(wrong_head.SerializeAsString(), "head.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "the actor takes 111 inputs, its recurrent core gives it 108 + 2"))
      << r.status().message();
}

// The shipped reference actor made the head of an actor with a point encoder of 2 features over
// its 50 trajectory points (numbers 8 to 107 of its state).
checkpoint::Checkpoint points_checkpoint() {
  Rng rng(2);
  auto c = reference_with_head(108 + 2, rng);
  PointEncoder<float> points({{8, 50}}, 2);
  points.init_orthogonal(rng);
  auto* pe = c.mutable_actor_points();
  for (int s : points.phi().sizes()) pe->mutable_phi()->add_sizes(s);
  pe->mutable_phi()->mutable_params()->Add(points.params().data(), points.params().data() + points.num_params());
  pe->add_set_offset(8);
  pe->add_set_points(50);
  return c;
}

TEST(PolicyFile, APointEncoderPolicyLoadsWithItsEncoderAndMlpOnlyReadersRefuseIt) {
  const auto c = parse_checkpoint(points_checkpoint().SerializeAsString(), "points.ckpt");
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto actor = policy_of(c.value(), "points.ckpt", 108);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  EXPECT_FALSE(actor->recurrent());
  EXPECT_EQ(actor->state_size(), 108);
  EXPECT_EQ(actor->points.outputs(), 2);
  // Its decisions read the points through the encoder: moving every point moves the logits even
  // with the head's weights on the raw points zeroed.
  actor->head.weight(0).middleCols(8, 100).setZero();
  std::vector<float> state(108, 0.5f), first(4), second(4);
  Actor::Workspace ws;
  actor->decide(state, {}, first, ws);
  for (int i = 8; i < 108; ++i) state[static_cast<size_t>(i)] = -3.0f;
  actor->decide(state, {}, second, ws);
  EXPECT_NE(first, second);
  const auto other = policy_of(c.value(), "points.ckpt", 208);
  ASSERT_FALSE(other.ok());
  EXPECT_TRUE(contains(other.status().message(), "takes 108 inputs, the robot's state has 208"))
      << other.status().message();
  const auto mlp = actor_of(c.value(), "points.ckpt", 108);
  ASSERT_FALSE(mlp.ok());
  EXPECT_TRUE(contains(mlp.status().message(), "points.ckpt: a policy with a point encoder (2 features per point set)"))
      << mlp.status().message();
  EXPECT_TRUE(actor_only(c.value()).has_actor_points());
}

TEST(PolicyFile, ACorruptPointEncoderIsRefusedByName) {
  auto short_phi = points_checkpoint();
  short_phi.mutable_actor_points()->mutable_phi()->mutable_params()->RemoveLast();
  auto r = parse_checkpoint(short_phi.SerializeAsString(), "short.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "short.ckpt: point encoder 2-2 needs 6 parameters, the file has 5"))
      << r.status().message();
  auto bad_sizes = points_checkpoint();
  bad_sizes.mutable_actor_points()->mutable_phi()->set_sizes(0, 3);
  r = parse_checkpoint(bad_sizes.SerializeAsString(), "sizes.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "point encoder sizes 3-2 are not valid")) << r.status().message();
  auto outside = points_checkpoint();
  outside.mutable_actor_points()->set_set_points(0, 51);
  r = parse_checkpoint(outside.SerializeAsString(), "outside.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(
      contains(r.status().message(), "point set 0 (51 points from number 8) does not lie in the actor's state of 108"))
      << r.status().message();
  auto unpaired = points_checkpoint();
  unpaired.mutable_actor_points()->add_set_offset(60);
  r = parse_checkpoint(unpaired.SerializeAsString(), "unpaired.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.status().message(), "2 set offsets and 1 set sizes")) << r.status().message();
  auto both = points_checkpoint();
  both.mutable_actor_core()->add_sizes(108);
  r = parse_checkpoint(both.SerializeAsString(), "both.ckpt");
  ASSERT_FALSE(r.ok());
}

// The reference actor widened into one of 208 inputs (100 more, given zeros) and `outputs`
// outputs, its numbers set to 3 before: its moves' outputs are checked against the reference's on
// the same state, and every output is returned.
std::vector<float> widened_outputs(int outputs) {
  auto c = load_checkpoint(kReference);
  EXPECT_TRUE(c.ok());
  auto narrow = actor_of(c.value(), kReference, 108);
  EXPECT_TRUE(narrow.ok());
  Mlp<float> wide({208, 64, 64, outputs});
  wide.params().setConstant(3.0f);  // every number it keeps is written
  EXPECT_TRUE(restore_network_widening(c->actor(), "actor", wide).is_ok());
  std::vector<float> x(108), xw(208, 0.0f), out(4), outw(static_cast<size_t>(outputs));
  for (int i = 0; i < 108; ++i)
    xw[static_cast<size_t>(i)] = x[static_cast<size_t>(i)] = 0.01f * static_cast<float>(i % 37);
  Mlp<float>::Workspace ws;
  narrow->forward_one(x, out, ws);
  wide.forward_one(xw, outw, ws);
  for (int a = 0; a < 4; ++a)
    EXPECT_NEAR(out[static_cast<size_t>(a)], outw[static_cast<size_t>(a)], 1e-5);  // sums in another order
  return outw;
}

TEST(PolicyFile, WideningKeepsTheOutputsForZeroExtraInputs) {
  widened_outputs(4);
  auto c = load_checkpoint(kReference);
  ASSERT_TRUE(c.ok());
  Mlp<float> other({100, 64, 64, 4});
  EXPECT_FALSE(restore_network(c->actor(), "actor", other).is_ok());
}

TEST(PolicyFile, WideningToTheOpeningActionKeepsTheMovesAndStartsItAtZero) {
  // Wider in both: 100 more inputs and the fifth output, which starts at 0.
  EXPECT_EQ(widened_outputs(5)[4], 0.0f);
  // A network with more outputs than the one it is restored into is refused.
  auto c = load_checkpoint(kReference);
  ASSERT_TRUE(c.ok());
  Mlp<float> fewer({108, 64, 64, 3});
  EXPECT_FALSE(restore_network_widening(c->actor(), "actor", fewer).is_ok());
}

TEST(PolicyFile, AnActorOfOtherThanFourOrFiveOutputsIsRefusedByName) {
  Rng rng(2);
  auto c = reference_with_head(108, rng);
  Mlp<float> head({108, 64, 64, 6});
  auto* actor = c.mutable_actor();
  actor->clear_sizes();
  for (int s : head.sizes()) actor->add_sizes(s);
  actor->clear_params();
  actor->mutable_params()->Add(head.params().data(), head.params().data() + head.num_params());
  std::string bytes;
  ASSERT_TRUE(c.SerializeToString(&bytes));
  const auto parsed = parse_checkpoint(bytes, "six.ckpt");
  ASSERT_FALSE(parsed.ok());
  EXPECT_TRUE(contains(parsed.status().message(), "six.ckpt: the actor gives 6 outputs, expected 4 (the moves) or 5"))
      << parsed.status().message();
}

TEST(PolicyFile, TheActorAloneActsTheSameInASixthOfTheBytes) {
  auto c = load_checkpoint(kReference);
  ASSERT_TRUE(c.ok());
  const auto slim = actor_only(c.value());
  EXPECT_FALSE(slim.has_critic());
  EXPECT_FALSE(slim.has_actor_adam());
  const std::string bytes = slim.SerializeAsString();
  EXPECT_LT(bytes.size() * 4, c->SerializeAsString().size());
  auto back = parse_checkpoint(bytes, "slim.ckpt");
  ASSERT_TRUE(back.ok()) << back.status().message();
  auto a = actor_of(c.value(), kReference, 108), b = actor_of(back.value(), "slim.ckpt", 108);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->params(), b->params());
  checkpoint::Checkpoint none = slim;
  none.clear_actor();
  EXPECT_TRUE(contains(parse_checkpoint(none.SerializeAsString(), "none.ckpt").status().message(), "no actor"));
}

}  // namespace
}  // namespace mapless
