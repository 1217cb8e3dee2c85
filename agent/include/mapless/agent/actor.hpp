#pragma once
// The policy network a robot runs: an MLP over its state (the dissertation's actor); with a
// recurrent core, an MLP over the state and the state of a GRU that reads each state and carries
// its own state from one decision to the next; with a point encoder, an MLP over the state and
// the features the encoder pools from the state's trajectory points.

#include <span>
#include <vector>

#include "mapless/agent/gru.hpp"
#include "mapless/agent/mlp.hpp"
#include "mapless/agent/point_encoder.hpp"

namespace mapless {

/// An actor: `head` gives the logits of the moves; its inputs are the state, then the core's
/// state (a recurrent core, core.hidden() > 0), then the point features (points.outputs() > 0).
struct Actor {
  Mlp<float> head;
  Gru<float> core;             // hidden() == 0: none
  PointEncoder<float> points;  // empty(): none

  /// Scratch for decide(), allocated on first use.
  struct Workspace {
    Mlp<float>::Workspace head;
    Gru<float>::Workspace core;
    PointEncoder<float>::Cache points;
    std::vector<float> input;
  };

  bool recurrent() const { return core.hidden() > 0; }
  /// Numbers of the robot's state it reads.
  int state_size() const { return head.inputs() - core.hidden() - points.outputs(); }
  /// Numbers of the state it carries between decisions (0 for a feedforward actor).
  int core_size() const { return core.hidden(); }

  /// The logits (kNumActions) of one decision. A recurrent actor first advances `h` (core_size()
  /// numbers; zeros at an episode's start) by the state; a feedforward one ignores `h`.
  /// Allocation-free once `ws` has been used.
  void decide(std::span<const float> state, std::span<float> h, std::span<float> logits, Workspace& ws) const {
    if (!recurrent() && points.empty()) {
      head.forward_one(state, logits, ws.head);
      return;
    }
    if (recurrent()) core.step_one(state, h, ws.core);
    ws.input.resize(static_cast<size_t>(head.inputs()));
    auto at = std::copy(state.begin(), state.end(), ws.input.begin());
    if (recurrent()) at = std::copy(h.begin(), h.end(), at);
    if (!points.empty()) {
      const auto& f = points.forward(Eigen::Map<const Eigen::MatrixXf>(state.data(), static_cast<Eigen::Index>(state.size()), 1), ws.points);
      std::copy(f.data(), f.data() + f.size(), at);
    }
    head.forward_one(ws.input, logits, ws.head);
  }
};

}  // namespace mapless
