#include <algorithm>
#include <cstdio>
#include <iostream>

#include "mapless/common/args.hpp"
#include "commands.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/optimal.hpp"

namespace mapless::cli {

int optimum_command(const std::vector<std::string>& argv) {
  auto args = Args::parse(argv, {{"config", true}, {"map", true}, {"row", true}, {"note", true}});
  if (!args.ok() || !args->has("config")) {
    std::cerr << "mapless optimum: " << (args.ok() ? "--config FILE is required" : args.status().message())
              << "\nusage: mapless optimum --config FILE [--map PATH] [--row LABEL [--note TEXT]]\n";
    return 2;
  }
  auto experiment = load_experiment(*args->get("config"));
  if (!experiment.ok()) {
    std::cerr << "mapless optimum: " << experiment.status().message() << "\n";
    return 1;
  }
  std::vector<std::string> maps = experiment->map_files;
  if (const auto m = args->get("map")) maps = {*m};
  const auto& world = experiment->config.world();
  auto models = load_map_models(maps, world.laser_range_m(), world.exploration_radius_m());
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
  if (const auto row = args->get("row")) {
    std::printf("| %s | %.3f | %.2f ± %.2f | 1.00 | 0.00 | %s |\n", row->c_str(), world.success_rate(), ms.mean, ms.std,
                args->get("note").value_or("").c_str());
  } else {
    std::printf("%s: the shortest path reaching exploration rate %.2f, over all %zu start cells: mean %.2f m (std %.2f), "
                "min %.2f m, max %.2f m\n",
                model.grid().source.c_str(), world.success_rate(), metres.size(), ms.mean, ms.std,
                *std::min_element(metres.begin(), metres.end()), *std::max_element(metres.begin(), metres.end()));
  }
  return 0;
}

}  // namespace mapless::cli
