// mapless-view: parse, load the experiment and its maps, build the viewer, run until the run ends
// or a signal, exit non-zero on failure.
#include <cstdio>
#include <iostream>

#include "mapless/dds/process.hpp"
#include "mapless/dds/view_app.hpp"

int main(int argc, char** argv) {
  using namespace mapless;
  CLI::App cli("The viewer: joins a running experiment's DDS domain without taking part in it (it only reads), "
               "serves one environment live over the Foxglove WebSocket protocol with a page for any browser at "
               "http://BIND:PORT/, and can record it into an MCAP file.",
               "mapless-view");
  mapless::dds::ProcessArgs process;
  mapless::dds::add_process_options(cli, process);
  mapless::dds::ViewOptions o;
  bool quiet = false, no_server = false, keep_going = false;
  cli.add_option("--port", o.port, "port of the WebSocket server and the page; 0 picks a free one")
      ->check(integer_in(0, 65535))
      ->capture_default_str();
  cli.add_option("--bind", o.bind, "address to listen on (another than loopback lets other machines watch)")->capture_default_str();
  cli.add_flag("--no-server", no_server, "serve nothing (with --mcap: only record)");
  cli.add_option("--mcap", o.mcap, "record the environment into this MCAP file")->type_name("OUT.mcap");
  cli.add_option("--client-queue", o.client_queue, "messages queued per live client; past it, its oldest are dropped")
      ->check(integer_in(1, 1000000))
      ->capture_default_str();
  cli.add_option("--envs", o.envs, "environments the simulator hosts (its --envs)")->check(integer_in(1, 1024))->capture_default_str();
  cli.add_option("--env", o.env, "the environment shown")->check(integer_in(0, 1023))->capture_default_str();
  cli.add_option("--max-rate", o.max_rate_hz, "live frames per second at most")->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  cli.add_option("--episodes", o.episodes, "stop after this many episodes of the environment; 0: when the run ends")
      ->check(integer_in(0, 1000000000))
      ->capture_default_str();
  cli.add_flag("--keep-going", keep_going, "keep serving after the simulator's last episode, until a signal");
  cli.add_flag("--quiet", quiet, "no line per episode");
  if (auto code = parse_command_line(cli, argc, argv)) return *code;
  auto common = mapless::dds::read_process_options(process);
  if (!common.ok()) {
    std::cerr << "mapless-view: " << common.status().message() << "\n";
    return 2;
  }
  o.domain_id = common->domain_id;
  o.profile = common->profile;
  o.progress = !quiet;
  o.stop_after_last = !keep_going;
  if (no_server) o.port = -1;
  try {
    // The maps exactly as mapless-sim loads them, so that an episode's seed draws the same map and starts.
    const auto& world = common->experiment.config.world();
    auto maps = value_or_throw(load_world_maps(common->experiment.map_files, world, false));
    mapless::dds::ViewApp app(common->experiment, std::move(maps), o);
    if (app.port() >= 0) std::fprintf(stderr, "mapless-view: open http://%s:%d/ (Foxglove: ws://%s:%d)\n", o.bind.c_str(), app.port(), o.bind.c_str(), app.port());
    const auto& stop = mapless::dds::install_stop_handler();
    const Status s = app.run(stop);
    const auto st = app.stats();
    std::fprintf(stderr,
                 "mapless-view: %llu ticks and %llu episodes seen, %llu episodes lost, %llu moves inferred, %llu live frames, %llu messages recorded, "
                 "%llu rejected samples%s%s, %llu client messages dropped, %llu clients dropped\n",
                 static_cast<unsigned long long>(st.ticks), static_cast<unsigned long long>(st.episodes),
                 static_cast<unsigned long long>(st.lost_episodes), static_cast<unsigned long long>(st.inferred_moves),
                 static_cast<unsigned long long>(st.live_frames),
                 static_cast<unsigned long long>(st.recorded_messages), static_cast<unsigned long long>(st.rejected_samples),
                 st.rejected_samples ? ": " : "", app.rejected_summary().c_str(),
                 static_cast<unsigned long long>(st.dropped_client_messages), static_cast<unsigned long long>(st.dropped_clients));
    if (!s.is_ok()) {
      std::cerr << "mapless-view: " << s.message() << "\n";
      return 1;
    }
    if (!o.mcap.empty()) std::fprintf(stderr, "mapless-view: recorded %s\n", o.mcap.c_str());
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless-view: " << e.what() << "\n";
    return 1;
  }
}
