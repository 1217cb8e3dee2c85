#include "mapless/trainer/onnx_export.hpp"

#include <algorithm>
#include <initializer_list>
#include <vector>

#include "mapless/agent/point_encoder.hpp"
#include "mapless/common/types.hpp"
#include "onnx/onnx.pb.h"

namespace mapless {

namespace {

void tensor_value(onnx::ValueInfoProto* v, const std::string& name, int features) {
  v->set_name(name);
  auto* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  t->mutable_shape()->add_dim()->set_dim_param("batch");
  t->mutable_shape()->add_dim()->set_dim_value(features);
}

onnx::TensorProto* floats(onnx::GraphProto* g, const std::string& name, std::initializer_list<std::int64_t> dims) {
  onnx::TensorProto* t = g->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  for (auto d : dims) t->add_dims(d);
  return t;
}

void int64s(onnx::GraphProto* g, const std::string& name, std::initializer_list<std::int64_t> values) {
  onnx::TensorProto* t = g->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::INT64);
  t->add_dims(static_cast<std::int64_t>(values.size()));
  for (auto v : values) t->add_int64_data(v);
}

onnx::NodeProto* node(onnx::GraphProto* g, const std::string& op, std::initializer_list<std::string> in,
                      std::initializer_list<std::string> out) {
  onnx::NodeProto* n = g->add_node();
  n->set_op_type(op);
  n->set_name(op + "_" + std::to_string(g->node_size()));
  for (const auto& i : in) n->add_input(i);
  for (const auto& o : out) n->add_output(o);
  return n;
}

void int_attribute(onnx::NodeProto* n, const std::string& name, std::int64_t v) {
  auto* a = n->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INT);
  a->set_i(v);
}

}  // namespace

Result<std::string> actor_onnx(const checkpoint::Checkpoint& ckpt, const std::string& path) {
  const auto& net = ckpt.actor();
  const int outputs = net.sizes_size() < 2 ? 0 : net.sizes(net.sizes_size() - 1);
  if (outputs != kNumActions && outputs != kNumActions + 1) {
    return Status::invalid_argument(path + ": the actor has no layers of " + std::to_string(kNumActions) +
                                    " outputs (or " + std::to_string(kNumActions + 1) + " with the opening action)");
  }
  onnx::ModelProto model;
  model.set_ir_version(kOnnxIrVersion);
  model.set_producer_name("mapless");
  model.set_doc_string(
      "the actor of " + path + ": logits of the moves +x, -x, +y, -y" +
      (outputs > kNumActions ? std::string(", then of the opening action (the map-free explorer's move)") : ""));
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  onnx::GraphProto* g = model.mutable_graph();
  g->set_name("mapless_actor");
  // The head's inputs: the state, then a recurrent core's new state, then the point features.
  std::vector<std::string> head_inputs{"state"};
  int head_in = 0;
  if (ckpt.has_actor_core()) {
    // The GRU (PyTorch's form, gates r, z, n) as ONNX's GRU with linear_before_reset (gates z, r, h).
    const auto& core = ckpt.actor_core();
    if (core.sizes_size() != 2)
      return Status::invalid_argument(path + ": the recurrent core's sizes are not {inputs, hidden}");
    const int in = core.sizes(0), hd = core.sizes(1);
    if (core.params_size() != 3 * hd * (in + hd + 2))
      return Status::invalid_argument(path + ": the recurrent core's parameters disagree with its sizes");
    tensor_value(g->add_input(), "state", in);
    tensor_value(g->add_input(), "h", hd);
    const auto param = [&](int offset, int rows, int row, int col) { return core.params(offset + col * rows + row); };
    const int u_off = 3 * hd * in, b_off = u_off + 3 * hd * hd, c_off = b_off + 3 * hd;
    const int ours_of_onnx[3] = {1, 0, 2};  // ONNX gate g (z, r, h) is our gate ours_of_onnx[g] (r, z, n)
    auto* w = floats(g, "gru_W", {1, 3 * hd, in});
    auto* r = floats(g, "gru_R", {1, 3 * hd, hd});
    auto* b = floats(g, "gru_B", {1, 6 * hd});
    for (int gate = 0; gate < 3; ++gate) {
      for (int k = 0; k < hd; ++k) {
        const int row = ours_of_onnx[gate] * hd + k;
        for (int i = 0; i < in; ++i) w->add_float_data(param(0, 3 * hd, row, i));
        for (int j = 0; j < hd; ++j) r->add_float_data(param(u_off, 3 * hd, row, j));
      }
    }
    for (int off : {b_off, c_off}) {
      for (int gate = 0; gate < 3; ++gate) {
        for (int k = 0; k < hd; ++k) b->add_float_data(core.params(off + ours_of_onnx[gate] * hd + k));
      }
    }
    int64s(g, "axis0", {0});
    node(g, "Unsqueeze", {"state", "axis0"}, {"gru_x"});
    node(g, "Unsqueeze", {"h", "axis0"}, {"gru_h0"});
    auto* gru = node(g, "GRU", {"gru_x", "gru_W", "gru_R", "gru_B", "", "gru_h0"}, {"", "gru_h1"});
    int_attribute(gru, "hidden_size", hd);
    int_attribute(gru, "linear_before_reset", 1);
    node(g, "Squeeze", {"gru_h1", "axis0"}, {"h_next"});
    tensor_value(g->add_output(), "logits", outputs);
    tensor_value(g->add_output(), "h_next", hd);
    head_inputs.push_back("h_next");
    head_in = in + hd;
  } else {
    tensor_value(g->add_output(), "logits", outputs);
  }
  if (ckpt.has_actor_points()) {
    // Deep sets: each set's points (x, y) / kPointScale_m through phi's tanh units, averaged.
    const auto& pe = ckpt.actor_points();
    const auto& phi = pe.phi();
    if (phi.sizes_size() != 2 || phi.sizes(0) != 2 || pe.set_offset_size() != pe.set_points_size() ||
        phi.params_size() != 3 * phi.sizes(1)) {
      return Status::invalid_argument(path + ": the point encoder's shapes disagree");
    }
    const int f = phi.sizes(1);
    int reads = 0;
    for (int k = 0; k < pe.set_offset_size(); ++k) reads = std::max(reads, pe.set_offset(k) + 2 * pe.set_points(k));
    tensor_value(g->add_input(), "state", net.sizes(0) - f * pe.set_offset_size());
    // phi's weights (features x 2, column-major) are its transpose (2 x features) row-major.
    auto* wt = floats(g, "phi_WT", {2, f});
    for (int i = 0; i < 2 * f; ++i) wt->add_float_data(phi.params(i));
    auto* pb = floats(g, "phi_b", {f});
    for (int i = 0; i < f; ++i) pb->add_float_data(phi.params(2 * f + i));
    floats(g, "point_scale", {})->add_float_data(static_cast<float>(1.0 / kPointScale_m));
    int64s(g, "axis1", {1});
    for (int k = 0; k < pe.set_offset_size(); ++k) {
      const std::string s = "set" + std::to_string(k);
      const int off = pe.set_offset(k), n = pe.set_points(k);
      int64s(g, s + "_start", {off});
      int64s(g, s + "_end", {off + 2 * n});
      int64s(g, s + "_shape", {0, n, 2});
      node(g, "Slice", {"state", s + "_start", s + "_end", "axis1"}, {s + "_flat"});
      node(g, "Reshape", {s + "_flat", s + "_shape"}, {s + "_xy"});
      node(g, "Mul", {s + "_xy", "point_scale"}, {s + "_scaled"});
      node(g, "MatMul", {s + "_scaled", "phi_WT"}, {s + "_z"});
      node(g, "Add", {s + "_z", "phi_b"}, {s + "_za"});
      node(g, "Tanh", {s + "_za"}, {s + "_t"});
      auto* mean = node(g, "ReduceMean", {s + "_t"}, {s + "_features"});
      auto* axes = mean->add_attribute();
      axes->set_name("axes");
      axes->set_type(onnx::AttributeProto::INTS);
      axes->add_ints(1);
      int_attribute(mean, "keepdims", 0);
      head_inputs.push_back(s + "_features");
    }
    head_in = net.sizes(0);
  } else if (!ckpt.has_actor_core()) {
    tensor_value(g->add_input(), "state", net.sizes(0));
  }
  if (head_in != 0 && head_in != net.sizes(0)) {
    return Status::invalid_argument(path + ": the actor's " + std::to_string(net.sizes(0)) +
                                    " inputs are not its state's, core's and features'");
  }
  std::string x = "state";
  if (head_inputs.size() > 1) {
    onnx::NodeProto* concat = g->add_node();
    concat->set_op_type("Concat");
    concat->set_name("head_input");
    for (const auto& i : head_inputs) concat->add_input(i);
    concat->add_output("head_x");
    int_attribute(concat, "axis", 1);
    x = "head_x";
  }
  size_t at = 0;
  const int layers = net.sizes_size() - 1;
  for (int l = 0; l < layers; ++l) {
    const int in = net.sizes(l), out = net.sizes(l + 1);
    const size_t weights = static_cast<size_t>(in) * static_cast<size_t>(out);
    if (at + weights + static_cast<size_t>(out) > static_cast<size_t>(net.params_size())) {
      return Status::invalid_argument(path + ": the actor's parameters are fewer than its sizes need");
    }
    const std::string w_name = "W" + std::to_string(l), b_name = "b" + std::to_string(l);
    // The checkpoint holds W (outputs x inputs) column-major; ONNX's initializers are row-major.
    onnx::TensorProto* w = floats(g, w_name, {out, in});
    for (int o = 0; o < out; ++o) {
      for (int i = 0; i < in; ++i)
        w->add_float_data(net.params(
            static_cast<int>(at + static_cast<size_t>(i) * static_cast<size_t>(out) + static_cast<size_t>(o))));
    }
    at += weights;
    onnx::TensorProto* b = floats(g, b_name, {out});
    for (int o = 0; o < out; ++o) b->add_float_data(net.params(static_cast<int>(at + static_cast<size_t>(o))));
    at += static_cast<size_t>(out);
    const bool last = l + 1 == layers;
    const std::string y = last ? "logits" : "z" + std::to_string(l);
    int_attribute(node(g, "Gemm", {x, w_name, b_name}, {y}), "transB", 1);
    if (last) break;
    x = "h" + std::to_string(l);
    node(g, "Tanh", {y}, {x});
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
