#pragma once
// Loading and validating experiment files (Protobuf text format, schema idl/mapless_config.proto).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless_config.pb.h"

namespace mapless {

/// An experiment file after parsing, validation and resolution of its map paths.
struct ExperimentFile {
  config::Experiment config;
  /// The file it was read from ("" when parsed from a string).
  std::string path;
  /// Every map file named by config.map, resolved against the file's folder and expanded
  /// from folders (sorted), then the names of the generated_maps families' buildings, so that
  /// map i is the same map on every run.
  std::vector<std::string> map_files;
};

/// Parses `text` (Protobuf text format) as an Experiment; `source` names it in errors.
/// Unknown fields, wrong types and syntax errors are refused with line and column.
Result<config::Experiment> parse_experiment(const std::string& text, const std::string& source);

/// Checks every field's range and the fields' consistency; the error names `source`,
/// each offending field, its value and the allowed range.
Status validate_experiment(const config::Experiment& experiment, const std::string& source);

/// ok, or kFailedPrecondition naming `source` and the field when the experiment asks for what only
/// the in-process system runs: macro moves (exploration.move_cells > 1), which the DDS simulator
/// does not make (it steps every robot one cell per tick). The DDS processes and `mapless launch`
/// call it after loading.
Status check_runs_over_dds(const config::Experiment& experiment, const std::string& source);

/// check_runs_over_dds, and what distributed training cannot do: a teacher (ppo.teacher), which
/// needs the map, and the opening action (exploration.seen.opening_action). Names `source` and the field.
Status check_trains_over_dds(const config::Experiment& experiment, const std::string& source);

/// Whether load_experiment resolves the maps: a process that never reads a map (an agent on a
/// robot, which has none) leaves map_files empty and does not need the files.
enum class MapFiles { kResolve, kIgnore };

/// Reads, parses, validates `path` and resolves its maps (relative to the file's folder).
Result<ExperimentFile> load_experiment(const std::string& path, MapFiles maps = MapFiles::kResolve);

/// Map names of the building generator start with this: "generated:KIND_WxH_SEED".
inline constexpr const char* kGeneratedMapPrefix = "generated:";
/// Whether `name` names a generated building rather than a file.
bool is_generated_map_name(const std::string& name);
/// "generated:KIND_WxH_SEED" (sizes in cells; KIND rooms, corridors or hall).
std::string generated_map_name(const std::string& kind, int width, int height, std::uint64_t seed);
/// The names of a family's buildings, in seed order.
std::vector<std::string> generated_map_names(const config::GeneratedMaps& family);

/// Expands map entries (files or folders of .txt/.yaml maps) relative to `base_dir`; generated
/// buildings' names pass as they are.
Result<std::vector<std::string>> resolve_map_paths(const std::vector<std::string>& entries,
                                                   const std::string& base_dir, const std::string& source);

/// A path named in an experiment file (a policy, a checkpoint), resolved against that file's folder;
/// absolute paths stay as they are.
std::string resolve_experiment_path(const ExperimentFile& experiment, const std::string& path);

/// The configuration of robot `robot` (defaults when the experiment has no entry for it; robot[0]'s
/// for every robot with team.share_policy).
config::RobotConfig robot_config(const config::Experiment& experiment, int robot);

/// Team sizes of training episodes, [min, max] robots: team.min_robots and max_robots, each 0
/// standing for world.num_robots.
std::pair<int, int> team_sizes(const config::Experiment& experiment);

/// Points of the combined other-robots vector (others_points, or trajectory_points if 0).
int others_points(const config::ExplorationConfig& exploration);

}  // namespace mapless
