// mapless: the command-line tool for in-process runs. Parses the subcommand and hands over.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

void usage(std::FILE* to) {
  std::fputs(
      "usage: mapless COMMAND [OPTIONS]\n"
      "commands:\n"
      "  random-walk --config FILE [--episodes N] [--seed S] [--map PATH]\n"
      "      run random-walk episodes in one process and print exploration rate and path length\n"
      "  eval --config FILE [--map PATH] [--episodes N] [--seed S] [--json OUT] [--baseline random|frontier]\n"
      "       [--greedy] [--policy ROBOT=CHECKPOINT]... [--verbose]\n"
      "      evaluate the experiment's policies (or a baseline) over N episodes and print the table\n"
      "  train --config FILE [--out DIR] [--steps N] [--seed S] [--init ROBOT=CHECKPOINT]...\n"
      "      train every learning robot's policy with PPO in one process; checkpoints and CSV metrics in DIR\n"
      "  launch --config FILE [--episodes N] [--out DIR] [--domain D] [--profile P] [--greedy] [--policy R=CKPT]...\n"
      "      run the simulator and one agent per robot as separate processes over DDS (evaluation)\n"
      "  bench dds --config FILE [--agents 1,2,4,8] [--ticks T] [--profiles shm,udp_loopback] [--one-robot-policy CKPT]\n"
      "      the DDS lockstep benchmark: a simulator and N agent processes for T ticks; ticks/s and tick latency\n"
      "  export-policy --in CHECKPOINT --out POLICY\n"
      "      the actor alone (no critic, no optimiser state), for an agent on a robot's board\n"
      "  render --config FILE --record EPISODE.pbtxt --png OUT.png [--cell-px N]\n"
      "      a picture of a recorded episode: obstacles, explored cells, each robot's path, 1 m scale bar\n"
      "  optimum --config FILE [--map PATH]\n"
      "      the shortest possible single-robot exploration of a small map (at most 64 cells), by exact search\n",
      to);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string command = argv[1];
  const std::vector<std::string> rest(argv + 2, argv + argc);
  if (command == "random-walk") return mapless::cli::eval_command(rest, true);
  if (command == "eval") return mapless::cli::eval_command(rest, false);
  if (command == "train") return mapless::cli::train_command(rest);
  if (command == "optimum") return mapless::cli::optimum_command(rest);
  if (command == "launch") return mapless::cli::launch_command(rest);
  if (command == "render") return mapless::cli::render_command(rest);
  if (command == "bench") return mapless::cli::bench_command(rest);
  if (command == "export-policy") return mapless::cli::export_command(rest);
  if (command == "--help" || command == "-h" || command == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "mapless: unknown command '%s'\n", command.c_str());
  usage(stderr);
  return 2;
}
