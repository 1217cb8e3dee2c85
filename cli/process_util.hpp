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

/// The total CPU time (s) of a set of processes at one moment (wall time in s).
struct CpuSample {
  double wall_s = 0;
  double cpu_s = 0;
};

/// From samples of a run that ended by the last sample and lasted `run_s` seconds, how many
/// cores it kept busy on average over the middle of the run (the window from 80 % to 20 % of
/// `run_s` before the last sample, away from start-up and shut-down), or a negative number when
/// fewer than two samples fall in that window.
double busy_cores(const std::vector<CpuSample>& samples, double run_s);

}  // namespace mapless::cli
