#include <google/protobuf/text_format.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "mapless/common/args.hpp"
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
  auto maps = load_map_models({rec.map()}, w.laser_range_m(), w.exploration_radius_m());
  if (!maps.ok()) return maps.status().with_context(record_path);
  auto img = render_episode(maps.value(), experiment, rec, cell_px);
  if (!img.ok()) return img.status().with_context(record_path);
  return write_png(img.value(), png);
}

int render_command(const std::vector<std::string>& argv) {
  auto args = Args::parse(argv, {{"config", true}, {"record", true}, {"png", true}, {"cell-px", true}});
  if (!args.ok() || !args->has("config") || !args->has("record") || !args->has("png")) {
    std::cerr << "mapless render: " << (args.ok() ? "--config, --record and --png are required" : args.status().message())
              << "\nusage: mapless render --config FILE --record EPISODE.pbtxt --png OUT.png [--cell-px N]\n";
    return 2;
  }
  const auto px = args->get_int("cell-px", 16, 2, 64);
  if (!px.ok()) {
    std::cerr << "mapless render: " << px.status().message() << "\n";
    return 2;
  }
  auto experiment = load_experiment(*args->get("config"));
  if (!experiment.ok()) {
    std::cerr << "mapless render: " << experiment.status().message() << "\n";
    return 1;
  }
  if (auto s = render_record_file(experiment->config, *args->get("record"), *args->get("png"), static_cast<int>(*px)); !s.is_ok()) {
    std::cerr << "mapless render: " << s.message() << "\n";
    return 1;
  }
  std::printf("wrote %s\n", args->get("png")->c_str());
  return 0;
}

}  // namespace mapless::cli
