#pragma once
// mapless-sim: the clock. For each tick it publishes every robot's scan and pose, waits for every
// live robot's action up to a deadline, steps the worlds (a robot that missed the deadline stays
// put, and that is counted), and publishes feedback and episode summaries.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mapless/common/config.hpp"
#include "mapless/dds/participant.hpp"
#include "mapless/simulator/world.hpp"
#include "mapless_record.pb.h"

namespace mapless::dds {

/// How a simulator process runs.
struct SimOptions {
  int domain_id = 0;
  Profile profile;
  /// Environments hosted side by side.
  int envs = 1;
  /// Stop after this many finished episodes over all environments; 0 = never.
  std::int64_t episodes = 0;
  /// Stop after this many ticks; 0 = no limit.
  std::int64_t ticks = 0;
  /// How long a tick waits for the actions of live robots, milliseconds.
  int deadline_ms = 2000;
  /// A robot that misses this many deadlines in a row is waited for only dead_grace_ms per tick,
  /// until it acts in time again.
  int dead_after_misses = 3;
  int dead_grace_ms = 5;
  /// Before the first tick, wait up to this long for every robot's agent to be matched (its
  /// action writer and its scan reader), milliseconds; then start anyway.
  int startup_timeout_ms = 30000;
  /// Readers beyond the agents (viewers: mapless-view) that each robot's scans must have before the
  /// first tick, within the same startup timeout: so that a viewer started with the run sees it all.
  int observers = 0;
  /// Each tick lasts at least this long, milliseconds (0: as fast as the agents answer): a run
  /// slowed down to be watched.
  int tick_period_ms = 0;
  /// Seed of the episodes: episode k (counted over all environments) starts from hash_seed(seed, k).
  std::uint64_t seed = 1;
  /// Folder for one record::Episode text file per finished episode; "" writes none.
  std::string records_dir;
  bool progress = true;
};

/// One finished episode as the simulator saw it.
struct SimEpisode {
  int env = 0;
  std::uint32_t episode = 0;
  std::uint64_t seed = 0;
  int steps = 0;
  double exploration_rate = 0.0;
  bool success = false;
  bool collided = false;
  std::vector<double> path_length_m;
  std::vector<std::uint32_t> missed_deadlines;
};

/// The simulator process around World.
class SimApp {
 public:
  /// Builds the worlds and the DDS entities; throws BuildError with context.
  SimApp(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps, SimOptions options);
  ~SimApp();

  /// Runs ticks until the episode count is reached or `stop` is set. Returns an error only when
  /// the middleware fails.
  Status run(const std::atomic<bool>& stop);

  const std::vector<SimEpisode>& finished() const;
  /// Action samples dropped because they were malformed, out of range, or for a tick not published.
  std::uint64_t rejected_samples() const;
  /// What rejected_samples() counts, by topic and fault ("" when none).
  std::string rejected_summary() const;
  /// Actions that came after their tick's deadline (or from an old episode): not applied.
  std::uint64_t late_actions() const;
  /// Duration of every tick (publish observations, wait for actions, step), microseconds.
  const std::vector<float>& tick_us() const;
  /// When the first tick opened and the last one closed, in seconds of the steady clock
  /// (CLOCK_MONOTONIC, the same in every process of the host): what `mapless bench dds` measures
  /// the processes' CPU over. Both 0 before the first tick.
  std::pair<double, double> ticking_s() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapless::dds
