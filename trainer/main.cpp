// mapless-trainer: parse, load the experiment, build the trainer, update until done or a signal,
// exit non-zero on failure.
#include <cstdio>
#include <iostream>

#include "mapless/dds/process.hpp"
#include "mapless/dds/trainer_app.hpp"

int main(int argc, char** argv) {
  using namespace mapless;
  constexpr const char* kUsage =
      "usage: mapless-trainer --config FILE [--domain D] [--profile udp_loopback|shm|FILE.xml:PROFILE] [--seed S] [--security DIR]\n"
      "                       [--envs N] [--steps N] [--out DIR] [--resume] [--quiet]\n";
  auto args = Args::parse({argv + 1, argv + argc},
                          mapless::dds::with_process_options({{"envs", true}, {"steps", true}, {"out", true}, {"quiet", false}, {"resume", false}}));
  if (!args.ok()) {
    std::cerr << "mapless-trainer: " << args.status().message() << "\n" << kUsage;
    return 2;
  }
  auto common = mapless::dds::read_process_options(args.value());
  if (!common.ok()) {
    std::cerr << "mapless-trainer: " << common.status().message() << "\n";
    return 2;
  }
  mapless::dds::TrainerOptions o;
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.seed = common->seed;
  const auto envs = args->get_int("envs", 1, 1, 1024);
  if (!envs.ok()) {
    std::cerr << "mapless-trainer: " << envs.status().message() << "\n";
    return 2;
  }
  o.envs = static_cast<int>(*envs);
  if (args->has("steps")) {
    const auto steps = args->get_int("steps", 0, 1, 1000000000000LL);
    if (!steps.ok()) {
      std::cerr << "mapless-trainer: " << steps.status().message() << "\n";
      return 2;
    }
    o.total_steps = *steps;
  }
  o.out_dir = args->get("out").value_or("");
  o.progress = !args->has("quiet");
  o.resume = args->has("resume");
  try {
    mapless::dds::TrainerApp app(common->experiment, o);
    const auto& stop = mapless::dds::install_stop_handler();
    if (auto s = app.run(stop); !s.is_ok()) {
      std::cerr << s.message() << "\n";
      return 1;
    }
    std::printf("mapless-trainer: %llu rollouts received, %llu used, %llu stale\n", static_cast<unsigned long long>(app.rollouts_received()),
                static_cast<unsigned long long>(app.rollouts_used()), static_cast<unsigned long long>(app.stale_rollouts()));
    std::printf("mapless-trainer: %lld env steps; %llu stale rollouts; %llu rejected samples%s%s\n", static_cast<long long>(app.env_steps()),
                static_cast<unsigned long long>(app.stale_rollouts()), static_cast<unsigned long long>(app.rejected_samples()),
                app.rejected_samples() ? ": " : "", app.rejected_summary().c_str());
    for (int r : app.learning_robots()) {
      std::printf("mapless-trainer: robot %d: mean return of the first 50 episodes %.2f, of the last 50 %.2f\n", r,
                  app.first_return(r, 50), app.recent_return(r, 50));
    }
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless-trainer: " << e.what() << "\n";
    return 1;
  }
}
