#include "mapless/trainer/onnx_export.hpp"

#include "mapless/common/types.hpp"
#include "onnx/onnx.pb.h"

namespace mapless {

Result<std::string> actor_onnx(const checkpoint::Checkpoint& ckpt, const std::string& path) {
  if (ckpt.has_actor_core() || ckpt.has_actor_points()) {
    return Status::invalid_argument(path + ": a recurrent actor or one with a point encoder: the ONNX export writes "
                                           "feedforward actors only");
  }
  const auto& net = ckpt.actor();
  if (net.sizes_size() < 2 || net.sizes(net.sizes_size() - 1) != kNumActions) {
    return Status::invalid_argument(path + ": the actor has no layers of " + std::to_string(kNumActions) + " outputs");
  }
  onnx::ModelProto model;
  model.set_ir_version(kOnnxIrVersion);
  model.set_producer_name("mapless");
  model.set_doc_string("the actor of " + path + ": logits of the moves +x, -x, +y, -y");
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  onnx::GraphProto* g = model.mutable_graph();
  g->set_name("mapless_actor");
  const auto tensor_value = [](onnx::ValueInfoProto* v, const std::string& name, int features) {
    v->set_name(name);
    auto* t = v->mutable_type()->mutable_tensor_type();
    t->set_elem_type(onnx::TensorProto::FLOAT);
    t->mutable_shape()->add_dim()->set_dim_param("batch");
    t->mutable_shape()->add_dim()->set_dim_value(features);
  };
  tensor_value(g->add_input(), "state", net.sizes(0));
  tensor_value(g->add_output(), "logits", kNumActions);
  size_t at = 0;
  std::string x = "state";
  const int layers = net.sizes_size() - 1;
  for (int l = 0; l < layers; ++l) {
    const int in = net.sizes(l), out = net.sizes(l + 1);
    const size_t weights = static_cast<size_t>(in) * static_cast<size_t>(out);
    if (at + weights + static_cast<size_t>(out) > static_cast<size_t>(net.params_size())) {
      return Status::invalid_argument(path + ": the actor's parameters are fewer than its sizes need");
    }
    const std::string w_name = "W" + std::to_string(l), b_name = "b" + std::to_string(l);
    // The checkpoint holds W (outputs x inputs) column-major; ONNX's initializers are row-major.
    onnx::TensorProto* w = g->add_initializer();
    w->set_name(w_name);
    w->set_data_type(onnx::TensorProto::FLOAT);
    w->add_dims(out);
    w->add_dims(in);
    for (int o = 0; o < out; ++o) {
      for (int i = 0; i < in; ++i) w->add_float_data(net.params(static_cast<int>(at + static_cast<size_t>(i) * static_cast<size_t>(out) + static_cast<size_t>(o))));
    }
    at += weights;
    onnx::TensorProto* b = g->add_initializer();
    b->set_name(b_name);
    b->set_data_type(onnx::TensorProto::FLOAT);
    b->add_dims(out);
    for (int o = 0; o < out; ++o) b->add_float_data(net.params(static_cast<int>(at + static_cast<size_t>(o))));
    at += static_cast<size_t>(out);
    const bool last = l + 1 == layers;
    const std::string y = last ? "logits" : "z" + std::to_string(l);
    onnx::NodeProto* gemm = g->add_node();
    gemm->set_op_type("Gemm");
    gemm->set_name("layer" + std::to_string(l));
    gemm->add_input(x);
    gemm->add_input(w_name);
    gemm->add_input(b_name);
    gemm->add_output(y);
    auto* trans_b = gemm->add_attribute();
    trans_b->set_name("transB");
    trans_b->set_type(onnx::AttributeProto::INT);
    trans_b->set_i(1);
    if (last) break;
    onnx::NodeProto* tanh = g->add_node();
    tanh->set_op_type("Tanh");
    tanh->set_name("tanh" + std::to_string(l));
    tanh->add_input(y);
    x = "h" + std::to_string(l);
    tanh->add_output(x);
  }
  if (at != static_cast<size_t>(net.params_size())) {
    return Status::invalid_argument(path + ": the actor has " + std::to_string(net.params_size()) +
                                    " parameters where its sizes need " + std::to_string(at));
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) return Status::internal(path + ": the ONNX model did not serialize");
  return bytes;
}

}  // namespace mapless
