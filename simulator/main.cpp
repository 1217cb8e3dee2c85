// mapless-sim: parse, load the experiment and its maps, build the simulator, run until done or a
// signal, exit non-zero on failure.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "mapless/dds/process.hpp"
#include "mapless/dds/sim_app.hpp"

int main(int argc, char** argv) {
  using namespace mapless;
  CLI::App cli("The simulator process: owns the grid worlds, publishes each robot's scan, pose and step "
               "feedback over DDS tick by tick, and steps the worlds on the agents' moves.",
               "mapless-sim");
  mapless::dds::ProcessArgs process;
  mapless::dds::add_process_options(cli, process);
  mapless::dds::SimOptions o;
  bool quiet = false;
  cli.add_option("--envs", o.envs, "environments stepped side by side")->check(integer_in(1, 1024))->capture_default_str();
  cli.add_option("--episodes", o.episodes, "stop after this many finished episodes over all environments; 0: never")
      ->check(integer_in(0, 1000000000))
      ->capture_default_str();
  cli.add_option("--deadline-ms", o.deadline_ms, "how long a tick waits for every live robot's action, in ms")
      ->check(integer_in(1, 600000))
      ->capture_default_str();
  cli.add_option("--startup-timeout-ms", o.startup_timeout_ms, "how long to wait for the agents to be discovered, in ms")
      ->check(integer_in(0, 3600000))
      ->capture_default_str();
  cli.add_option("--observers", o.observers, "viewers (mapless-view) to wait for before the first tick, besides the agents")
      ->check(integer_in(0, 64))
      ->capture_default_str();
  cli.add_option("--tick-ms", o.tick_period_ms, "each tick lasts at least this long, in ms (0: as fast as the agents answer)")
      ->check(integer_in(0, 60000))
      ->capture_default_str();
  cli.add_option("--ticks", o.ticks, "stop after this many ticks; 0: no limit")->check(integer_in(0, 1000000000000LL))->capture_default_str();
  cli.add_option("--records", o.records_dir, "write every episode's record (Protobuf text) into this folder")->type_name("DIR");
  cli.add_flag("--quiet", quiet, "no progress line per episode");
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
  auto common = mapless::dds::read_process_options(process);
  if (!common.ok()) {
    std::cerr << "mapless-sim: " << common.status().message() << "\n";
    return 2;
  }
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  o.progress = !quiet;
  try {
    const auto& world = common->experiment.config.world();
    std::vector<std::string> map_notes;
    auto maps = value_or_throw(load_world_maps(common->experiment.map_files, world, false, &map_notes));
    for (const auto& note : map_notes) std::cerr << "mapless-sim: " << note << "\n";
    mapless::dds::SimApp app(common->experiment, std::move(maps), o);
    const auto& stop = mapless::dds::install_stop_handler();
    if (auto s = app.run(stop); !s.is_ok()) {
      std::cerr << s.message() << "\n";
      return 1;
    }
    std::fprintf(stderr, "mapless-sim: %llu late actions, %llu rejected samples%s%s\n", static_cast<unsigned long long>(app.late_actions()),
                 static_cast<unsigned long long>(app.rejected_samples()), app.rejected_samples() ? ": " : "", app.rejected_summary().c_str());
    // Tick timing: what `mapless bench dds` reads.
    std::vector<float> us = app.tick_us();
    if (!us.empty()) {
      double total = 0;
      for (float v : us) total += v;
      std::sort(us.begin(), us.end());
      std::fprintf(stderr, "mapless-sim: %zu ticks, %.0f ticks/s, tick latency p50 %.1f us, p99 %.1f us\n", us.size(), 1e6 * static_cast<double>(us.size()) / total,
                   us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)]);
      const auto [from_s, to_s] = app.ticking_s();
      std::fprintf(stderr, "mapless-sim: ticking from %.6f s to %.6f s of the steady clock\n", from_s, to_s);
    }
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless-sim: " << e.what() << "\n";
    return 1;
  }
}
