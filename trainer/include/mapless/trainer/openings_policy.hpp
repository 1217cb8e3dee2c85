#pragma once
// The hand-made map-free explorer as a team policy (`mapless eval --baseline openings`): each
// robot runs an OpeningsExplorer on its own exploration module's memory of what was seen, which
// its teammates' memories reach only through the communication module, with its loss.

#include <cstdint>

#include "mapless/agent/openings_explorer.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// The memory the hand-made explorer gets when the experiment sets none: this many viewpoints,
/// kOpeningsDefaultBroadcast of them in each tick's message (2,036 bytes with the trajectory).
inline constexpr int kOpeningsDefaultViewpoints = 128;
inline constexpr int kOpeningsDefaultBroadcast = 48;

/// Readies an experiment for the hand-made explorer: a memory of what was seen of
/// kOpeningsDefaultViewpoints viewpoints (kOpeningsDefaultBroadcast a message) where
/// exploration.seen has none, and moves into a zone
/// that reads collision or next to a teammate's last heard position masked (its rule, whatever
/// the experiment's policy does).
void prepare_openings_experiment(config::Experiment& experiment);

/// A TeamPolicy of one OpeningsExplorer per robot; robot r draws from its own stream of `seed`.
/// The env's modules must have a memory (prepare_openings_experiment); throws BuildError at the
/// first decision otherwise.
TeamPolicy openings_policy(std::uint64_t seed, OpeningsExplorerConfig config = {});

}  // namespace mapless
