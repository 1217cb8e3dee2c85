#include <algorithm>
#include <cstdio>
#include <iostream>

#include "mapless/common/command_line.hpp"
#include "commands.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/optimal.hpp"

namespace mapless::cli {

int optimum_command(const std::vector<std::string>& argv) {
  CLI::App cli("The shortest possible single-robot exploration of a small map (at most 64 cells), by exact "
               "search over every start cell.",
               "mapless optimum");
  std::string config, map, row, note;
  bool cells = false;
  cli.add_option("--config", config, "experiment file (its success_rate and laser)")->required()->type_name("FILE");
  cli.add_option("--map", map, "map file instead of the experiment's first")->type_name("PATH");
  cli.add_option("--row", row, "print one markdown row labelled LABEL (deploy/results.sh)")->type_name("LABEL");
  cli.add_option("--note", note, "with --row: the row's note column")->type_name("TEXT");
  cli.add_flag("--cells", cells, "also one line per start cell: its x and y (cells), steps and metres");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless optimum: " << experiment.status().message() << "\n";
    return 1;
  }
  std::vector<std::string> maps = experiment->map_files;
  if (!map.empty()) maps = {map};
  const auto& world = experiment->config.world();
  auto models = load_world_maps(maps, world, false);
  if (!models.ok()) {
    std::cerr << "mapless optimum: " << models.status().message() << "\n";
    return 1;
  }
  const auto& model = *models.value().front();
  auto steps = optimal_exploration_steps_all(model, world.success_rate());
  if (!steps.ok()) {
    std::cerr << "mapless optimum: " << steps.status().message() << "\n";
    return 1;
  }
  std::vector<double> metres;
  for (int s : steps.value()) metres.push_back(s * kCellSizeM);
  const auto ms = mean_std(metres);
  if (cells) {
    const auto reachable = model.reachable_cells();
    const int width = model.grid().width;
    for (size_t i = 0; i < reachable.size(); ++i) {
      std::printf("cell %d %d: %d steps, %.2f m\n", reachable[i] % width, reachable[i] / width, steps.value()[i],
                  metres[i]);
    }
  }
  if (!row.empty()) {
    std::printf("| %s | %.3f | %.2f ± %.2f | 1.00 | 0.00 | %s |\n", row.c_str(), world.success_rate(), ms.mean, ms.std,
                note.c_str());
  } else {
    std::printf("%s: the shortest path reaching exploration rate %.2f, over all %zu start cells: mean %.2f m (std %.2f), "
                "min %.2f m, max %.2f m\n",
                model.grid().source.c_str(), world.success_rate(), metres.size(), ms.mean, ms.std,
                *std::min_element(metres.begin(), metres.end()), *std::max_element(metres.begin(), metres.end()));
  }
  return 0;
}

}  // namespace mapless::cli
