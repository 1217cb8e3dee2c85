#pragma once
// The hand-made map-free explorer as a team policy (`mapless eval --baseline openings`): each
// robot runs an OpeningsExplorer on its own exploration module's memory of what was seen, which
// its teammates' memories reach only through the communication module, with its loss.

#include <cstdint>

#include "mapless/agent/opening_scorer.hpp"
#include "mapless/agent/openings_explorer.hpp"
#include "mapless/trainer/team_env.hpp"

namespace mapless {

/// A TeamPolicy of one OpeningsExplorer per robot; robot r draws from its own stream of `seed`.
/// The env's modules must have a memory (prepare_openings_experiment); throws BuildError at the
/// first decision otherwise.
TeamPolicy openings_policy(std::uint64_t seed, OpeningsExplorerConfig config = {});
/// The same with each robot's opening chosen by `scorer` (a learned choice): its most likely
/// candidate with `greedy`, else a draw from its softmax with the robot's own stream.
TeamPolicy learned_openings_policy(std::uint64_t seed, const OpeningScorer& scorer, bool greedy,
                                   OpeningsExplorerConfig config = {});

}  // namespace mapless
