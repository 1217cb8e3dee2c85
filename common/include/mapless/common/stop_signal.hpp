#pragma once
// The one stop flag of a process: SIGINT and SIGTERM only ask it to stop, and its loops (and a
// tool's wait for the processes it started) look at the flag.

#include <atomic>

namespace mapless {

/// Makes SIGINT and SIGTERM only set the process's stop flag and returns that flag (the same one
/// on every call): true once either signal came.
const std::atomic<bool>& install_stop_handler();

}  // namespace mapless
