#pragma once
// What the mapless-sim / mapless-agent / mapless-trainer mains share: the options every DDS
// process takes, and a signal handler that only asks the process to stop.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/stop_signal.hpp"
#include "mapless/dds/participant.hpp"

namespace mapless::dds {

/// --config FILE --domain D --profile P --seed S, read and checked.
struct ProcessOptions {
  ExperimentFile experiment;
  int domain_id = 0;
  Profile profile;
  std::uint64_t seed = 1;
};

/// The command-line words of the options every DDS process takes, as parsed.
struct ProcessArgs {
  std::string config;
  int domain = 0;
  std::string profile = "udp_loopback";
  std::string security;
  std::string seed;  // empty: the experiment's seed
};

/// Adds --config, --domain, --profile, --seed and --security to a process's command line.
void add_process_options(CLI::App& app, ProcessArgs& args);

/// Loads and checks what the shared options name (the experiment is loaded and validated; its
/// maps resolved unless `maps` says a process never reads them).
Result<ProcessOptions> read_process_options(const ProcessArgs& args, MapFiles maps = MapFiles::kResolve);

/// The process's stop flag (mapless/common/stop_signal.hpp), for the DDS mains.
using mapless::install_stop_handler;

}  // namespace mapless::dds
