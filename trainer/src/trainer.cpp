#include "mapless/trainer/trainer.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/frontier.hpp"
#include "mapless/trainer/optimal.hpp"
#include "mapless/trainer/tensorboard.hpp"

namespace mapless {
namespace {

namespace fs = std::filesystem;

// Robot r's centralised-critic input: its state, then the team's (team_state_features).
void central_input(const TeamEnv& env, int r, std::span<float> out) {
  const auto s = env.state(r);
  std::copy(s.begin(), s.end(), out.begin());
  team_state_features(env.world(), r, out.subspan(s.size()));
}

}  // namespace

// An episode that ended during a rollout, logged once the rollout is in (in step, then environment
// order: what a single thread would have logged as it went).
struct Trainer::FinishedEpisode {
  int t = 0;  // step of the rollout
  int env = 0;
  EpisodeLog log;
};

// What one thread needs to collect its environments' part of a rollout, sized once: the step loop
// allocates nothing after the first rollout.
struct Trainer::Chunk {
  int begin = 0, end = 0;                          // its environments
  std::vector<Eigen::MatrixXf> obs, logits, logp;  // per robot: state x columns, actions x columns
  // Per robot: the chunk's environments (offsets from `begin`) of its columns in obs, logits and
  // logp. A feedforward actor runs only the environments whose team has the robot; a recurrent
  // one every environment, its core stepping on in the others as before.
  std::vector<std::vector<int>> columns;
  std::vector<Eigen::MatrixXf> critic_obs;                   // per robot, with a centralised critic
  std::vector<float> critic_in;                              // one centralised-critic input
  std::vector<Mlp<float>::Cache> actor_cache, critic_cache;  // per robot
  std::vector<PointEncoder<float>::Cache> points_cache;      // per robot, with a point encoder
  Mlp<float>::Workspace ws;
  Eigen::MatrixXf head_in;  // a recurrent actor's inputs: state, then the core's state
  Gru<float>::Workspace core_ws;
  std::vector<float> value_out = std::vector<float>(1);
  std::vector<std::vector<Action>> actions;  // per environment of the chunk
  std::vector<std::vector<Action>> teacher;  // the teacher's moves, per environment of the chunk
  std::vector<FinishedEpisode> finished;
  std::int64_t robot_steps = 0, opening_steps = 0;  // this rollout's; with the opening action
  Status status = Status::ok();
};

Trainer::~Trainer() = default;

Trainer::Trainer(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps,
                 TrainOptions options)
    : experiment_(experiment), options_(std::move(options)) {
  const int threads = resolve_train_threads(options_.threads.value_or(experiment_.config.train().threads()));
  if (threads < 1 || threads > 64) throw BuildError("--threads " + std::to_string(threads) + ": expected [0, 64]");
  const auto& cfg = experiment_.config;
  seed_ = options_.seed.value_or(cfg.seed());
  total_steps_ = options_.total_steps.value_or(cfg.train().total_steps());
  if (total_steps_ < 1) throw BuildError("--steps must be >= 1");
  const int num_envs = cfg.ppo().num_envs();
  envs_.reserve(static_cast<size_t>(num_envs));
  // Team sizes drawn per episode (team.min_robots/max_robots); robot slots up to the largest.
  const auto [min_robots, max_robots] = team_sizes(cfg);
  const TeamSizes sizes{min_robots, max_robots};
  for (int e = 0; e < num_envs; ++e) envs_.emplace_back(maps, cfg, sizes);
  const int robots = envs_[0].max_robots();
  rngs_.resize(static_cast<size_t>(robots));
  for (int r = 0; r < robots; ++r)
    rngs_[static_cast<size_t>(r)].reseed(hash_seed(seed_, 0x7472616eULL + static_cast<std::uint64_t>(r)));
  shared_ = cfg.team().share_policy();
  central_ = cfg.team().centralized_critic();
  auto critic_size = [&](int r) { return central_ ? envs_[0].state_size(r) + kTeamStateFeatures : 0; };
  for (const auto& [robot, path] : options_.init) {
    if (robot < 0 || robot >= robots) {
      throw BuildError("--init " + std::to_string(robot) + "=" + path + ": robot index outside [0, " +
                       std::to_string(robots) + ")");
    }
    if (shared_ && robot != 0) {
      throw BuildError("--init " + std::to_string(robot) + "=" + path +
                       ": with team.share_policy the team has one network, robot 0's");
    }
  }
  for (int r = 0; r < robots; ++r) {
    learns_.push_back(robot_config(cfg, r).learn());
    if (shared_ && r > 0) continue;
    const auto it = options_.init.find(r);
    learners_.push_back(build_learner(experiment_, r, envs_[0].state_size(r), seed_,
                                      it == options_.init.end() ? "" : it->second, critic_size(r)));
  }
  actions_ = policy_actions(cfg);
  if (actions_ > kNumActions) {
    opening_choice_ = value_or_throw(load_opening_choice(experiment_));
    const OpeningScorer* choice = opening_choice_ ? &*opening_choice_ : nullptr;
    const int steps = cfg.exploration().seen().opening_action_steps();
    for (int e = 0; e < num_envs; ++e) opening_actions_.emplace_back(robots, seed_, choice, steps);
  }
  rollouts_.resize(static_cast<size_t>(robots));
  const int batch = cfg.ppo().rollout_steps() * num_envs;
  for (int r = 0; r < robots; ++r)
    rollouts_[static_cast<size_t>(r)].resize(envs_[0].state_size(r), batch, critic_size(r));
  if (cfg.ppo().teacher() != config::TEACHER_NONE) {
    if (cfg.exploration().move_cells() > 1) {
      throw BuildError("ppo.teacher with exploration.move_cells = " + std::to_string(cfg.exploration().move_cells()) +
                       ": the teacher decides one cell at a time (use move_cells 1)");
    }
    if (cfg.ppo().teacher() == config::TEACHER_FRONTIER) teachers_.resize(static_cast<size_t>(num_envs));
    if (cfg.ppo().teacher() == config::TEACHER_OPTIMAL) {
      if (robots > 1) {
        throw BuildError(
            "ppo.teacher = TEACHER_OPTIMAL: the exact search is for one robot (the experiment has teams of up to " +
            std::to_string(robots) + ")");
      }
      optimal_.resize(static_cast<size_t>(num_envs));
      for (auto& per_map : optimal_) {
        for (const auto& m : maps) {
          // The rate the episode must reach: the search's tours end where a successful episode does.
          per_map.push_back(value_or_throw(OptimalSearch::make(*m, cfg.world().success_rate())));
        }
      }
    }
    for (auto& ro : rollouts_) ro.teacher.assign(static_cast<size_t>(batch), -1);
  }
  if (shared_ && learns_[0]) shared_rollout_.resize(envs_[0].state_size(0), batch * robots, critic_size(0));
  // A recurrent actor carries a state per robot and environment; its rollouts are sequences.
  const int core_size = learners_[0]->core().hidden();
  if (core_size > 0) {
    core_state_.assign(static_cast<size_t>(robots), Eigen::MatrixXf::Zero(core_size, num_envs));
    for (auto& ro : rollouts_) {
      ro.sequences = num_envs;
      ro.core_h0 = Eigen::MatrixXf::Zero(core_size, num_envs);
    }
    shared_rollout_.sequences = robots * num_envs;
    shared_rollout_.core_h0 = Eigen::MatrixXf::Zero(core_size, robots * num_envs);
  }
  episode_start_.assign(static_cast<size_t>(num_envs), 1);
  active_.assign(static_cast<size_t>(robots), std::vector<std::uint8_t>(static_cast<size_t>(batch), 1));
  episode_counter_.assign(static_cast<size_t>(num_envs), 0);
  env_rngs_.resize(static_cast<size_t>(num_envs));
  for (int e = 0; e < num_envs; ++e)
    env_rngs_[static_cast<size_t>(e)].reseed(hash_seed(seed_, 0x73616d70ULL, static_cast<std::uint64_t>(e)));
  ep_return_.assign(static_cast<size_t>(num_envs), std::vector<double>(static_cast<size_t>(robots), 0.0));
  rewards_.assign(static_cast<size_t>(robots), std::vector<float>(static_cast<size_t>(batch)));
  dones_.assign(static_cast<size_t>(robots), std::vector<std::uint8_t>(static_cast<size_t>(batch)));
  // Contiguous chunks of environments, as even as they divide: four per thread, each thread taking
  // the next chunk left when it is done with one, so that a thread whose chunk has the larger
  // teams does not leave the other waiting (a rollout does not depend on the chunks: each
  // environment samples from its own stream and each column of a forward pass is its own).
  const int chunks = threads == 1 ? 1 : std::min(4 * threads, num_envs);
  for (int c = 0; c < chunks; ++c) {
    auto chunk = std::make_unique<Chunk>();
    chunk->begin = num_envs * c / chunks;
    chunk->end = num_envs * (c + 1) / chunks;
    chunk->obs.resize(static_cast<size_t>(robots));
    chunk->columns.resize(static_cast<size_t>(robots));
    chunk->critic_obs.resize(static_cast<size_t>(robots));
    chunk->logits.resize(static_cast<size_t>(robots));
    chunk->logp.resize(static_cast<size_t>(robots));
    chunk->actor_cache.resize(static_cast<size_t>(robots));
    chunk->points_cache.resize(static_cast<size_t>(robots));
    chunk->critic_cache.resize(static_cast<size_t>(robots));
    chunk->actions.assign(static_cast<size_t>(chunk->end - chunk->begin),
                          std::vector<Action>(static_cast<size_t>(robots)));
    if (teaching()) chunk->teacher = chunk->actions;
    chunks_.push_back(std::move(chunk));
  }
  // The same threads run the updates, a shard of each minibatch on each.
  pool_ = std::make_unique<WorkerPool>(threads);
  if (!options_.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options_.out_dir, ec);
    if (ec) throw BuildError("--out " + options_.out_dir + ": " + ec.message());
  }
}

std::unique_ptr<PpoLearner> build_learner(const ExperimentFile& experiment, int robot, int state_size,
                                          std::uint64_t seed, const std::string& init_override, int critic_inputs) {
  const auto rc = robot_config(experiment.config, robot);
  auto learner = std::make_unique<PpoLearner>(
      state_size, experiment.config.ppo(), hash_seed(seed, 0x696e6974ULL, static_cast<std::uint64_t>(robot)),
      critic_inputs, robot_point_sets(experiment.config, robot, experiment.config.world().num_robots()),
      policy_actions(experiment.config));
  // A learning robot starts from the override or robot[r].init; a fixed one runs the override or robot[r].policy.
  std::string init = init_override;
  if (init.empty() && rc.learn() && !rc.init().empty()) init = resolve_experiment_path(experiment, rc.init());
  if (init.empty() && !rc.learn() && !rc.policy().empty()) init = resolve_experiment_path(experiment, rc.policy());
  if (!rc.learn() && init.empty()) {
    throw BuildError("robot " + std::to_string(robot) + " does not learn but has no policy (robot[" +
                     std::to_string(robot) + "].policy or --init " + std::to_string(robot) + "=CHECKPOINT)");
  }
  if (!init.empty()) {
    auto ckpt = load_checkpoint(init);
    if (!ckpt.ok()) throw BuildError("robot " + std::to_string(robot) + ": " + ckpt.status().message());
    // Fine-tuning keeps the networks; a fresh optimiser starts with the new run. A feedforward
    // actor widens into a recurrent one's head (the core's state comes last, with zero weights),
    // which then starts as that actor did; so does an actor without a point encoder into one with
    // (the features come last, with zero weights).
    if (ckpt->has_actor_core() && !learner->recurrent()) {
      throw BuildError("robot " + std::to_string(robot) + ": " + init +
                       ": a recurrent policy, the experiment's actor is feedforward "
                       "(ppo.network.gru_hidden)");
    }
    if (ckpt->has_actor_points() && learner->points().empty()) {
      throw BuildError("robot " + std::to_string(robot) + ": " + init +
                       ": a policy with a point encoder, the experiment's actor "
                       "has none (ppo.network.point_features)");
    }
    if (ckpt->has_actor_points() && ckpt->actor().sizes(0) != learner->actor().inputs()) {
      throw BuildError("robot " + std::to_string(robot) + ": " + init +
                       ": a policy with a point encoder whose actor takes " + std::to_string(ckpt->actor().sizes(0)) +
                       " inputs, the experiment's " + std::to_string(learner->actor().inputs()) +
                       " (only an actor without one widens)");
    }
    const int outputs = ckpt->actor().sizes(ckpt->actor().sizes_size() - 1);
    if (outputs > learner->actor().sizes().back()) {
      throw BuildError("robot " + std::to_string(robot) + ": " + init + ": a policy of " + std::to_string(outputs) +
                       " outputs (the opening action), the experiment's actor has " +
                       std::to_string(learner->actor().sizes().back()) + " (exploration.seen.opening_action)");
    }
    throw_if_error(restore_network_widening(ckpt->actor(), init + ": actor", learner->actor()));
    if (outputs < learner->actor().sizes().back()) {
      // Widened to the opening action: its bias as the experiment starts it.
      auto& head = learner->actor();
      head.bias(head.num_layers() - 1)(kOpeningAction) =
          static_cast<float>(experiment.config.exploration().seen().opening_action_bias());
    }
    if (ckpt->has_actor_core())
      throw_if_error(restore_core(ckpt->actor_core(), init + ": recurrent core", learner->core()));
    if (ckpt->has_actor_points())
      throw_if_error(restore_points(ckpt->actor_points(), init + ": point encoder", learner->points()));
    if (ckpt->has_critic()) {
      throw_if_error(restore_network_widening(ckpt->critic(), init + ": critic", learner->critic()));
    } else if (rc.learn()) {
      throw BuildError(
          "robot " + std::to_string(robot) + ": " + init +
          ": an inference-only policy (the actor alone): a learning robot needs a checkpoint with its critic");
    }
  }
  return learner;
}

double Trainer::recent_exploration_rate(int n) const {
  const int k = std::min<int>(n, static_cast<int>(episodes_.size()));
  if (k == 0) return 0.0;
  double s = 0;
  for (int i = 0; i < k; ++i) s += episodes_[episodes_.size() - 1 - static_cast<size_t>(i)].exploration_rate;
  return s / k;
}

double Trainer::recent_success_rate(int n) const {
  const int k = std::min<int>(n, static_cast<int>(episodes_.size()));
  if (k == 0) return 0.0;
  double s = 0;
  for (int i = 0; i < k; ++i) s += episodes_[episodes_.size() - 1 - static_cast<size_t>(i)].success ? 1.0 : 0.0;
  return s / k;
}

Status Trainer::write_checkpoints() const {
  if (options_.out_dir.empty()) return Status::ok();
  for (int r = 0; r < static_cast<int>(learners_.size()); ++r) {
    if (!learns_[static_cast<size_t>(r)]) continue;
    const auto ckpt = make_checkpoint(*learners_[static_cast<size_t>(r)], r, experiment_.config, env_steps_, updates_);
    const auto path = (fs::path(options_.out_dir) / ("robot" + std::to_string(r) + ".ckpt")).string();
    if (auto s = save_checkpoint(ckpt, path); !s.is_ok()) return s;
  }
  return Status::ok();
}

Status Trainer::run(const std::atomic<bool>* stop) {
  const auto& ppo = experiment_.config.ppo();
  const int num_envs = static_cast<int>(envs_.size());
  const int robots = num_robots();
  const int steps = ppo.rollout_steps();
  const std::int64_t batch = static_cast<std::int64_t>(steps) * num_envs;
  const std::int64_t total_updates = std::max<std::int64_t>(1, total_steps_ / batch);
  const double gamma = ppo.gamma();

  std::ofstream episodes_csv, updates_csv;
  if (!options_.out_dir.empty()) {
    episodes_csv.open(fs::path(options_.out_dir) / "episodes.csv");
    updates_csv.open(fs::path(options_.out_dir) / "updates.csv");
    if (!episodes_csv || !updates_csv) return Status::io_error(options_.out_dir + ": cannot write metrics CSV files");
    episodes_csv << "env_steps,episode_length,exploration_rate,success,collided";
    for (int r = 0; r < robots; ++r) episodes_csv << ",return_" << r << ",path_length_m_" << r;
    episodes_csv << "\n";
    updates_csv
        << "update,env_steps,robot,learning_rate,policy_loss,value_loss,entropy,approx_kl,clip_fraction,grad_norm,sps"
        << (teaching() ? ",teacher_loss,teacher_agreement\n" : "\n");
  }
  std::unique_ptr<TensorBoardWriter> tb;
  if (!options_.out_dir.empty()) {
    try {
      tb = std::make_unique<TensorBoardWriter>(options_.out_dir);
    } catch (const BuildError& e) {
      return Status::io_error(e.what());
    }
  }
  Status tb_status = Status::ok();
  auto scalar = [&](const std::string& tag, double v, std::int64_t step) {
    if (tb && tb_status.is_ok()) tb_status = tb->add_scalar(tag, v, step);
  };
  std::vector<FinishedEpisode> finished;

  std::vector<Eigen::MatrixXf> obs(static_cast<size_t>(robots));
  Mlp<float>::Cache critic_cache;

  for (int e = 0; e < num_envs; ++e) {
    envs_[static_cast<size_t>(e)].reset(hash_seed(seed_, static_cast<std::uint64_t>(e), 0));
    if (!opening_actions_.empty())
      opening_actions_[static_cast<size_t>(e)].reset(hash_seed(seed_, static_cast<std::uint64_t>(e), 0));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  auto last_print = t0;
  double agreement = 0.0;  // the teacher's share of the last update (robot 0's network), for the progress line

  for (std::int64_t update = 0; update < total_updates; ++update) {
    if (stop && stop->load()) break;
    const double lr =
        ppo.anneal_lr() ? (1.0 - static_cast<double>(update) / static_cast<double>(total_updates)) * ppo.learning_rate()
                        : ppo.learning_rate();
    // The threads collect the rollout chunk after chunk of environments: the environments are
    // independent and the networks are only read until the update.
    const std::int64_t base = env_steps_;
    const auto collect_t0 = std::chrono::steady_clock::now();
    std::atomic<std::size_t> next_chunk{0};
    pool_->run_each([&](int) {
      for (std::size_t c = next_chunk.fetch_add(1); c < chunks_.size(); c = next_chunk.fetch_add(1))
        collect(*chunks_[c], steps);
    });
    env_steps_ = base + batch;
    collect_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - collect_t0).count();
    last_opening_tally_ = {};
    for (auto& chunk : chunks_) {
      if (!chunk->status.is_ok()) return chunk->status;
      last_opening_tally_.robot_steps += chunk->robot_steps;
      last_opening_tally_.opening_steps += chunk->opening_steps;
      chunk->robot_steps = chunk->opening_steps = 0;
    }
    opening_tally_.robot_steps += last_opening_tally_.robot_steps;
    opening_tally_.opening_steps += last_opening_tally_.opening_steps;
    // The episodes that ended, logged in step, then environment order.
    finished.clear();
    for (auto& chunk : chunks_) {
      for (auto& f : chunk->finished) finished.push_back(std::move(f));
      chunk->finished.clear();
    }
    std::stable_sort(finished.begin(), finished.end(), [](const FinishedEpisode& x, const FinishedEpisode& y) {
      return x.t != y.t ? x.t < y.t : x.env < y.env;
    });
    for (auto& f : finished) {
      EpisodeLog& log = f.log;
      log.env_steps = base + static_cast<std::int64_t>(f.t) * num_envs + f.env + 1;
      if (episodes_csv.is_open()) {
        episodes_csv << log.env_steps << "," << log.length << "," << log.exploration_rate << "," << log.success << ","
                     << log.collided;
        for (int r = 0; r < robots; ++r) {
          if (r < static_cast<int>(log.path_length_m.size())) {
            episodes_csv << "," << log.returns[static_cast<size_t>(r)] << ","
                         << log.path_length_m[static_cast<size_t>(r)];
          } else {
            episodes_csv << ",,";  // not in this episode's team
          }
        }
        episodes_csv << "\n";
      }
      scalar("charts/exploration_rate", log.exploration_rate, log.env_steps);
      scalar("charts/episodic_length", log.length, log.env_steps);
      scalar("charts/success", log.success ? 1.0 : 0.0, log.env_steps);
      for (int r = 0; r < static_cast<int>(log.path_length_m.size()); ++r) {
        const std::string p = "robot" + std::to_string(r) + "/";
        scalar(p + "episodic_return", log.returns[static_cast<size_t>(r)], log.env_steps);
        scalar(p + "path_length_m", log.path_length_m[static_cast<size_t>(r)], log.env_steps);
      }
      episodes_.push_back(std::move(log));
    }
    ++updates_;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double sps = static_cast<double>(env_steps_) / std::max(elapsed, 1e-9);
    const auto update_t0 = std::chrono::steady_clock::now();
    // Advantages per robot (each its own stream of transitions), then one update per network.
    for (int r = 0; r < robots; ++r) {
      if (!learns_[static_cast<size_t>(r)]) continue;
      auto& ro = rollouts_[static_cast<size_t>(r)];
      auto& o = obs[static_cast<size_t>(r)];
      o.resize(robot_learner(r).critic().inputs(), num_envs);
      for (int e = 0; e < num_envs; ++e) {
        const auto& env = envs_[static_cast<size_t>(e)];
        if (r >= env.num_robots()) {
          o.col(e).setZero();  // not in this episode's team: its last transition was a done
          continue;
        }
        if (central_) {
          central_input(env, r, {o.col(e).data(), static_cast<size_t>(o.rows())});
          continue;
        }
        const auto s = env.state(r);
        o.col(e) = Eigen::Map<const Eigen::VectorXf>(s.data(), static_cast<Eigen::Index>(s.size()));
      }
      const Eigen::MatrixXf last_values = robot_learner(r).critic().forward(o, critic_cache);
      compute_gae(steps, num_envs, rewards_[static_cast<size_t>(r)], {ro.values.data(), static_cast<size_t>(batch)},
                  dones_[static_cast<size_t>(r)], {last_values.data(), static_cast<size_t>(num_envs)}, gamma,
                  ppo.gae_lambda(), {ro.advantages.data(), static_cast<size_t>(batch)},
                  {ro.returns.data(), static_cast<size_t>(batch)});
    }
    if (shared_ && learns_[0]) gather_shared(static_cast<int>(batch));
    std::vector<PpoLearner*> learning;
    std::vector<const Rollout*> rollouts;
    std::vector<Rng*> rngs;
    std::vector<int> ids;
    for (int r = 0; r < static_cast<int>(learners_.size()); ++r) {
      if (!learns_[static_cast<size_t>(r)]) continue;
      learning.push_back(learners_[static_cast<size_t>(r)].get());
      rollouts.push_back(shared_ ? &shared_rollout_ : &rollouts_[static_cast<size_t>(r)]);
      rngs.push_back(&rngs_[static_cast<size_t>(r)]);
      ids.push_back(r);
    }
    const std::vector<double> lrs(learning.size(), lr);
    const std::vector<PpoStats> stats = update_each(learning, rollouts, lrs, rngs, *pool_);
    update_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - update_t0).count();
    if (!stats.empty()) agreement = stats[0].teacher_agreement;
    for (size_t k = 0; k < ids.size(); ++k) {
      const int r = ids[k];
      const PpoStats& st = stats[k];
      if (updates_csv.is_open()) {
        updates_csv << updates_ << "," << env_steps_ << "," << r << "," << st.learning_rate << "," << st.policy_loss
                    << "," << st.value_loss << "," << st.entropy << "," << st.approx_kl << "," << st.clip_fraction
                    << "," << st.grad_norm << "," << sps;
        if (teaching()) updates_csv << "," << st.teacher_loss << "," << st.teacher_agreement;
        updates_csv << "\n";
      }
      const std::string p = "robot" + std::to_string(r) + "/";
      scalar(p + "policy_loss", st.policy_loss, env_steps_);
      scalar(p + "value_loss", st.value_loss, env_steps_);
      scalar(p + "entropy", st.entropy, env_steps_);
      scalar(p + "approx_kl", st.approx_kl, env_steps_);
      scalar(p + "clip_fraction", st.clip_fraction, env_steps_);
      scalar(p + "learning_rate", st.learning_rate, env_steps_);
      if (teaching()) {
        scalar(p + "teacher_loss", st.teacher_loss, env_steps_);
        scalar(p + "teacher_agreement", st.teacher_agreement, env_steps_);
      }
    }
    scalar("charts/steps_per_second", sps, env_steps_);
    if (tb) {
      if (!tb_status.is_ok()) return tb_status;
      if (auto f = tb->flush(); !f.is_ok()) return f;
    }
    if (updates_ % experiment_.config.train().checkpoint_every_updates() == 0) {
      if (auto s = write_checkpoints(); !s.is_ok()) return s;
    }
    const auto now = std::chrono::steady_clock::now();
    if (options_.progress &&
        (std::chrono::duration<double>(now - last_print).count() > (tty ? 0.5 : 10.0) || update + 1 == total_updates)) {
      last_print = now;
      const double eta =
          (static_cast<double>(total_updates * batch) - static_cast<double>(env_steps_)) / std::max(sps, 1e-9);
      double ret = 0;
      const int k = std::min<int>(20, static_cast<int>(episodes_.size()));
      for (int i = 0; i < k; ++i) ret += episodes_[episodes_.size() - 1 - static_cast<size_t>(i)].returns[0] / k;
      char teacher[48] = "";
      if (teaching()) std::snprintf(teacher, sizeof teacher, "  teacher's move %.2f", agreement);
      if (actions_ > kNumActions)
        std::snprintf(teacher, sizeof teacher, "  opening action %.2f", last_opening_tally_.share());
      std::fprintf(stderr,
                   "%ssteps %lld/%lld  %.0f steps/s  ETA %.0f s  episodes %zu  return(20) %.1f  rate(20) %.3f  "
                   "success(20) %.2f%s%s",
                   tty ? "\r" : "", static_cast<long long>(env_steps_), static_cast<long long>(total_updates * batch),
                   sps, eta, episodes_.size(), ret, recent_exploration_rate(20), recent_success_rate(20), teacher,
                   tty ? "   " : "\n");
      std::fflush(stderr);
    }
  }
  if (options_.progress && tty) std::fputs("\n", stderr);
  return write_checkpoints();
}

void Trainer::gather_shared(int batch) {
  if (!core_state_.empty()) {
    // Sequences keep every slot in place (inactive ones are left out of the loss): robot r's
    // environment e is sequence r * envs + e.
    const int envs = static_cast<int>(envs_.size()), robots = static_cast<int>(rollouts_.size());
    for (int r = 0; r < robots; ++r) {
      const Rollout& ro = rollouts_[static_cast<size_t>(r)];
      shared_rollout_.core_h0.middleCols(static_cast<Eigen::Index>(r) * envs, envs) = ro.core_h0;
      for (int i = 0; i < batch; ++i) {
        const int t = i / envs, e = i % envs;
        shared_rollout_.copy_from(ro, i, t * robots * envs + r * envs + e);
      }
    }
    return;
  }
  int total = 0;
  for (const auto& a : active_) total += static_cast<int>(std::count(a.begin(), a.end(), std::uint8_t{1}));
  if (total != shared_rollout_.size()) {
    shared_rollout_.resize(static_cast<int>(shared_rollout_.states.rows()), total,
                           static_cast<int>(shared_rollout_.critic_states.rows()));
  }
  int at = 0;
  for (size_t r = 0; r < rollouts_.size(); ++r) {
    const Rollout& ro = rollouts_[r];
    for (int i = 0; i < batch; ++i) {
      if (active_[r][static_cast<size_t>(i)]) shared_rollout_.copy_from(ro, i, at++);
    }
  }
}

void Trainer::collect(Chunk& chunk, int steps) {
  const int num_envs = static_cast<int>(envs_.size());
  const int robots = num_robots();
  const int n = chunk.end - chunk.begin;
  const double gamma = experiment_.config.ppo().gamma();
  const auto& world_cfg = experiment_.config.world();
  for (int t = 0; t < steps; ++t) {
    for (int k = 0; k < n && !optimal_.empty(); ++k) {
      // The exact search from where the robot stands with what it has explored (remembered per state).
      const int e = chunk.begin + k;
      const TeamEnv& env = envs_[static_cast<size_t>(e)];
      OptimalSearch& search = optimal_[static_cast<size_t>(e)][static_cast<size_t>(env.world().map_index())];
      auto answer = search.from(env.last().robots[0].cell, search.explored_slots(env.world()));
      if (!answer.ok()) {
        chunk.status = answer.status();
        return;
      }
      chunk.teacher[static_cast<size_t>(k)][0] = static_cast<Action>(answer->move < 0 ? kNumActions : answer->move);
    }
    for (int k = 0; k < n && !teachers_.empty(); ++k) {
      // The teacher maps what the robots saw on the learner's own path and says where it would go.
      const int e = chunk.begin + k;
      const TeamEnv& env = envs_[static_cast<size_t>(e)];
      auto& planner = teachers_[static_cast<size_t>(e)];
      if (env.last().step == 0) {
        const GridMap& g = env.world().map().grid();
        if (!planner || planner->width() != g.width || planner->height() != g.height) {
          planner = std::make_unique<FrontierPlanner>(g.width, g.height, world_cfg.laser_range_m(),
                                                      world_cfg.exploration_radius_m(), robots,
                                                      hash_seed(seed_, 0x74656163ULL, static_cast<std::uint64_t>(e)));
        }
        planner->reset();
      }
      planner->act(
          env.last(),
          std::span<Action>(chunk.teacher[static_cast<size_t>(k)]).first(static_cast<size_t>(env.num_robots())));
    }
    for (int r = 0; r < robots; ++r) {
      const auto ur = static_cast<size_t>(r);
      const auto& learner = robot_learner(r);
      // An MLP's few columns are each a matrix-vector product of its own (Mlp::kFewColumns), so
      // leaving out the slots outside their episode's team changes no other column's numbers.
      std::vector<int>& columns = chunk.columns[ur];
      columns.clear();
      for (int k = 0; k < n; ++k) {
        if (learner.recurrent() || r < envs_[static_cast<size_t>(chunk.begin + k)].num_robots()) columns.push_back(k);
      }
      if (columns.empty()) continue;
      const int m = static_cast<int>(columns.size());
      auto& o = chunk.obs[ur];
      o.resize(envs_[0].state_size(r), m);
      for (int j = 0; j < m; ++j) {
        const auto& env = envs_[static_cast<size_t>(chunk.begin + columns[static_cast<size_t>(j)])];
        if (r >= env.num_robots()) {
          o.col(j).setZero();  // not in this episode's team
          continue;
        }
        const auto s = env.state(r);
        o.col(j) = Eigen::Map<const Eigen::VectorXf>(s.data(), static_cast<Eigen::Index>(s.size()));
      }
      Eigen::MatrixXf& logits = chunk.logits[ur];
      if (learner.recurrent()) {
        // The core reads the state first; its state, zeroed at an episode's first step, goes on.
        const int hd = learner.core().hidden();
        chunk.head_in.resize(o.rows() + hd, m);
        for (int j = 0; j < m; ++j) {
          const int e = chunk.begin + columns[static_cast<size_t>(j)];
          auto h = core_state_[ur].col(e);
          const int i = t * num_envs + e;
          if (learns_[ur]) {
            if (t == 0) rollouts_[ur].core_h0.col(e) = h;
            rollouts_[ur].starts[static_cast<size_t>(i)] = episode_start_[static_cast<size_t>(e)];
          }
          if (episode_start_[static_cast<size_t>(e)]) h.setZero();
          learner.core().step_one({o.col(j).data(), static_cast<size_t>(o.rows())}, {h.data(), static_cast<size_t>(hd)},
                                  chunk.core_ws);
          chunk.head_in.col(j).head(o.rows()) = o.col(j);
          chunk.head_in.col(j).tail(hd) = h;
        }
        logits = learner.actor().forward(chunk.head_in, chunk.actor_cache[ur]);
      } else {
        logits = learner.feedforward_logits(o, chunk.actor_cache[ur], chunk.points_cache[ur], chunk.head_in);
      }
      for (int j = 0; j < m; ++j) {
        const int k = columns[static_cast<size_t>(j)];
        const int e = chunk.begin + k;
        if (r >= envs_[static_cast<size_t>(e)].num_robots()) continue;
        const std::uint8_t moves = envs_[static_cast<size_t>(e)].module(r).action_mask();
        const std::uint8_t allowed =
            opening_actions_.empty() ? moves : opening_actions_[static_cast<size_t>(e)].mask(r, moves);
        if (allowed != full_mask(actions_))
          mask_logits<float>(
              {logits.data() + static_cast<Eigen::Index>(j) * logits.rows(), static_cast<size_t>(logits.rows())},
              allowed);
        if (learns_[ur]) rollouts_[ur].masks[static_cast<size_t>(t * num_envs + e)] = allowed;
        if (learns_[ur] && teaching()) {
          // A teacher's move the actor may not make (a masked one) teaches nothing.
          // kNumActions: the teacher has no move (the exact search when the rate is reached).
          const int a = static_cast<int>(chunk.teacher[static_cast<size_t>(k)][ur]);
          rollouts_[ur].teacher[static_cast<size_t>(t * num_envs + e)] =
              static_cast<std::int8_t>(a < kNumActions && ((allowed >> a) & 1) ? a : -1);
        }
      }
      log_softmax_into<float>(logits, chunk.logp[ur]);
      const Eigen::MatrixXf* values = nullptr;
      if (learns_[ur] && central_) {
        Eigen::MatrixXf& co = chunk.critic_obs[ur];
        co.resize(learner.critic().inputs(), m);
        for (int j = 0; j < m; ++j) {
          const auto& env = envs_[static_cast<size_t>(chunk.begin + columns[static_cast<size_t>(j)])];
          if (r >= env.num_robots()) {
            co.col(j).setZero();
          } else {
            central_input(env, r, {co.col(j).data(), static_cast<size_t>(co.rows())});
          }
        }
        values = &learner.critic().forward(co, chunk.critic_cache[ur]);
      } else if (learns_[ur]) {
        values = &learner.critic().forward(o, chunk.critic_cache[ur]);
      }
      for (int j = 0; j < m; ++j) {
        const int k = columns[static_cast<size_t>(j)];
        const int e = chunk.begin + k;
        if (r >= envs_[static_cast<size_t>(e)].num_robots()) continue;
        const std::span<const float> col(logits.data() + static_cast<Eigen::Index>(j) * logits.rows(),
                                         static_cast<size_t>(logits.rows()));
        const int a = sample_categorical<float>(col, env_rngs_[static_cast<size_t>(e)]);
        chunk.actions[static_cast<size_t>(k)][ur] = static_cast<Action>(a);
        if (learns_[ur]) {
          auto& ro = rollouts_[ur];
          const int i = t * num_envs + e;
          ro.states.col(i) = o.col(j);
          if (central_) ro.critic_states.col(i) = chunk.critic_obs[ur].col(j);
          ro.actions[static_cast<size_t>(i)] = a;
          ro.logprobs(i) = chunk.logp[ur](a, j);
          ro.values(i) = (*values)(0, j);
        }
      }
    }
    for (int k = 0; k < n; ++k) {
      const int e = chunk.begin + k;
      const auto ue = static_cast<size_t>(e);
      auto& env = envs_[ue];
      const int team = env.num_robots();
      if (!opening_actions_.empty()) {
        // The opening action is the explorer's move; the rollout keeps the action the actor took.
        auto& acts = chunk.actions[static_cast<size_t>(k)];
        for (int r = 0; r < team; ++r) {
          const auto ur = static_cast<size_t>(r);
          chunk.opening_steps += static_cast<int>(acts[ur]) == kOpeningAction ? 1 : 0;
          ++chunk.robot_steps;
          acts[ur] =
              opening_actions_[ue].move(r, static_cast<int>(acts[ur]), env.module(r), env.last().robots[ur].scan);
        }
      }
      if (auto s =
              env.step(std::span<const Action>(chunk.actions[static_cast<size_t>(k)]).first(static_cast<size_t>(team)));
          !s.is_ok()) {
        chunk.status = s;
        return;
      }
      const StepResult& res = env.last();
      const int i = t * num_envs + e;
      for (int r = team; r < robots; ++r) {
        // A slot outside this episode's team: an empty transition, cut off from its neighbours.
        const auto ur = static_cast<size_t>(r);
        active_[ur][static_cast<size_t>(i)] = 0;
        rewards_[ur][static_cast<size_t>(i)] = 0.0f;
        dones_[ur][static_cast<size_t>(i)] = 1;
        if (learns_[ur]) {
          rollouts_[ur].active[static_cast<size_t>(i)] = 0;
          rollouts_[ur].values(i) = 0.0f;
          rollouts_[ur].masks[static_cast<size_t>(i)] = 0xF;
          if (!rollouts_[ur].teacher.empty()) rollouts_[ur].teacher[static_cast<size_t>(i)] = -1;
        }
      }
      for (int r = 0; r < team; ++r) {
        const auto ur = static_cast<size_t>(r);
        active_[ur][static_cast<size_t>(i)] = 1;
        if (learns_[ur]) rollouts_[ur].active[static_cast<size_t>(i)] = 1;
        float reward = static_cast<float>(res.robots[ur].reward);
        ep_return_[ue][ur] += reward;
        if (res.truncated && learns_[ur]) {
          // A time limit is not a terminal state: bootstrap from the value of where it stopped.
          if (central_) {
            chunk.critic_in.resize(static_cast<size_t>(robot_learner(r).critic().inputs()));
            central_input(env, r, chunk.critic_in);
            robot_learner(r).critic().forward_one(chunk.critic_in, chunk.value_out, chunk.ws);
          } else {
            robot_learner(r).critic().forward_one(env.state(r), chunk.value_out, chunk.ws);
          }
          reward += static_cast<float>(gamma * chunk.value_out[0]);
        }
        rewards_[ur][static_cast<size_t>(i)] = reward;
        dones_[ur][static_cast<size_t>(i)] = res.done ? 1 : 0;
      }
      if (res.done) {
        FinishedEpisode f;
        f.t = t;
        f.env = e;
        f.log.exploration_rate = res.team_exploration_rate;
        f.log.returns.assign(ep_return_[ue].begin(), ep_return_[ue].begin() + team);
        f.log.length = res.step;
        f.log.success = res.success;
        for (const auto& rs : res.robots) {
          f.log.path_length_m.push_back(rs.path_length_m);
          f.log.collided = f.log.collided || rs.collided;
        }
        chunk.finished.push_back(std::move(f));
        std::fill(ep_return_[ue].begin(), ep_return_[ue].end(), 0.0);
      }
      // Read before the reset, which replaces what `res` refers to.
      episode_start_[ue] = res.done ? 1 : 0;
      if (res.done) {
        const std::uint64_t episode_seed =
            hash_seed(seed_, static_cast<std::uint64_t>(e), static_cast<std::uint64_t>(++episode_counter_[ue]));
        env.reset(episode_seed);
        if (!opening_actions_.empty()) opening_actions_[ue].reset(episode_seed);
      }
    }
  }
}

}  // namespace mapless
