#include "mapless/common/config.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mapless/common/rng.hpp"
#include "mapless/common/types.hpp"

namespace mapless {
namespace {

namespace fs = std::filesystem;

// Collects the parser's messages with 1-based line and column.
// Names the field being set where it can: the last `name:` before the error on its line.
class CollectErrors : public google::protobuf::io::ErrorCollector {
 public:
  explicit CollectErrors(const std::string& text) : text_(text) {}
  void AddError(int line, int column, const std::string& message) override {
    errors_ += "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) + ": " + message;
    const std::string field = field_before(line, column);
    if (!field.empty()) errors_ += " (field '" + field + "')";
    errors_ += "\n";
  }
  const std::string& errors() const { return errors_; }

 private:
  std::string field_before(int line, int column) const {
    size_t begin = 0;
    for (int l = 0; l < line && begin != std::string::npos; ++l) {
      begin = text_.find('\n', begin);
      if (begin != std::string::npos) ++begin;
    }
    if (begin == std::string::npos) return "";
    const std::string before = text_.substr(begin, static_cast<size_t>(std::max(column, 0)));
    const size_t colon = before.rfind(':');
    if (colon == std::string::npos) return "";
    size_t end = colon;
    while (end > 0 && before[end - 1] == ' ') --end;
    size_t start = end;
    while (start > 0 && (std::isalnum(static_cast<unsigned char>(before[start - 1])) || before[start - 1] == '_'))
      --start;
    return before.substr(start, end - start);
  }

  const std::string& text_;
  std::string errors_;
};

std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Accumulates range errors, each naming the field, its value and the allowed range.
class RangeChecker {
 public:
  // Closed or open bounds: '[' / '(' for lo, ']' / ')' for hi.
  void check(const std::string& field, double value, char lo_bracket, double lo, double hi, char hi_bracket) {
    const bool lo_ok = lo_bracket == '[' ? value >= lo : value > lo;
    const bool hi_ok = hi_bracket == ']' ? value <= hi : value < hi;
    if (!std::isfinite(value) || !lo_ok || !hi_ok) {
      errors_.push_back(field + " = " + format_number(value) + " is out of range " + lo_bracket + format_number(lo) +
                        ", " + format_number(hi) + hi_bracket);
    }
  }
  void fail(const std::string& message) { errors_.push_back(message); }
  Status status(const std::string& source) const {
    if (errors_.empty()) return Status::ok();
    std::string message = source + ": invalid experiment:";
    for (const auto& e : errors_) message += "\n  " + e;
    return Status::invalid_argument(message);
  }

 private:
  std::vector<std::string> errors_;
};

void check_exploration_reward(RangeChecker& c, const std::string& prefix, const config::ExplorationReward& r) {
  c.check(prefix + ".collision", r.collision(), '[', -1e6, 0, ']');
  c.check(prefix + ".success", r.success(), '[', 0, 1e6, ']');
  c.check(prefix + ".new_cell", r.new_cell(), '[', -1e6, 1e6, ']');
  c.check(prefix + ".new_position", r.new_position(), '[', -1e6, 1e6, ']');
  c.check(prefix + ".old_position", r.old_position(), '[', -1e6, 1e6, ']');
  c.check(prefix + ".distance_per_m", r.distance_per_m(), '[', -1000, 0, ']');
  c.check(prefix + ".teammate_position", r.teammate_position(), '[', -1e6, 1e6, ']');
}

}  // namespace

Result<config::Experiment> parse_experiment(const std::string& text, const std::string& source) {
  google::protobuf::TextFormat::Parser parser;
  CollectErrors errors(text);
  parser.RecordErrorsTo(&errors);
  config::Experiment experiment;
  if (!parser.ParseFromString(text, &experiment)) {
    return Status::invalid_argument(source + ": cannot parse experiment:\n" + errors.errors());
  }
  return experiment;
}

Status check_runs_over_dds(const config::Experiment& experiment, const std::string& source) {
  if (const int cells = experiment.exploration().move_cells(); cells > 1) {
    return Status::failed_precondition(source + ": exploration.move_cells = " + std::to_string(cells) +
                                       ": macro moves run in one process only (mapless train, mapless eval); the DDS "
                                       "simulator steps every robot one cell per tick (use 1)");
  }
  return Status::ok();
}

Status check_trains_over_dds(const config::Experiment& experiment, const std::string& source) {
  if (auto s = check_runs_over_dds(experiment, source); !s.is_ok()) return s;
  if (experiment.ppo().teacher() != config::TEACHER_NONE) {
    return Status::failed_precondition(source + ": ppo.teacher = " + config::Teacher_Name(experiment.ppo().teacher()) +
                                       ": a teacher trains in one process only (mapless train); the DDS agents see no "
                                       "map to run it on (use TEACHER_NONE)");
  }
  if (experiment.exploration().seen().opening_action()) {
    return Status::failed_precondition(source +
                                       ": exploration.seen.opening_action: training over DDS does not take the opening "
                                       "action; `mapless train` does (its policy then runs in mapless-agent)");
  }
  return Status::ok();
}

Status validate_experiment(const config::Experiment& e, const std::string& source) {
  RangeChecker c;
  if (e.map_size() == 0 && e.generated_maps_size() == 0) {
    c.fail("map: at least one map file or folder (or a generated_maps family) is required");
  }
  for (int i = 0; i < e.generated_maps_size(); ++i) {
    const auto& g = e.generated_maps(i);
    const std::string at = "generated_maps[" + std::to_string(i) + "].";
    c.check(at + "count", g.count(), '[', 1, 4096, ']');
    c.check(at + "min_width", g.min_width(), '[', 20, 4096, ']');
    c.check(at + "max_width", g.max_width(), '[', g.min_width(), 4096, ']');
    c.check(at + "min_height", g.min_height(), '[', 15, 4096, ']');
    c.check(at + "max_height", g.max_height(), '[', g.min_height(), 4096, ']');
    for (int k = 0; k < g.kind_size(); ++k) {
      if (g.kind(k) == config::BUILDING_KIND_UNSPECIFIED) {
        c.fail(at + "kind[" + std::to_string(k) +
               "]: BUILDING_KIND_UNSPECIFIED is not a kind (BUILDING_ROOMS, "
               "BUILDING_CORRIDORS or BUILDING_HALL)");
      }
    }
  }
  const auto& w = e.world();
  c.check("world.num_robots", w.num_robots(), '[', 1, 16, ']');
  c.check("world.laser_range_m", w.laser_range_m(), '(', 0, 20, ']');
  c.check("world.exploration_radius_m", w.exploration_radius_m(), '[', 0, w.laser_range_m(), ']');
  c.check("world.range_noise_std_m", w.range_noise_std_m(), '[', 0, 1, ']');
  c.check("world.beam_dropout", w.beam_dropout(), '[', 0, 1, ']');
  c.check("world.pose_drift_std_m", w.pose_drift_std_m(), '[', 0, 1, ']');
  c.check("world.success_rate", w.success_rate(), '(', 0, 1, ']');
  c.check("world.max_episode_steps", w.max_episode_steps(), '[', 1, 1000000, ']');
  c.check("world.max_path_m", w.max_path_m(), '[', 0, 100000, ']');
  c.check("world.cache_mb", w.cache_mb(), '[', 16, 65536, ']');
  c.check("world.map_reading.remove_specks_below_m2", w.map_reading().remove_specks_below_m2(), '[', 0, 10, ']');
  c.check("world.map_reading.close_gaps_up_to_m", w.map_reading().close_gaps_up_to_m(), '[', 0, 2, ']');

  const auto& r = e.reward();
  switch (r.preset_case()) {
    case config::RewardConfig::kCollisionAvoidance:
      c.check("reward.collision_avoidance.collision", r.collision_avoidance().collision(), '[', -1e6, 0, ']');
      c.check("reward.collision_avoidance.survive", r.collision_avoidance().survive(), '[', 0, 1e6, ']');
      c.check("reward.collision_avoidance.new_position", r.collision_avoidance().new_position(), '[', -1e6, 1e6, ']');
      break;
    case config::RewardConfig::kExploration:
      check_exploration_reward(c, "reward.exploration", r.exploration());
      break;
    case config::RewardConfig::kCooperativeIndividual:
      check_exploration_reward(c, "reward.cooperative_individual", r.cooperative_individual());
      break;
    case config::RewardConfig::kCooperativeTeam:
      check_exploration_reward(c, "reward.cooperative_team", r.cooperative_team());
      break;
    case config::RewardConfig::PRESET_NOT_SET:
      break;  // the exploration preset with its defaults
  }

  const auto& x = e.exploration();
  const auto& z = x.zones();
  c.check("exploration.zones.d1_m", z.d1_m(), '(', 0, z.d2_m(), ')');
  c.check("exploration.zones.d2_m", z.d2_m(), '(', z.d1_m(), z.d3_m(), ')');
  c.check("exploration.zones.d3_m", z.d3_m(), '(', z.d2_m(), w.laser_range_m(), ']');
  c.check("exploration.zones.k_l", z.k_l(), '[', 1, 45, ']');
  c.check("exploration.trajectory_points", x.trajectory_points(), '[', 2, 1000, ']');
  c.check("exploration.others_points", x.others_points(), '[', 0, 1000, ']');
  if (x.range_sectors() != 0 &&
      (x.range_sectors() < 4 || x.range_sectors() > kNumBeams || kNumBeams % x.range_sectors() != 0)) {
    c.fail("exploration.range_sectors = " + std::to_string(x.range_sectors()) +
           ": must be 0 (none) or a divisor of 360 from 4 to 360 (4, 6, 8, 12, 24, 36, 72, ...)");
  }
  c.check("exploration.sector_range_m", x.sector_range_m(), '(', 0, w.laser_range_m(), ']');
  c.check("exploration.teammate_positions", x.teammate_positions(), '[', 0, 7, ']');
  c.check("exploration.move_cells", x.move_cells(), '[', 1, 8, ']');
  const auto& seen = x.seen();
  c.check("exploration.seen.viewpoints", seen.viewpoints(), '[', 0, 1024, ']');  // kMaxSeenMemoryViewpoints
  if (seen.sectors() < 4 || seen.sectors() > kNumBeams || kNumBeams % seen.sectors() != 0) {
    c.fail("exploration.seen.sectors = " + std::to_string(seen.sectors()) +
           ": must be a divisor of 360 from 4 to 360 (4, 6, 8, 12, 24, 36, 72, ...)");
  }
  c.check("exploration.seen.sector_quantile", seen.sector_quantile(), '[', 0, 1, ']');
  c.check("exploration.seen.min_gain_m2", seen.min_gain_m2(), '[', 0, 100, ']');
  c.check("exploration.seen.openings", seen.openings(), '[', 0, 256, ']');
  c.check("exploration.seen.opening_merge_m", seen.opening_merge_m(), '[', 0, 10, ']');
  c.check("exploration.seen.opening_radius_m", seen.opening_radius_m(), '(', 0, 10, ']');
  c.check("exploration.seen.min_unseen_share", seen.min_unseen_share(), '[', 0, 1, ']');
  c.check("exploration.seen.free_beyond_m", seen.free_beyond_m(), '[', 0, 10, ']');
  c.check("exploration.seen.broadcast_viewpoints", seen.broadcast_viewpoints(), '[', 0, seen.viewpoints(), ']');
  c.check("exploration.seen.state_openings", seen.state_openings(), '[', 0, seen.openings(), ']');
  c.check("exploration.seen.state_viewpoints", seen.state_viewpoints(), '[', 0, std::min(seen.viewpoints(), 256),
          ']');  // kMaxStateViewpoints
  if (seen.viewpoints() == 0 && (seen.state_openings() > 0 || seen.state_viewpoints() > 0)) {
    c.fail("exploration.seen.state_openings = " + std::to_string(seen.state_openings()) + " and state_viewpoints = " +
           std::to_string(seen.state_viewpoints()) + " read a memory: set exploration.seen.viewpoints > 0");
  }
  c.check("exploration.seen.opening_action_steps", seen.opening_action_steps(), '[', 1, 1000, ']');
  c.check("exploration.seen.opening_action_bias", seen.opening_action_bias(), '[', -20, 20, ']');
  if (seen.viewpoints() == 0 && seen.opening_action()) {
    c.fail(
        "exploration.seen.opening_action = true walks to the memory's openings: set exploration.seen.viewpoints > 0");
  }
  if (!seen.opening_choice().empty() && !seen.opening_action()) {
    c.fail("exploration.seen.opening_choice = \"" + seen.opening_choice() +
           "\" chooses for the opening action: set exploration.seen.opening_action = true");
  }
  if (x.trajectory_method() == config::TRAJECTORY_METHOD_UNSPECIFIED) {
    c.fail("exploration.trajectory_method = TRAJECTORY_METHOD_UNSPECIFIED: choose DROP_RANDOM, FIFO or MERGE_LAST");
  }
  const auto& p = e.ppo();
  c.check("ppo.clip_coef", p.clip_coef(), '(', 0, 1, ')');
  c.check("ppo.learning_rate", p.learning_rate(), '(', 0, 1, ']');
  c.check("ppo.value_coef", p.value_coef(), '[', 0, 100, ']');
  c.check("ppo.entropy_coef", p.entropy_coef(), '[', 0, 100, ']');
  c.check("ppo.num_minibatches", p.num_minibatches(), '[', 1, 1024, ']');
  c.check("ppo.rollout_steps", p.rollout_steps(), '[', 1, 100000, ']');
  c.check("ppo.num_envs", p.num_envs(), '[', 1, 1024, ']');
  c.check("ppo.update_epochs", p.update_epochs(), '[', 1, 100, ']');
  c.check("ppo.learner_threads", p.learner_threads(), '[', 0, 2, ']');
  c.check("ppo.gamma", p.gamma(), '[', 0, 1, ']');
  c.check("ppo.gae_lambda", p.gae_lambda(), '[', 0, 1, ']');
  c.check("ppo.adam_eps", p.adam_eps(), '(', 0, 1, ')');
  c.check("ppo.max_grad_norm", p.max_grad_norm(), '[', 0, 1000, ']');
  c.check("ppo.teacher_coef", p.teacher_coef(), '[', 0, 100, ']');
  if (p.teacher_coef() > 0 && p.teacher() == config::TEACHER_NONE) {
    c.fail("ppo.teacher_coef = " + std::to_string(p.teacher_coef()) + " needs a ppo.teacher (TEACHER_FRONTIER)");
  }
  if ((static_cast<long>(p.rollout_steps()) * p.num_envs()) % p.num_minibatches() != 0) {
    c.fail("ppo.num_minibatches = " + std::to_string(p.num_minibatches()) +
           " does not divide rollout_steps * num_envs = " +
           std::to_string(static_cast<long>(p.rollout_steps()) * p.num_envs()));
  }
  if (p.network().hidden_size() > 8) c.fail("ppo.network.hidden: at most 8 hidden layers");
  for (int i = 0; i < p.network().hidden_size(); ++i) {
    c.check("ppo.network.hidden[" + std::to_string(i) + "]", p.network().hidden(i), '[', 1, 4096, ']');
  }
  c.check("ppo.network.gru_hidden", p.network().gru_hidden(), '[', 0, 256, ']');
  c.check("ppo.network.point_features", p.network().point_features(), '[', 0, 64, ']');
  if (p.network().point_features() > 0 && p.network().gru_hidden() > 0) {
    c.fail(
        "ppo.network: point_features and gru_hidden cannot be used together (the recurrent update has no point "
        "encoder)");
  }
  c.check("team.min_robots", e.team().min_robots(), '[', 0, 16, ']');
  c.check("team.max_robots", e.team().max_robots(), '[', 0, 16, ']');
  {
    const auto [lo, hi] = team_sizes(e);
    if (lo > hi) {
      c.fail("team: min_robots " + std::to_string(lo) + " > max_robots " + std::to_string(hi) +
             " (0 stands for world.num_robots = " + std::to_string(w.num_robots()) + ")");
    }
    if ((lo != w.num_robots() || hi != w.num_robots()) && !e.team().share_policy()) {
      c.fail("team: sizes " + std::to_string(lo) + " to " + std::to_string(hi) +
             " need team.share_policy (one network for every team size)");
    }
  }
  if (e.team().share_policy() && e.robot_size() > 1) {
    c.fail("robot: " + std::to_string(e.robot_size()) +
           " entries with team.share_policy (every robot takes robot[0]'s entry: give at most one)");
  }
  if (e.robot_size() > w.num_robots()) {
    c.fail("robot: " + std::to_string(e.robot_size()) +
           " entries for world.num_robots = " + std::to_string(w.num_robots()));
  }
  const auto& cm = e.comm();
  if (cm.has_bernoulli()) c.check("comm.bernoulli.p", cm.bernoulli().p(), '[', 0, 1, ']');
  if (cm.has_gilbert_elliott()) {
    const auto& g = cm.gilbert_elliott();
    c.check("comm.gilbert_elliott.p_good_to_bad", g.p_good_to_bad(), '[', 0, 1, ']');
    c.check("comm.gilbert_elliott.p_bad_to_good", g.p_bad_to_good(), '[', 0, 1, ']');
    c.check("comm.gilbert_elliott.loss_good", g.loss_good(), '[', 0, 1, ']');
    c.check("comm.gilbert_elliott.loss_bad", g.loss_bad(), '[', 0, 1, ']');
  }
  c.check("comm.max_range_m", cm.max_range_m(), '[', 0, 1000, ']');
  c.check("comm.delay_ticks", cm.delay_ticks(), '[', 0, 1000, ']');
  c.check("comm.transport_loss", cm.transport_loss(), '[', 0, 1, ']');
  c.check("comm.exchange_timeout_ms", cm.exchange_timeout_ms(), '[', 0, 600000, ']');
  c.check("train.total_steps", static_cast<double>(e.train().total_steps()), '[', 1, 1e12, ']');
  c.check("train.checkpoint_every_updates", e.train().checkpoint_every_updates(), '[', 1, 1e9, ']');
  c.check("train.policy_lag", e.train().policy_lag(), '[', 0, 1, ']');
  c.check("train.threads", e.train().threads(), '[', 0, 64, ']');
  for (int i = 0; i < e.robot_size(); ++i) {
    if (!e.robot(i).has_ros2()) continue;
    const auto& ros = e.robot(i).ros2();
    const std::string at = "robot[" + std::to_string(i) + "].ros2.";
    c.check(at + "odom_x_m", ros.odom_x_m(), '[', -1e6, 1e6, ']');
    c.check(at + "odom_y_m", ros.odom_y_m(), '[', -1e6, 1e6, ']');
    c.check(at + "odom_yaw_rad", ros.odom_yaw_rad(), '[', -7, 7, ']');
    c.check(at + "goal_tolerance_m", ros.goal_tolerance_m(), '(', 0, 0.1, ']');
    c.check(at + "goal_timeout_ms", ros.goal_timeout_ms(), '[', 1, 600000, ']');
    c.check(at + "cmd_vel_speed_mps", ros.cmd_vel_speed_mps(), '(', 0, 2, ']');
    if (ros.goal_frame_id().empty()) c.fail(at + "goal_frame_id: empty");
  }
  return c.status(source);
}

bool is_generated_map_name(const std::string& name) { return name.rfind(kGeneratedMapPrefix, 0) == 0; }

std::string generated_map_name(const std::string& kind, int width, int height, std::uint64_t seed) {
  return std::string(kGeneratedMapPrefix) + kind + "_" + std::to_string(width) + "x" + std::to_string(height) + "_" +
         std::to_string(seed);
}

std::vector<std::string> generated_map_names(const config::GeneratedMaps& family) {
  static const char* const kNames[] = {"", "rooms", "corridors", "hall"};
  std::vector<int> kinds(family.kind().begin(), family.kind().end());
  if (kinds.empty()) kinds = {config::BUILDING_ROOMS, config::BUILDING_CORRIDORS, config::BUILDING_HALL};
  std::vector<std::string> names;
  names.reserve(static_cast<size_t>(family.count()));
  for (int i = 0; i < family.count(); ++i) {
    const std::uint64_t seed = family.first_seed() + static_cast<std::uint64_t>(i);
    // Kind and size follow from the building's own seed, so a family's building i is the same
    // whatever its count.
    Rng rng(hash_seed(seed, 0x6b696e64));
    const auto kind = kinds[rng.uniform_int(static_cast<std::uint32_t>(kinds.size()))];
    const int w =
        family.min_width() +
        static_cast<int>(rng.uniform_int(static_cast<std::uint32_t>(family.max_width() - family.min_width() + 1)));
    const int h =
        family.min_height() +
        static_cast<int>(rng.uniform_int(static_cast<std::uint32_t>(family.max_height() - family.min_height() + 1)));
    names.push_back(generated_map_name(kNames[kind], w, h, seed));
  }
  return names;
}

Result<std::vector<std::string>> resolve_map_paths(const std::vector<std::string>& entries, const std::string& base_dir,
                                                   const std::string& source) {
  std::vector<std::string> files;
  for (const auto& entry : entries) {
    if (is_generated_map_name(entry)) {
      files.push_back(entry);
      continue;
    }
    fs::path p(entry);
    if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& f : fs::directory_iterator(p, ec)) {
        const auto ext = f.path().extension().string();
        if (f.is_regular_file() && (ext == ".txt" || ext == ".yaml" || ext == ".yml"))
          found.push_back(f.path().string());
      }
      if (ec) return Status::io_error(source + ": map folder '" + p.string() + "': " + ec.message());
      if (found.empty()) {
        return Status::not_found(source + ": map folder '" + p.string() + "' holds no .txt or .yaml map");
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p.string());
    } else {
      return Status::not_found(source + ": map '" + entry + "' (looked for '" + p.string() + "') does not exist");
    }
  }
  return files;
}

Result<ExperimentFile> load_experiment(const std::string& path, MapFiles map_files) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::not_found(path + ": cannot open experiment file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::io_error(path + ": read error");

  auto parsed = parse_experiment(text.str(), path);
  if (!parsed.ok()) return parsed.status();
  ExperimentFile file;
  file.config = std::move(parsed).value();
  file.path = path;
  if (auto s = validate_experiment(file.config, path); !s.is_ok()) return s;
  if (map_files == MapFiles::kIgnore) return file;

  const std::vector<std::string> entries(file.config.map().begin(), file.config.map().end());
  auto maps = resolve_map_paths(entries, fs::path(path).parent_path().string(), path);
  if (!maps.ok()) return maps.status();
  file.map_files = std::move(maps).value();
  for (const auto& family : file.config.generated_maps()) {
    auto names = generated_map_names(family);
    file.map_files.insert(file.map_files.end(), names.begin(), names.end());
  }
  return file;
}

std::string resolve_experiment_path(const ExperimentFile& experiment, const std::string& path) {
  fs::path p(path);
  if (p.is_relative() && !experiment.path.empty()) p = fs::path(experiment.path).parent_path() / p;
  return p.lexically_normal().string();
}

std::pair<int, int> team_sizes(const config::Experiment& e) {
  const int n = e.world().num_robots();
  return {e.team().min_robots() > 0 ? e.team().min_robots() : n, e.team().max_robots() > 0 ? e.team().max_robots() : n};
}

config::RobotConfig robot_config(const config::Experiment& experiment, int robot) {
  if (experiment.team().share_policy()) robot = 0;
  return robot < experiment.robot_size() ? experiment.robot(robot) : config::RobotConfig{};
}

int others_points(const config::ExplorationConfig& exploration) {
  return exploration.others_points() > 0 ? exploration.others_points() : exploration.trajectory_points();
}

}  // namespace mapless
