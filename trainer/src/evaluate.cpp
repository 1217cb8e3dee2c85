#include "mapless/trainer/evaluate.hpp"

#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace mapless {

MeanStd mean_std(const std::vector<double>& v) {
  MeanStd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.std += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(v.size()));
  return m;
}

Status write_record(const record::Episode& record, const std::string& path) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(record, &text);
  std::ofstream out(path);
  out << text;
  if (!out) return Status::io_error("cannot write " + path);
  return Status::ok();
}

Result<EvalSummary> evaluate(TeamEnv& env, const TeamPolicy& policy, int episodes, std::uint64_t seed,
                             const std::string& records_dir, const EvalObserver& observer) {
  if (!records_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(records_dir, ec);
    if (ec) return Status::io_error(records_dir + ": " + ec.message());
  }
  record::Episode record;
  EvalSummary out;
  out.episodes = episodes;
  out.robots = env.num_robots();
  out.message_bytes = env.num_robots() > 1 ? env.module(0).message_bytes() : 0;
  std::vector<double> rates, paths, steps, makespans;
  int successes = 0, collisions = 0, walls = 0, robots = 0;
  for (int e = 0; e < episodes; ++e) {
    StepObserver on_step;
    if (observer) on_step = [&observer, e](const TeamEnv& watched) { observer(watched, e, nullptr); };
    auto s = run_episode(env, hash_seed(seed, static_cast<std::uint64_t>(e)), policy,
                         records_dir.empty() ? nullptr : &record, on_step);
    if (!s.ok()) return s.status().with_context("episode " + std::to_string(e + 1));
    if (observer) observer(env, e, &s.value());
    if (!records_dir.empty()) {
      const auto path = (std::filesystem::path(records_dir) / ("episode_" + std::to_string(e) + ".pbtxt")).string();
      if (auto w = write_record(record, path); !w.is_ok()) return w;
    }
    rates.push_back(s->exploration_rate);
    double path = 0.0;
    for (double p : s->path_length_m) path += p / static_cast<double>(s->path_length_m.size());
    paths.push_back(path);
    steps.push_back(s->steps);
    if (s->success) makespans.push_back(s->steps);
    successes += s->success;
    collisions += s->collided;
    walls += s->hit_wall;
    robots += s->hit_robot;
    out.per_episode.push_back(std::move(s).value());
  }
  out.exploration_rate = mean_std(rates);
  out.path_length_m = mean_std(paths);
  out.steps = mean_std(steps);
  out.makespan_steps = mean_std(makespans);
  out.success_rate = episodes > 0 ? static_cast<double>(successes) / episodes : 0.0;
  out.collision_rate = episodes > 0 ? static_cast<double>(collisions) / episodes : 0.0;
  out.wall_collision_rate = episodes > 0 ? static_cast<double>(walls) / episodes : 0.0;
  out.robot_collision_rate = episodes > 0 ? static_cast<double>(robots) / episodes : 0.0;
  return out;
}

TeamPolicy network_policy(std::vector<Mlp<float>> actors, bool greedy, std::uint64_t seed) {
  std::vector<Actor> team;
  team.reserve(actors.size());
  for (auto& a : actors) team.push_back(Actor{std::move(a), {}, {}});
  return network_policy(std::move(team), greedy, seed);
}

TeamPolicy network_policy(std::vector<Actor> actors, bool greedy, std::uint64_t seed,
                          const OpeningScorer* opening_choice, int opening_steps,
                          std::shared_ptr<OpeningActionTally> tally) {
  struct State {
    std::vector<Actor> actors;
    std::vector<Actor::Workspace> ws;
    std::vector<std::vector<float>> core;  // per robot: a recurrent actor's state
    std::vector<Rng> rngs;
    std::vector<float> logits;
    std::uint32_t episode = 0;  // env.episodes_started() when the cores were last zeroed
    bool opening = false;       // an actor has the opening action
    OpeningActions openings;
  };
  auto st = std::make_shared<State>();
  st->actors = std::move(actors);
  st->ws.resize(st->actors.size());
  int outputs = kNumActions;
  for (size_t r = 0; r < st->actors.size(); ++r) {
    st->rngs.emplace_back(hash_seed(seed, 0x706f6c69ULL, r));
    st->core.emplace_back(static_cast<size_t>(st->actors[r].core_size()), 0.0f);
    outputs = std::max(outputs, st->actors[r].head.sizes().back());
  }
  st->logits.resize(static_cast<size_t>(outputs));
  st->opening = outputs > kNumActions;
  if (st->opening)
    st->openings = OpeningActions(static_cast<int>(st->actors.size()), seed, opening_choice, opening_steps);
  return [st, greedy, seed, tally](const TeamEnv& env, std::span<Action> actions) {
    if (env.episodes_started() != st->episode) {
      // A new episode: every recurrent actor starts from a zero state, as in training.
      st->episode = env.episodes_started();
      for (auto& h : st->core) std::fill(h.begin(), h.end(), 0.0f);
      // Each episode's explorers start as the hand-made explorer's do (openings_policy).
      if (st->opening) st->openings.reset(seed);
    }
    for (int r = 0; r < env.num_robots(); ++r) {
      const auto ur = static_cast<size_t>(r);
      const int n = st->actors[ur].head.sizes().back();
      const std::span<float> logits(st->logits.data(), static_cast<size_t>(n));
      st->actors[ur].decide(env.state(r), st->core[ur], logits, st->ws[ur]);
      const std::uint8_t moves = env.module(r).action_mask();
      mask_logits<float>(logits, n > kNumActions ? st->openings.mask(r, moves) : moves);
      const int a = greedy ? argmax<float>(logits) : sample_categorical<float>(logits, st->rngs[ur]);
      if (tally) {
        ++tally->robot_steps;
        tally->opening_steps += a == kOpeningAction ? 1 : 0;
      }
      actions[ur] =
          st->opening ? st->openings.move(r, a, env.module(r), env.last().robots[ur].scan) : static_cast<Action>(a);
    }
  };
}

nlohmann::json to_json(const EvalSummary& s) {
  return {
      {"exploration_rate", {{"mean", s.exploration_rate.mean}, {"std", s.exploration_rate.std}}},
      {"path_length_m", {{"mean", s.path_length_m.mean}, {"std", s.path_length_m.std}}},
      {"success_rate", s.success_rate},
      {"collision_rate", s.collision_rate},
      {"wall_collision_rate", s.wall_collision_rate},
      {"robot_collision_rate", s.robot_collision_rate},
      {"steps", {{"mean", s.steps.mean}, {"std", s.steps.std}}},
      {"makespan_steps", {{"mean", s.makespan_steps.mean}, {"std", s.makespan_steps.std}}},
      {"episodes", s.episodes},
      {"robots", s.robots},
      {"message_bytes_per_robot_per_tick", s.message_bytes},
  };
}

}  // namespace mapless
