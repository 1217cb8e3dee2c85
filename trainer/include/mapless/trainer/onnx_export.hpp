#pragma once
// Policies as ONNX models (`mapless export --onnx`), for ONNX Runtime or TensorRT on a robot: the
// actor of a checkpoint as a standard graph of Gemm and Tanh nodes, float32, with a batch dimension.

#include <string>

#include "mapless/common/status.hpp"
#include "mapless_checkpoint.pb.h"

namespace mapless {

/// The ONNX opset and IR version the exported models declare (ONNX 1.12's).
inline constexpr int kOnnxOpset = 17;
inline constexpr int kOnnxIrVersion = 8;

/// The serialized ONNX model of `ckpt`'s actor: input "state" [batch, inputs] float32, output
/// "logits" [batch, 4] (the moves' logits before any mask: the agents then mask the moves their
/// zones forbid and take the largest, or sample). A recurrent actor also takes "h" [batch, hidden]
/// (zeros at an episode's start) and gives "h_next", its GRU as ONNX's GRU (linear_before_reset);
/// a point encoder is Slice, Reshape, MatMul, Tanh and ReduceMean per point set.
/// kInvalidArgument, naming `path`, for shapes that disagree.
Result<std::string> actor_onnx(const checkpoint::Checkpoint& ckpt, const std::string& path);

}  // namespace mapless
