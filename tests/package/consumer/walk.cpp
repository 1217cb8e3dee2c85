// Loads a map with the installed world library and walks one robot along +x until it collides or
// the episode ends; prints the exploration rate reached.
#include <cstdio>
#include <vector>

#include "mapless/simulator/map_model.hpp"
#include "mapless/simulator/world.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: walk MAP\n");
    return 2;
  }
  auto maps = mapless::load_map_models({argv[1]}, 3.5, 2.0);
  if (!maps.ok()) {
    std::fprintf(stderr, "walk: %s\n", maps.status().message().c_str());
    return 1;
  }
  mapless::config::WorldConfig world;
  mapless::config::RewardConfig reward;
  mapless::World w(std::move(maps).value(), world, reward);
  w.reset(7);
  const std::vector<mapless::Action> actions = {static_cast<mapless::Action>(0)};
  int steps = 0;
  while (!w.last().done && steps < 1000) {
    if (!w.step(actions).is_ok()) return 1;
    ++steps;
  }
  std::printf("walk: %d steps, exploration rate %.3f\n", steps, w.last().team_exploration_rate);
  return 0;
}
