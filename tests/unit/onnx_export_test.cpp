// The ONNX export's layout and refusals (its models, feedforward, recurrent and with a point
// encoder, are checked against ONNX's checker and ONNX Runtime in tests/python/test_mapless.py).
#include "mapless/trainer/onnx_export.hpp"

#include <gtest/gtest.h>

#include "onnx/onnx.pb.h"

namespace mapless {
namespace {

checkpoint::Checkpoint two_layers() {
  checkpoint::Checkpoint c;
  for (int n : {3, 2, 4}) c.mutable_actor()->add_sizes(n);
  for (int i = 0; i < 3 * 2 + 2 + 2 * 4 + 4; ++i) c.mutable_actor()->add_params(0.01f * static_cast<float>(i));
  return c;
}

TEST(OnnxExport, AFeedforwardActorIsTwoGemmsAroundATanhWithRowMajorWeights) {
  auto model = actor_onnx(two_layers(), "a.ckpt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  onnx::ModelProto m;
  ASSERT_TRUE(m.ParseFromString(model.value()));
  ASSERT_EQ(m.graph().node_size(), 3);
  EXPECT_EQ(m.graph().node(0).op_type(), "Gemm");
  EXPECT_EQ(m.graph().node(1).op_type(), "Tanh");
  EXPECT_EQ(m.graph().node(2).op_type(), "Gemm");
  // W0 is 2 x 3; the checkpoint's column-major params 0..5 are (o, i) at i * 2 + o.
  const auto& w0 = m.graph().initializer(0);
  ASSERT_EQ(w0.float_data_size(), 6);
  EXPECT_FLOAT_EQ(w0.float_data(1), 0.01f * 2);  // row 0, column 1
  EXPECT_FLOAT_EQ(w0.float_data(3), 0.01f * 1);  // row 1, column 0
}

TEST(OnnxExport, MalformedCoresAndShortParametersAreRefusedByName) {
  auto c = two_layers();
  c.mutable_actor_core()->add_sizes(3);
  auto r = actor_onnx(c, "gru.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("gru.ckpt: the recurrent core's sizes"), std::string::npos) << r.status().message();
  auto d = two_layers();
  d.mutable_actor()->mutable_params()->RemoveLast();
  r = actor_onnx(d, "short.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("short.ckpt"), std::string::npos);
  auto e = two_layers();
  e.mutable_actor()->set_sizes(2, 5);
  EXPECT_FALSE(actor_onnx(e, "five.ckpt").ok());  // 5 outputs, the parameters of 4
  auto six = two_layers();
  six.mutable_actor()->set_sizes(2, 6);
  for (int i = 0; i < 2 * 2 + 2; ++i) six.mutable_actor()->add_params(0.0f);
  r = actor_onnx(six, "six.ckpt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("six.ckpt: the actor has no layers of 4 outputs (or 5 with the opening action)"),
            std::string::npos)
      << r.status().message();
}

TEST(OnnxExport, AnActorWithTheOpeningActionGivesFiveLogits) {
  auto c = two_layers();
  c.mutable_actor()->set_sizes(2, 5);
  for (int i = 0; i < 2 + 1; ++i) c.mutable_actor()->add_params(0.0f);  // the fifth output's weights and bias
  auto model = actor_onnx(c, "five.ckpt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  onnx::ModelProto m;
  ASSERT_TRUE(m.ParseFromString(model.value()));
  ASSERT_EQ(m.graph().output_size(), 1);
  const auto& shape = m.graph().output(0).type().tensor_type().shape();
  ASSERT_GE(shape.dim_size(), 1);
  EXPECT_EQ(shape.dim(shape.dim_size() - 1).dim_value(), 5);
  EXPECT_NE(m.doc_string().find("opening action"), std::string::npos);
}

}  // namespace
}  // namespace mapless
