#pragma once
// The subcommands of the `mapless` tool. Each returns the process exit code.

#include <string>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless_config.pb.h"

namespace mapless::cli {

/// `mapless eval --config FILE [...]`; with `random_walk` the random-walk baseline, one line
/// per episode (`mapless random-walk`).
int eval_command(const std::vector<std::string>& args, bool random_walk);

/// `mapless optimum --config FILE [--map PATH]`: the exact shortest exploration of a small map.
int optimum_command(const std::vector<std::string>& args);

/// `mapless launch --config FILE [...]`: simulator and agents as separate processes over DDS.
int launch_command(const std::vector<std::string>& args);

/// `mapless bench dds --config FILE [--agents N,...] [--ticks T] [...]`: the DDS lockstep benchmark.
int bench_command(const std::vector<std::string>& args);

/// `mapless bench world --config FILE [--sizes N,...]`: eval on large open maps, wall time and memory.
int bench_world_command(const std::vector<std::string>& args);

/// `mapless bench targets [--core FILE] [--dds FILE]`: the benchmark targets beside a run's figures.
int bench_targets_command(const std::vector<std::string>& args);

/// `mapless export-policy --in CHECKPOINT --out POLICY`: the actor alone, for inference.
int export_command(const std::vector<std::string>& args);
/// `mapless export --policy CHECKPOINT --onnx OUT`: the actor as an ONNX model.
int export_onnx_command(const std::vector<std::string>& args);
/// `mapless export-scans --config E --out FILE`: the world's scan in every reachable cell of a map.
int export_scans_command(const std::vector<std::string>& args);

/// `mapless generate-maps --kind K --size WxH --count N --seed S --out DIR`: seeded buildings as ASCII maps.
int generate_maps_command(const std::vector<std::string>& args);
/// `mapless replay --config E --start X Y --moves FILE`: a lone robot's moves through the world.
int replay_command(const std::vector<std::string>& args);

/// `mapless map-info MAP [--png OUT.png]`: how a map is read onto the grid, its areas, warnings.
int map_info_command(const std::vector<std::string>& args);

/// `mapless render --config FILE --record EPISODE --png OUT`: a picture of a recorded episode.
int render_command(const std::vector<std::string>& args);

/// Renders a record file to a PNG (used by render, eval --png and launch --png).
Status render_record_file(const config::Experiment& experiment, const std::string& record_path, const std::string& png, int cell_px);

/// `mapless train --config FILE [--out DIR] [--steps N] [--seed S] [--init ROBOT=CHECKPOINT]...`
int train_command(const std::vector<std::string>& args);

/// `mapless train-openings --config FILE --out POLICY [--steps N] [...]`: the map-free explorer's learned
/// choice of opening.
int train_openings_command(const std::vector<std::string>& args);

}  // namespace mapless::cli
