#pragma once
// Starting and stopping the DDS processes from the `mapless` tool (launch, bench dds).

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless::cli {

/// A process the tool started.
struct Child {
  std::string name;
  pid_t pid = -1;
  int status = 0;  // from waitpid, once it has ended
  bool running = false;
};

/// The folder of the running executable (where mapless-sim and mapless-agent are built), or
/// MAPLESS_BIN_DIR when set.
std::filesystem::path bin_dir();

/// The first DDS domain the tool's runs use: MAPLESS_DOMAIN when set (an integer in [0, 232],
/// else a Status naming the variable and its value), otherwise `fallback` (a domain drawn from the
/// process id, so that runs started side by side rarely meet).
Result<int> default_domain(int fallback);

/// Starts `argv` with stdout and stderr to the file `log` and stdin from /dev/null.
Result<pid_t> spawn(const std::vector<std::string>& argv, const std::string& log);

/// "exit code N" or "signal NAME" for a waitpid status.
std::string describe(int status);

/// Reaps the children that have ended; returns how many still run.
int reap(std::vector<Child>& children);

/// Sends SIGTERM to every running child, waits up to `grace_ms`, then SIGKILLs what is left.
void stop_all(std::vector<Child>& children, int grace_ms);

/// CPU time (s) process `pid` has used so far, all its threads (the sum of
/// /proc/PID/task/*/schedstat, nanosecond resolution), or a negative number when it cannot be read.
double cpu_seconds(pid_t pid);

/// The total CPU time (s) of a set of processes at one moment (steady clock, s).
struct CpuSample {
  double wall_s = 0;
  double cpu_s = 0;
};

/// How many cores a set of processes kept busy on average from `from_s` to `to_s` (steady clock,
/// s), measured between the first and the last sample of the middle 80 % of that span (away from
/// whatever happens at its ends), or a negative number when fewer than two samples fall there.
double busy_cores(const std::vector<CpuSample>& samples, double from_s, double to_s);

}  // namespace mapless::cli
