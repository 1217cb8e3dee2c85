#pragma once
// What the mapless-sim / mapless-agent / mapless-trainer mains share: the options every DDS
// process takes, and a signal handler that only asks the process to stop.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mapless/common/args.hpp"
#include "mapless/common/config.hpp"
#include "mapless/dds/participant.hpp"

namespace mapless::dds {

/// --config FILE --domain D --profile P --seed S, read and checked.
struct ProcessOptions {
  ExperimentFile experiment;
  int domain_id = 0;
  Profile profile;
  std::uint64_t seed = 1;
};

/// The options every DDS process takes, added to a process's own.
std::map<std::string, bool> with_process_options(std::map<std::string, bool> own);

/// Reads the shared options from parsed arguments (the experiment is loaded and validated; its
/// maps resolved unless `maps` says a process never reads them).
Result<ProcessOptions> read_process_options(const Args& args, MapFiles maps = MapFiles::kResolve);

/// Installs SIGINT and SIGTERM handlers that set the returned flag, and nothing else.
const std::atomic<bool>& install_stop_handler();

}  // namespace mapless::dds
