#include "mapless/trainer/team_env.hpp"

#include <cmath>
#include <memory>

#include "mapless/common/config.hpp"
#include "mapless/common/rng.hpp"

namespace mapless {

TeamEnv::TeamEnv(std::vector<std::shared_ptr<const MapModel>> maps, const config::Experiment& experiment)
    : world_(std::move(maps), experiment.world(), experiment.reward()), line_of_sight_(experiment.comm().line_of_sight()) {
  modules_.reserve(static_cast<size_t>(world_.num_robots()));
  for (int r = 0; r < world_.num_robots(); ++r) {
    modules_.emplace_back(experiment.exploration(), world_.num_robots(), r, robot_config(experiment, r).listen(),
                          experiment.team().share_policy());
    comms_.emplace_back(experiment.comm(), experiment.seed(), world_.num_robots(), r);
  }
  states_.resize(modules_.size());
}

void TeamEnv::reset(std::uint64_t seed) {
  world_.reset(seed);
  begin(seed);
}

Status TeamEnv::reset(std::uint64_t seed, int map_index, std::span<const Cell> starts) {
  if (auto s = world_.reset(seed, map_index, starts); !s.is_ok()) return s;
  begin(seed);
  return Status::ok();
}

void TeamEnv::begin(std::uint64_t seed) {
  for (auto& c : comms_) c.reset(episode_);
  ++episode_;
  const StepResult& res = world_.last();
  for (int r = 0; r < num_robots(); ++r) {
    const auto& rs = res.robots[static_cast<size_t>(r)];
    modules_[static_cast<size_t>(r)].reset(rs.scan, rs.pose, hash_seed(seed, static_cast<std::uint64_t>(r)));
  }
  exchange_and_assemble();
}

Status TeamEnv::step(std::span<const Action> actions) {
  if (auto s = world_.step(actions); !s.is_ok()) return s;
  const StepResult& res = world_.last();
  for (int r = 0; r < num_robots(); ++r) {
    const auto& rs = res.robots[static_cast<size_t>(r)];
    modules_[static_cast<size_t>(r)].step(rs.scan, rs.pose);
  }
  exchange_and_assemble();
  return Status::ok();
}

void TeamEnv::exchange_and_assemble() {
  const int n = num_robots();
  if (n > 1) {
    const StepResult& res = world_.last();
    const auto tick = static_cast<std::uint64_t>(res.step);
    for (int to = 0; to < n; ++to) {
      auto& comm = comms_[static_cast<size_t>(to)];
      const Pose& here = res.robots[static_cast<size_t>(to)].pose;
      for (int from = 0; from < n; ++from) {
        if (from == to) continue;
        const Pose& there = res.robots[static_cast<size_t>(from)].pose;
        const bool sight = !line_of_sight_ || world_.line_of_sight(to, from);
        if (comm.decide(from, tick, std::hypot(there.x_m - here.x_m, there.y_m - here.y_m), sight)) {
          comm.accept(from, tick, modules_[static_cast<size_t>(from)].trajectory().values());
        }
      }
      comm.release(tick, modules_[static_cast<size_t>(to)]);
    }
  }
  for (int r = 0; r < n; ++r) states_[static_cast<size_t>(r)] = modules_[static_cast<size_t>(r)].state();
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
    if (auto s = env.step(actions); !s.is_ok()) return s;
    const StepResult& res = env.last();
    for (const auto& rs : res.robots) {
      summary.total_reward += rs.reward;
      summary.collided = summary.collided || rs.collided;
    }
    if (record) record_step(*record, res, actions);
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

TeamPolicy random_walk_policy(std::uint64_t seed, int num_robots) {
  auto rngs = std::make_shared<std::vector<Rng>>();
  for (int r = 0; r < num_robots; ++r) rngs->emplace_back(hash_seed(seed, 0x52574c4bULL, static_cast<std::uint64_t>(r)));
  return [rngs](const TeamEnv& env, std::span<Action> actions) {
    for (int r = 0; r < env.num_robots(); ++r) {
      actions[static_cast<size_t>(r)] = random_walk_action(env.module(r).zones(), (*rngs)[static_cast<size_t>(r)]);
    }
  };
}

}  // namespace mapless
