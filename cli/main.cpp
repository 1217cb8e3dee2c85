// mapless: the command-line tool for in-process runs. Picks the subcommand and hands over; each
// subcommand parses its own options (CLI11) and has its own --help.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* what;
};

int random_walk(const std::vector<std::string>& a) { return mapless::cli::eval_command(a, true); }
int eval(const std::vector<std::string>& a) { return mapless::cli::eval_command(a, false); }

constexpr Command kCommands[] = {
    {"train", mapless::cli::train_command, "train every learning robot's policy with PPO in one process"},
    {"train-openings", mapless::cli::train_openings_command,
     "train the map-free explorer's choice of opening (a pointer over its openings) with PPO"},
    {"eval", eval, "evaluate the experiment's policies (or a baseline) and print the table"},
    {"random-walk", random_walk, "random-walk episodes in one process, one line each"},
    {"launch", mapless::cli::launch_command, "run the simulator, the agents (and the trainer) as processes over DDS"},
    {"bench", mapless::cli::bench_command, "bench dds: the DDS lockstep benchmark; bench world: large maps; bench targets: the targets table"},
    {"export", mapless::cli::export_onnx_command, "the actor of a checkpoint as an ONNX model (--onnx), for ONNX Runtime or TensorRT"},
    {"export-policy", mapless::cli::export_command, "the actor of a checkpoint alone, for an agent on a robot's board"},
    {"export-scans", mapless::cli::export_scans_command, "the world's laser in every cell of a map, for another simulator to mirror"},
    {"generate-maps", mapless::cli::generate_maps_command, "seeded buildings (rooms, corridors, halls) written as ASCII maps"},
    {"replay", mapless::cli::replay_command, "a lone robot's moves made elsewhere, stepped through the world: what they explored"},
    {"render", mapless::cli::render_command, "a picture of a recorded episode"},
    {"map-info", mapless::cli::map_info_command, "how a map is read onto the 0.2 m grid, its areas and warnings, a picture"},
    {"optimum", mapless::cli::optimum_command, "the shortest exploration of a small map, by exact search"},
};

void usage(std::FILE* to) {
  std::fputs("mapless: mapless multi-robot exploration with deep reinforcement learning\n"
             "usage: mapless COMMAND [OPTIONS]   (mapless COMMAND --help lists a command's options)\n"
             "commands:\n",
             to);
  for (const auto& c : kCommands) std::fprintf(to, "  %-14s %s\n", c.name, c.what);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs("mapless: a command is required\n", stderr);
    usage(stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    usage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (command == c.name) return c.run(std::vector<std::string>(argv + 2, argv + argc));
  }
  std::fprintf(stderr, "mapless: unknown command '%s'\n", command.c_str());
  usage(stderr);
  return 2;
}
