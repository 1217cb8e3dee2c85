#pragma once
// The policy network a robot runs: an MLP over its state (the dissertation's actor) or, with a
// recurrent core, an MLP over the state and the state of a GRU that reads each state and carries
// its own state from one decision to the next.

#include <span>
#include <vector>

#include "mapless/agent/gru.hpp"
#include "mapless/agent/mlp.hpp"

namespace mapless {

/// An actor: `head` gives the logits of the moves; with a recurrent core (core.hidden() > 0) its
/// inputs are the state then the core's state.
struct Actor {
  Mlp<float> head;
  Gru<float> core;  // hidden() == 0: none

  /// Scratch for decide(), allocated on first use.
  struct Workspace {
    Mlp<float>::Workspace head;
    Gru<float>::Workspace core;
    std::vector<float> input;
  };

  bool recurrent() const { return core.hidden() > 0; }
  /// Numbers of the robot's state it reads.
  int state_size() const { return recurrent() ? core.inputs() : head.inputs(); }
  /// Numbers of the state it carries between decisions (0 for a feedforward actor).
  int core_size() const { return core.hidden(); }

  /// The logits (kNumActions) of one decision. A recurrent actor first advances `h` (core_size()
  /// numbers; zeros at an episode's start) by the state; a feedforward one ignores `h`.
  /// Allocation-free once `ws` has been used.
  void decide(std::span<const float> state, std::span<float> h, std::span<float> logits, Workspace& ws) const {
    if (!recurrent()) {
      head.forward_one(state, logits, ws.head);
      return;
    }
    core.step_one(state, h, ws.core);
    ws.input.resize(static_cast<size_t>(head.inputs()));
    std::copy(state.begin(), state.end(), ws.input.begin());
    std::copy(h.begin(), h.end(), ws.input.begin() + static_cast<std::ptrdiff_t>(state.size()));
    head.forward_one(ws.input, logits, ws.head);
  }
};

}  // namespace mapless
