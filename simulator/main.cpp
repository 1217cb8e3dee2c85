// mapless-sim: parse, load the experiment and its maps, build the simulator, run until done or a
// signal, exit non-zero on failure.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "mapless/dds/process.hpp"
#include "mapless/dds/sim_app.hpp"

int main(int argc, char** argv) {
  using namespace mapless;
  constexpr const char* kUsage =
      "usage: mapless-sim --config FILE [--domain D] [--profile udp_loopback|shm|FILE.xml:PROFILE] [--seed S] [--security DIR]\n"
      "                   [--envs N] [--episodes N] [--deadline-ms MS] [--startup-timeout-ms MS]\n"
      "                   [--records DIR] [--ticks N] [--quiet]\n";
  auto args = Args::parse({argv + 1, argv + argc},
                          mapless::dds::with_process_options({{"envs", true}, {"episodes", true}, {"deadline-ms", true}, {"records", true}, {"quiet", false},
                                                            {"startup-timeout-ms", true}, {"ticks", true}}));
  if (!args.ok()) {
    std::cerr << "mapless-sim: " << args.status().message() << "\n" << kUsage;
    return 2;
  }
  auto common = mapless::dds::read_process_options(args.value());
  if (!common.ok()) {
    std::cerr << "mapless-sim: " << common.status().message() << "\n";
    return 2;
  }
  mapless::dds::SimOptions o;
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  const auto envs = args->get_int("envs", 1, 1, 1024);
  const auto episodes = args->get_int("episodes", 0, 0, 1000000000);
  const auto deadline = args->get_int("deadline-ms", 2000, 1, 600000);
  const auto startup = args->get_int("startup-timeout-ms", 30000, 0, 3600000);
  const auto ticks = args->get_int("ticks", 0, 0, 1000000000000LL);
  for (const auto* r : {&envs, &episodes, &deadline, &startup, &ticks}) {
    if (!r->ok()) {
      std::cerr << "mapless-sim: " << r->status().message() << "\n";
      return 2;
    }
  }
  o.envs = static_cast<int>(*envs);
  o.episodes = *episodes;
  o.deadline_ms = static_cast<int>(*deadline);
  o.startup_timeout_ms = static_cast<int>(*startup);
  o.ticks = *ticks;
  o.records_dir = args->get("records").value_or("");
  o.progress = !args->has("quiet");
  try {
    const auto& world = common->experiment.config.world();
    auto maps = value_or_throw(load_map_models(common->experiment.map_files, world.laser_range_m(), world.exploration_radius_m()));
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
