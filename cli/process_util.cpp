#include "process_util.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "mapless/common/command_line.hpp"

extern char** environ;

namespace mapless::cli {

std::filesystem::path bin_dir() {
  if (const char* d = std::getenv("MAPLESS_BIN_DIR")) return d;
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return std::filesystem::current_path();
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path();
}

Result<int> default_domain(int fallback) {
  const char* v = std::getenv("MAPLESS_DOMAIN");
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(v, &end, 10);
  if (errno != 0 || *end != '\0' || d < 0 || d > kLastDdsDomain)
    return Status::invalid_argument(std::string("MAPLESS_DOMAIN=") + v + ": expected a DDS domain id in [0, " +
                                    std::to_string(kLastDdsDomain) + "]");
  return static_cast<int>(d);
}

Result<pid_t> spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return Status::io_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + strsignal(WTERMSIG(status));
  return "unknown status";
}

int reap(std::vector<Child>& children) {
  int running = 0;
  for (auto& c : children) {
    if (!c.running) continue;
    if (::waitpid(c.pid, &c.status, WNOHANG) == c.pid) {
      c.running = false;
    } else {
      ++running;
    }
  }
  return running;
}

void stop_all(std::vector<Child>& children, int grace_ms) {
  for (auto& c : children) {
    if (c.running) ::kill(c.pid, SIGTERM);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(grace_ms);
  for (auto& c : children) {
    while (c.running && std::chrono::steady_clock::now() < until) {
      if (::waitpid(c.pid, &c.status, WNOHANG) == c.pid) {
        c.running = false;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    if (c.running) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
  }
}

double cpu_seconds(pid_t pid) {
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  double total_ns = 0;
  bool any = false;
  for (const auto& t : std::filesystem::directory_iterator(tasks, ec)) {
    std::ifstream in(t.path() / "schedstat");
    double run_ns = 0;
    if (in >> run_ns) {
      total_ns += run_ns;
      any = true;
    }
  }
  return any ? total_ns * 1e-9 : -1.0;
}

double busy_cores(const std::vector<CpuSample>& samples, double from_s, double to_s) {
  if (samples.size() < 2 || to_s <= from_s) return -1.0;
  const double margin = 0.1 * (to_s - from_s);
  const double from = from_s + margin, to = to_s - margin;
  const CpuSample* first = nullptr;
  const CpuSample* last = nullptr;
  for (const auto& s : samples) {
    if (s.wall_s < from || s.wall_s > to) continue;
    if (!first) first = &s;
    last = &s;
  }
  if (!first || last == first || last->wall_s <= first->wall_s) return -1.0;
  return (last->cpu_s - first->cpu_s) / (last->wall_s - first->wall_s);
}

}  // namespace mapless::cli
