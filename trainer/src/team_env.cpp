#include "mapless/trainer/team_env.hpp"

#include <cmath>
#include <memory>

#include "mapless/common/config.hpp"
#include "mapless/common/rng.hpp"

namespace mapless {

TeamEnv::TeamEnv(std::vector<std::shared_ptr<const MapModel>> maps, const config::Experiment& experiment, TeamSizes sizes)
    : line_of_sight_(experiment.comm().line_of_sight()), move_cells_(experiment.exploration().move_cells()) {
  if (move_cells_ < 1 || move_cells_ > 8) {
    throw BuildError("exploration.move_cells = " + std::to_string(move_cells_) + ": expected 1 to 8 cells per decision");
  }
  const int fixed = experiment.world().num_robots();
  const int lo = sizes.min > 0 ? sizes.min : fixed, hi = sizes.max > 0 ? sizes.max : fixed;
  if (lo < 1 || hi > 16 || lo > hi) {
    throw BuildError("team sizes " + std::to_string(lo) + " to " + std::to_string(hi) + ": expected 1 <= min <= max <= 16");
  }
  min_robots_ = lo;
  for (int n = lo; n <= hi; ++n) {
    auto world = experiment.world();
    world.set_num_robots(n);
    std::unique_ptr<Team> team(new Team{World(maps, world, experiment.reward()), {}, {}, {}, {}, {}});
    team->modules.reserve(static_cast<size_t>(n));
    for (int r = 0; r < n; ++r) {
      team->modules.emplace_back(experiment.exploration(), n, r, robot_config(experiment, r).listen(),
                                 experiment.team().share_policy());
      if (experiment.exploration().seen().viewpoints() > 0) {
        team->modules.back().enable_seen_memory(experiment.exploration().seen(), experiment.world().exploration_radius_m());
      }
      team->comms.emplace_back(experiment.comm(), experiment.seed(), n, r);
    }
    team->states.resize(static_cast<size_t>(n));
    teams_.push_back(std::move(team));
  }
  team_ = teams_.back().get();
}

void TeamEnv::reset(std::uint64_t seed) {
  if (teams_.size() > 1) team_ = teams_[hash_seed(seed, 0x7465616dULL) % teams_.size()].get();
  team_->world.reset(seed);
  begin(seed);
}

Status TeamEnv::reset(std::uint64_t seed, int map_index, std::span<const Cell> starts) {
  const int n = static_cast<int>(starts.size());
  if (n < min_robots_ || n > max_robots()) {
    return Status::invalid_argument(std::to_string(n) + " start cells for teams of " + std::to_string(min_robots_) + " to " +
                                    std::to_string(max_robots()) + " robots");
  }
  team_ = teams_[static_cast<size_t>(n - min_robots_)].get();
  if (auto s = team_->world.reset(seed, map_index, starts); !s.is_ok()) return s;
  begin(seed);
  return Status::ok();
}

void TeamEnv::begin(std::uint64_t seed) {
  for (auto& c : team_->comms) c.reset(episode_);
  ++episode_;
  const StepResult& res = team_->world.last();
  for (int r = 0; r < num_robots(); ++r) {
    const auto& rs = res.robots[static_cast<size_t>(r)];
    team_->modules[static_cast<size_t>(r)].reset(rs.scan, rs.pose, hash_seed(seed, static_cast<std::uint64_t>(r)));
  }
  exchange_and_assemble();
  if (move_cells_ > 1) macro_ = res;
}

Status TeamEnv::step(std::span<const Action> actions, const std::function<void(const StepResult&)>& each_step) {
  if (auto s = advance(actions); !s.is_ok()) return s;
  if (each_step) each_step(team_->world.last());
  if (move_cells_ == 1) return Status::ok();
  macro_ = team_->world.last();
  for (int i = 1; i < move_cells_ && !macro_.done && repeatable(actions); ++i) {
    if (auto s = advance(actions); !s.is_ok()) return s;
    if (each_step) each_step(team_->world.last());
    // Sums of the macro move's steps; everything else (scans, poses, cells, path, step, rate and
    // how the episode stands) is the latest step's.
    macro_sums_ = macro_.robots;  // copies into kept storage: no allocation once warm
    const int team_new_cells = macro_.team_new_cells;
    macro_ = team_->world.last();
    macro_.team_new_cells += team_new_cells;
    for (size_t r = 0; r < macro_sums_.size(); ++r) {
      auto& now = macro_.robots[r];
      const auto& was = macro_sums_[r];
      now.reward += was.reward;
      now.new_cells += was.new_cells;
      now.collided = now.collided || was.collided;
      now.hit_robot = now.hit_robot || was.hit_robot;
      now.new_position = now.new_position || was.new_position;
    }
  }
  return Status::ok();
}

Status TeamEnv::advance(std::span<const Action> actions) {
  if (auto s = team_->world.step(actions); !s.is_ok()) return s;
  const StepResult& res = team_->world.last();
  for (int r = 0; r < num_robots(); ++r) {
    const auto& rs = res.robots[static_cast<size_t>(r)];
    team_->modules[static_cast<size_t>(r)].step(rs.scan, rs.pose);
  }
  exchange_and_assemble();
  return Status::ok();
}

bool TeamEnv::repeatable(std::span<const Action> actions) const {
  for (int r = 0; r < num_robots(); ++r) {
    const auto a = actions[static_cast<size_t>(r)];
    if (a == Action::kStay) continue;
    const auto& m = team_->modules[static_cast<size_t>(r)];
    const auto i = static_cast<unsigned>(a);
    // A repeat is not the policy's choice: it never goes where a decision could not have gone
    // (the masks), nor on into a wall or robot that the decision did not see ahead.
    if (m.zones()[static_cast<size_t>(kActionZone[i])] == ZoneStatus::kCollision) return false;
    if (!((m.action_mask() >> i) & 1u)) return false;
  }
  return true;
}

void TeamEnv::exchange_and_assemble() {
  const int n = num_robots();
  auto& modules = team_->modules;
  team_->delivered.assign(static_cast<size_t>(n * n), 0);
  if (n > 1) {
    const StepResult& res = team_->world.last();
    const auto tick = static_cast<std::uint64_t>(res.step);
    // Each robot's message once per tick: its trajectory, and its memory of what was seen if any.
    auto& sent = team_->sent;
    sent.resize(static_cast<size_t>(n));
    for (int r = 0; r < n; ++r) sent[static_cast<size_t>(r)] = modules[static_cast<size_t>(r)].message();
    for (int to = 0; to < n; ++to) {
      auto& comm = team_->comms[static_cast<size_t>(to)];
      const Pose& here = res.robots[static_cast<size_t>(to)].pose;
      for (int from = 0; from < n; ++from) {
        if (from == to) continue;
        const Pose& there = res.robots[static_cast<size_t>(from)].pose;
        const bool sight = !line_of_sight_ || team_->world.line_of_sight(to, from);
        if (comm.decide(from, tick, std::hypot(there.x_m - here.x_m, there.y_m - here.y_m), sight)) {
          team_->delivered[static_cast<size_t>(to * n + from)] = 1;
          comm.accept(from, tick, sent[static_cast<size_t>(from)]);
        }
      }
      comm.release(tick, modules[static_cast<size_t>(to)]);
    }
  }
  for (int r = 0; r < n; ++r) team_->states[static_cast<size_t>(r)] = modules[static_cast<size_t>(r)].state();
}

void record_start(record::Episode& record, const World& world, std::uint64_t seed) {
  record.Clear();
  record.set_map(world.map().grid().source);
  record.set_seed(seed);
  for (int r = 0; r < world.num_robots(); ++r) {
    record.add_start_cell_xy(world.start_cell(r).x);
    record.add_start_cell_xy(world.start_cell(r).y);
  }
}

void record_step(record::Episode& record, const StepResult& res, std::span<const Action> actions) {
  auto* step = record.add_step();
  for (size_t r = 0; r < res.robots.size(); ++r) {
    const auto& rs = res.robots[r];
    auto* rr = step->add_robot();
    rr->set_action(static_cast<int>(actions[r]));
    rr->set_cell_x(rs.cell.x);
    rr->set_cell_y(rs.cell.y);
    rr->set_reward(rs.reward);
    rr->set_new_cells(rs.new_cells);
    rr->set_collided(rs.collided);
  }
  step->set_team_exploration_rate(res.team_exploration_rate);
  step->set_done(res.done);
}

void record_finish(record::Episode& record, const StepResult& res) {
  record.set_final_exploration_rate(res.team_exploration_rate);
  for (const auto& rs : res.robots) record.add_path_length_m(rs.path_length_m);
}

Result<EpisodeSummary> run_episode(TeamEnv& env, std::uint64_t seed, const TeamPolicy& policy, record::Episode* record,
                                   const StepObserver& observer) {
  env.reset(seed);
  if (observer) observer(env);
  const int n = env.num_robots();
  std::vector<Action> actions(static_cast<size_t>(n));
  EpisodeSummary summary;
  if (record) record_start(*record, env.world(), seed);
  while (!env.last().done) {
    policy(env, actions);
    // A record keeps every world step, so that it replays (a macro move is several).
    const auto each_step = [&](const StepResult& step) { record_step(*record, step, actions); };
    if (auto s = record ? env.step(actions, each_step) : env.step(actions); !s.is_ok()) return s;
    const StepResult& res = env.last();
    for (const auto& rs : res.robots) {
      summary.total_reward += rs.reward;
      summary.collided = summary.collided || rs.collided;
      summary.hit_wall = summary.hit_wall || (rs.collided && !rs.hit_robot);
      summary.hit_robot = summary.hit_robot || rs.hit_robot;
    }
    if (observer) observer(env);
  }
  const StepResult& res = env.last();
  summary.exploration_rate = res.team_exploration_rate;
  summary.steps = res.step;
  summary.success = res.success;
  for (const auto& rs : res.robots) summary.path_length_m.push_back(rs.path_length_m);
  if (record) record_finish(*record, res);
  return summary;
}

TeamPolicy random_walk_policy(std::uint64_t seed, int num_robots, bool avoid_teammates) {
  auto rngs = std::make_shared<std::vector<Rng>>();
  for (int r = 0; r < num_robots; ++r) rngs->emplace_back(hash_seed(seed, 0x52574c4bULL, static_cast<std::uint64_t>(r)));
  return [rngs, avoid_teammates](const TeamEnv& env, std::span<Action> actions) {
    for (int r = 0; r < env.num_robots(); ++r) {
      const ExplorationModule& m = env.module(r);
      actions[static_cast<size_t>(r)] =
          random_walk_action(m.zones(), (*rngs)[static_cast<size_t>(r)], avoid_teammates ? m.teammate_clear_moves() : 0xF);
    }
  };
}

}  // namespace mapless
