#pragma once
// Pictures of episodes like the dissertation's figures 7.12-7.18: obstacles, explored cells, each
// robot's path in its own colour, start (ring) and end (disc) marks, and a 1 m scale bar.

#include <span>
#include <string>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/simulator/world.hpp"
#include "mapless_config.pb.h"
#include "mapless_record.pb.h"

namespace mapless {

/// An RGB image, row 0 at the top.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Replays `record` in a world built from `maps` and `experiment` (the record's seed, map, team
/// size and start cells, then its actions) and draws the final state, `cell_px` pixels per cell. Fails if the
/// record's map is not among `maps` or a replayed step differs from the recorded one.
Result<Image> render_episode(const std::vector<std::shared_ptr<const MapModel>>& maps,
                             const config::Experiment& experiment, const record::Episode& record, int cell_px = 16);

/// Draws `world` as it stands: obstacles, explored cells, and robot r's path `paths[r]` (cells,
/// oldest first; its current cell alone when there is none) with its start and end marks,
/// `cell_px` pixels per cell, and the 1 m scale bar below.
Image render_world(const World& world, std::span<const std::vector<Cell>> paths, int cell_px = 16);

/// Writes an image as PNG.
Status write_png(const Image& image, const std::string& path);

}  // namespace mapless
