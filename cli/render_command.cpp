#include <google/protobuf/text_format.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/render.hpp"

namespace mapless::cli {

Status render_record_file(const config::Experiment& experiment, const std::string& record_path, const std::string& png, int cell_px) {
  std::ifstream in(record_path);
  if (!in) return Status::not_found(record_path + ": cannot open episode record");
  std::ostringstream text;
  text << in.rdbuf();
  record::Episode rec;
  if (!google::protobuf::TextFormat::ParseFromString(text.str(), &rec)) {
    return Status::invalid_argument(record_path + ": not an episode record");
  }
  const auto& w = experiment.world();
  auto maps = load_world_maps({rec.map()}, w, false);
  if (!maps.ok()) return maps.status().with_context(record_path);
  auto img = render_episode(maps.value(), experiment, rec, cell_px);
  if (!img.ok()) return img.status().with_context(record_path);
  return write_png(img.value(), png);
}

int render_command(const std::vector<std::string>& argv) {
  CLI::App cli("Draws a recorded episode: obstacles, explored cells, each robot's path, a 1 m scale bar.", "mapless render");
  std::string config, record, png;
  int cell_px = 16;
  cli.add_option("--config", config, "experiment file of the run")->required()->type_name("FILE");
  cli.add_option("--record", record, "episode record (from --records)")->required()->type_name("EPISODE.pbtxt");
  cli.add_option("--png", png, "picture to write")->required()->type_name("OUT.png");
  cli.add_option("--cell-px", cell_px, "pixels per 0.2 m cell")->check(integer_in(2, 64))->capture_default_str();
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto experiment = load_experiment(config);
  if (!experiment.ok()) {
    std::cerr << "mapless render: " << experiment.status().message() << "\n";
    return 1;
  }
  if (auto s = render_record_file(experiment->config, record, png, cell_px); !s.is_ok()) {
    std::cerr << "mapless render: " << s.message() << "\n";
    return 1;
  }
  std::printf("wrote %s\n", png.c_str());
  return 0;
}
}  // namespace mapless::cli
