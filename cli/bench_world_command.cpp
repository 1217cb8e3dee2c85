// `mapless bench world`: what a large map costs. For each side length N it writes an open map of
// N x N cells (a wall border and a pillar every 20 cells) and runs `mapless eval` on it as a
// process of its own, so that the figures are that process's alone: the wall time until its
// episodes ended and its peak resident memory (getrusage's maxrss via wait4). The reference map
// is run the same way, for comparison.
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "json_file.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/simulator/grid_map.hpp"
#include "process_util.hpp"

namespace mapless::cli {
namespace {

namespace fs = std::filesystem;

struct WorldRun {
  std::string map;
  int width = 0, height = 0;
  double wall_s = 0, peak_rss_mb = 0;
  std::string error;
};

// An open N x N map: a border of walls and a pillar every 20 cells.
Status write_open_map(const fs::path& path, int n) {
  std::ofstream f(path);
  for (int y = 0; y < n; ++y) {
    std::string row(static_cast<size_t>(n), '.');
    if (y == 0 || y == n - 1) {
      row.assign(static_cast<size_t>(n), '#');
    } else {
      row.front() = row.back() = '#';
      if (y % 20 == 10) {
        for (int x = 10; x < n - 1; x += 20) row[static_cast<size_t>(x)] = '#';
      }
    }
    f << row << '\n';
  }
  if (!f) return Status::io_error("cannot write " + path.string());
  return Status::ok();
}

WorldRun run_eval(const std::string& config, const fs::path& map, int episodes, const fs::path& log) {
  WorldRun run;
  run.map = map.string();
  const std::vector<std::string> cmd = {
      (bin_dir() / "mapless").string(), "eval",    "--config", config, "--map", map.string(), "--episodes",
      std::to_string(episodes),         "--greedy"};
  const auto start = std::chrono::steady_clock::now();
  auto pid = spawn(cmd, log.string());
  if (!pid.ok()) {
    run.error = pid.status().message();
    return run;
  }
  int status = 0;
  rusage usage{};
  if (::wait4(*pid, &status, 0, &usage) != *pid) {
    run.error = "cannot wait for mapless eval";
    return run;
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line)) {
      if (!line.empty()) last = line;
    }
    run.error = "mapless eval stopped with " + describe(status) + ": " + last;
  }
  return run;
}

}  // namespace

int bench_world_command(const std::vector<std::string>& argv) {
  CLI::App cli(
      "What a large map costs: for each side N, `mapless eval` of FILE's policy on an open N x N map, as a "
      "process of its own; its wall time and peak resident memory. The reference map is run too.",
      "mapless bench world");
  std::string config, sizes_arg = "1000,4000", out_arg = "runs/bench-world", json, reference;
  int episodes = 1;
  cli.add_option("--config", config, "experiment file whose policy is evaluated")
      ->required()
      ->check(CLI::ExistingFile)
      ->type_name("FILE");
  cli.add_option("--sizes", sizes_arg, "map sides in cells, comma-separated, each in [10, 4096]")
      ->capture_default_str();
  cli.add_option("--episodes", episodes, "episodes per map")->check(integer_in(1, 1000))->capture_default_str();
  cli.add_option("--reference", reference, "a map run first for comparison (default: the experiment's first map)")
      ->check(CLI::ExistingFile)
      ->type_name("MAP");
  cli.add_option("--out", out_arg, "folder of the maps and logs")->capture_default_str()->type_name("DIR");
  cli.add_option("--json", json, "also write the runs as JSON (schema: docs/json.md)")->type_name("OUT");
  if (auto code = parse_command_line(cli, argv)) return *code;
  std::vector<int> sizes;
  {
    std::stringstream ss(sizes_arg);
    for (std::string item; std::getline(ss, item, ',');) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || v < 10 || v > kMaxMapSideCells) {
        std::cerr << "mapless bench world: --sizes " << sizes_arg << ": '" << item << "' is not a side in [10, "
                  << kMaxMapSideCells << "]\n";
        return 2;
      }
      sizes.push_back(static_cast<int>(v));
    }
  }
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless bench world: " << experiment.status().message() << "\n";
    return 1;
  }
  const fs::path out = out_arg;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "mapless bench world: --out " << out.string() << ": " << ec.message() << "\n";
    return 1;
  }
  std::vector<std::pair<fs::path, int>> maps;
  maps.emplace_back(reference.empty() ? fs::path(experiment->map_files.front()) : fs::path(reference), 0);
  for (const int n : sizes) {
    const fs::path p = out / ("open_" + std::to_string(n) + ".txt");
    if (auto s = write_open_map(p, n); !s.is_ok()) {
      std::cerr << "mapless bench world: " << s.message() << "\n";
      return 1;
    }
    maps.emplace_back(p, n);
  }
  std::vector<WorldRun> runs;
  bool failed = false;
  for (const auto& [path, n] : maps) {
    std::fprintf(stderr, "mapless bench world: %s, %d episode(s)\n", path.string().c_str(), episodes);
    WorldRun run = run_eval(config, path, episodes, out / (path.stem().string() + ".log"));
    auto grid = load_map(path.string());
    if (grid.ok()) {
      run.width = grid->width;
      run.height = grid->height;
    }
    failed = failed || !run.error.empty();
    runs.push_back(std::move(run));
  }
  std::printf("| map | cells | episodes | wall (s) | peak memory (MB) |\n|---|---|---|---|---|\n");
  for (const auto& r : runs) {
    if (r.error.empty()) {
      std::printf("| %s | %d x %d | %d | %.2f | %.0f |\n", fs::path(r.map).filename().string().c_str(), r.width,
                  r.height, episodes, r.wall_s, r.peak_rss_mb);
    } else {
      std::printf("| %s | %d x %d | %d | failed: %s | |\n", fs::path(r.map).filename().string().c_str(), r.width,
                  r.height, episodes, r.error.c_str());
    }
  }
  if (!json.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : runs) {
      nlohmann::json run = {
          {"map", r.map}, {"width", r.width}, {"height", r.height}, {"episodes", episodes}, {"ok", r.error.empty()}};
      if (r.error.empty()) {
        run.update({{"wall_s", r.wall_s}, {"peak_rss_mb", r.peak_rss_mb}});
      } else {
        run["error"] = r.error;
      }
      j.push_back(std::move(run));
    }
    if (auto s = write_json_file(json, j); !s.is_ok()) {
      std::cerr << "mapless bench world: " << s.message() << "\n";
      return 1;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace mapless::cli
