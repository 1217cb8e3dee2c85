#pragma once
// mapless-view: a DDS participant that watches a running experiment without taking part in its
// lockstep (it only reads), and shows one of its environments live over the Foxglove WebSocket
// protocol (with a page for any browser) and/or records it into an MCAP file.
//
// It reads the map from the experiment file and follows the episode with a world of its own: the
// episode's seed from the simulator's tick-0 scans, then every tick's actions, each step checked
// against the simulator's next scans (pose for pose). What it cannot follow (a move it did not
// see) it counts, and it picks up again at the next episode.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mapless/common/config.hpp"
#include "mapless/dds/participant.hpp"
#include "mapless/simulator/map_model.hpp"

namespace mapless::dds {

/// How a viewer process runs.
struct ViewOptions {
  int domain_id = 0;
  Profile profile;
  /// Environments the simulator hosts (its --envs) and the one shown.
  int envs = 1;
  int env = 0;
  /// Live server: address and port (0: any free port); port < 0: no server.
  std::string bind = "127.0.0.1";
  int port = 8765;
  /// Record into this MCAP file ("" = none).
  std::string mcap;
  /// Messages queued per live client before its oldest are dropped.
  int client_queue = 512;
  /// Live frames per second at most (episode starts and ends are always sent).
  double max_rate_hz = 30.0;
  /// Stop after this many episode summaries of the shown environment (0 = when stopped).
  std::int64_t episodes = 0;
  /// How long to wait for every robot's agent to be discovered before watching anyway, ms.
  int startup_timeout_ms = 30000;
  /// Stop when the simulator's summary says its last episode is over.
  bool stop_after_last = true;
  bool progress = true;
};

/// What a viewer has seen and done.
struct ViewStats {
  std::uint64_t ticks = 0;           // frames of the shown environment
  std::uint64_t episodes = 0;        // summaries of the shown environment
  std::uint64_t lost_episodes = 0;   // episodes it could not follow to the end
  std::uint64_t inferred_moves = 0;  // moves that never came, found from the next tick's scans
  std::uint64_t live_frames = 0;     // frames sent to live clients
  std::uint64_t recorded_messages = 0;
  std::uint64_t rejected_samples = 0;
  std::uint64_t dropped_client_messages = 0;  // oldest dropped from full client queues
  std::uint64_t dropped_clients = 0;          // clients dropped for breaking the protocol
};

/// The viewer process.
class ViewApp {
 public:
  /// Builds the DDS readers, the server (if a port is given) and the recorder (if a file is
  /// given); throws BuildError with context.
  ViewApp(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps, ViewOptions options);
  ~ViewApp();

  /// The live server's port (-1 without a server).
  int port() const;
  /// Follows the run until `stop`, the episode count or the simulator's last episode; closes the
  /// recording. Returns an error when the recording cannot be written.
  Status run(const std::atomic<bool>& stop);
  ViewStats stats() const;
  /// What rejected_samples counts, by topic and fault ("" when none).
  std::string rejected_summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapless::dds
