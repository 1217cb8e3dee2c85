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

TEST(PolicyFile, WideningKeepsTheOutputsForZeroExtraInputs) {
  auto c = load_checkpoint(kReference);
  ASSERT_TRUE(c.ok());
  auto narrow = actor_of(c.value(), kReference, 108);
  ASSERT_TRUE(narrow.ok());
  Mlp<float> wide({208, 64, 64, 4});
  ASSERT_TRUE(restore_network_widening(c->actor(), "actor", wide).is_ok());
  std::vector<float> x(108), xw(208, 0.0f), out(4), outw(4);
  for (int i = 0; i < 108; ++i) xw[static_cast<size_t>(i)] = x[static_cast<size_t>(i)] = 0.01f * static_cast<float>(i % 37);
  Mlp<float>::Workspace ws;
  narrow->forward_one(x, out, ws);
  wide.forward_one(xw, outw, ws);
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(out[static_cast<size_t>(a)], outw[static_cast<size_t>(a)], 1e-5);  // sums in another order
  Mlp<float> other({100, 64, 64, 4});
  EXPECT_FALSE(restore_network(c->actor(), "actor", other).is_ok());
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
