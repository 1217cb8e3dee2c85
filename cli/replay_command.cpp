// `mapless replay`: one robot's moves, made elsewhere (a ROS 2 robot, say), stepped through
// mapless's world from a start cell, with what they explored.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/simulator/world.hpp"

namespace mapless::cli {

int replay_command(const std::vector<std::string>& argv) {
  CLI::App cli("Steps a lone robot's moves through the experiment's world from a start cell and prints what they "
               "explored: the exploration rate after each move is counted, and the move at which the experiment's "
               "success rate was reached. The moves file has one move a line: 0 (+x), 1 (-x), 2 (+y), 3 (-y), or "
               "'stay' (a move the robot did not make, into a wall it did not see).",
               "mapless replay");
  std::string config, moves_path;
  std::vector<int> start;
  cli.add_option("--config", config, "experiment file (one robot; its first map)")->required()->type_name("FILE");
  cli.add_option("--start", start, "start cell: column and row from the bottom")->required()->expected(2)->type_name("X Y");
  cli.add_option("--moves", moves_path, "the moves, one a line")->required()->type_name("FILE");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless replay: " << experiment.status().message() << "\n";
    return 1;
  }
  config::WorldConfig world_config = experiment->config.world();
  if (world_config.num_robots() != 1) {
    std::cerr << "mapless replay: " << config << ": world.num_robots is " << world_config.num_robots() << "; replay takes one robot\n";
    return 1;
  }
  // The moves may run past the episode's own limits: they are the robot's, not the world's.
  world_config.set_max_episode_steps(1000000);
  world_config.set_max_path_m(1e9);
  world_config.set_success_rate(1.0);
  auto models = load_world_maps({experiment->map_files.front()}, world_config, false);
  if (!models.ok()) {
    std::cerr << "mapless replay: " << models.status().message() << "\n";
    return 1;
  }
  std::ifstream in(moves_path);
  if (!in) {
    std::cerr << "mapless replay: cannot read " << moves_path << "\n";
    return 1;
  }
  try {
    World world(std::move(models).value(), world_config, experiment->config.reward());
    const Cell s{start[0], start[1]};
    if (auto st = world.reset(experiment->config.seed(), 0, std::span<const Cell>(&s, 1)); !st.is_ok()) {
      std::cerr << "mapless replay: --start " << s.x << " " << s.y << ": " << st.message() << "\n";
      return 1;
    }
    const double success = experiment->config.world().success_rate();
    std::string word;
    int n = 0, stays = 0, reached_at = -1;
    double reached_path = 0.0;
    for (int line = 1; in >> word; ++line) {
      Action a;
      if (word == "stay") {
        a = Action::kStay;
        ++stays;
      } else if (word == "0" || word == "1" || word == "2" || word == "3") {
        a = static_cast<Action>(word[0] - '0');
      } else {
        std::cerr << "mapless replay: " << moves_path << ":" << line << ": '" << word << "': expected 0, 1, 2, 3 or stay\n";
        return 1;
      }
      if (auto st = world.step(std::span<const Action>(&a, 1)); !st.is_ok()) {
        std::cerr << "mapless replay: " << moves_path << ":" << line << ": " << st.message() << "\n";
        return 1;
      }
      ++n;
      if (world.last().robots[0].collided) {
        std::cerr << "mapless replay: " << moves_path << ":" << line << ": move " << word << " from a cell runs into a wall here; "
                  << "the robot's world and the experiment's disagree\n";
        return 1;
      }
      if (reached_at < 0 && world.last().team_exploration_rate >= success) {
        reached_at = n;
        reached_path = world.last().robots[0].path_length_m;
      }
    }
    std::printf("replay: %d moves (%d stays), exploration rate %.3f, path %.2f m; ", n, stays, world.last().team_exploration_rate,
                world.last().robots[0].path_length_m);
    if (reached_at >= 0) {
      std::printf("success rate %.2f reached after %d moves (%.2f m)\n", success, reached_at, reached_path);
    } else {
      std::printf("success rate %.2f not reached\n", success);
    }
    return 0;
  } catch (const BuildError& e) {
    std::cerr << "mapless replay: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mapless::cli
