#include "mapless/dds/trainer_app.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/tensorboard.hpp"
#include "mapless/trainer/trainer.hpp"
#include "mapless/trainer/worker_pool.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace mapless::dds {
namespace {

namespace gen = mapless::msg;
namespace fs = std::filesystem;
constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
// While a round waits for rollouts, the current policy is sent again this often (ms).
constexpr int kRepublishMs = 2000;

}  // namespace

struct TrainerApp::Impl {
  struct Robot {
    // The robot's network; with team.share_policy every robot holds the one network of robot 0.
    std::shared_ptr<PpoLearner> learner;
    int state_size = 0;
    int critic_size = 0;  // with a centralised critic: state_size + kTeamStateFeatures
    std::uint64_t round = 0;              // rollouts per env consumed so far
    std::map<int, gen::Rollout> pending;  // env -> rollout of the current round
    std::map<int, gen::Rollout> ahead;    // env -> rollout of the next round (policy lag)
    // Rollouts of used rounds, kept for their buffers: a rollout received is swapped into one, so
    // that receiving neither allocates nor copies once warm (fresh buffers each round were page
    // faults and copies, about 8 % of a distributed run's CPU).
    std::vector<gen::Rollout> spare;
    // The round as one Rollout, and what making it takes, kept between rounds for the same reason.
    Rollout part;
    Mlp<float>::Cache value_cache, next_cache;  // apart: each keeps its batch's size
    std::vector<float> rewards;
    std::vector<std::uint8_t> dones;
    Eigen::MatrixXf next;
    std::vector<double> episode_return;   // per env, running
    std::vector<double> finished_returns;
    std::chrono::steady_clock::time_point published_at{};  // of the current version
    // The minibatch order of this robot's updates (robots of their own networks): its own, so that
    // the weights do not depend on which robot's update ran first or on which thread.
    Rng rng;
  };

  ExperimentFile experiment;
  TrainerOptions options;
  bool shared = false;  // team.share_policy: one network learns from every robot's rollouts
  bool central = false;  // team.centralized_critic: critics see each transition's team state too
  int policy_lag = 0;    // train.policy_lag: rounds an agent may collect ahead of its weights
  Participant participant;
  fdds::DataWriter* policy_writer;
  std::map<int, fdds::DataReader*> rollout_readers;  // per learning robot
  std::map<int, Robot> robots;                       // learning robots only
  std::int64_t total_steps;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  SampleLimits limits;
  SampleRejects rejects{"mapless-trainer"};
  std::uint64_t stale_rollouts = 0;
  std::uint64_t rollouts_received = 0, rollouts_used = 0;
  // The largest difference between a used rollout's log-probabilities (the agent's) and the
  // learner's for the same actions before its update: float rounding when both ran the same
  // actor over the same states (and a recurrent core over the same sequences).
  double max_logprob_gap = 0;
  // The learner's threads, made once: a pool made for each update started its threads anew every
  // time (ppo.learner_threads of them; the same count gives the same weights).
  std::unique_ptr<WorkerPool> pool;
  double collecting_s = 0, updating_s = 0;
  std::int64_t start_update = 0;
  Rollout all;  // a shared network's update over every robot's round, kept for its buffers
  std::uint64_t session = 0;
  Rng rng;

  Impl(const ExperimentFile& e, TrainerOptions o)
      : experiment(e), options(std::move(o)), participant(options.domain_id, options.profile, "mapless-trainer") {
    const auto& cfg = e.config;
    total_steps = options.total_steps.value_or(cfg.train().total_steps());
    rng.reseed(hash_seed(options.seed, 0x7472616eULL));
    const int n = cfg.world().num_robots();
    shared = cfg.team().share_policy();
    central = cfg.team().centralized_critic();
    policy_lag = cfg.train().policy_lag();
    for (int r = 0; r < n; ++r) {
      const auto rc = robot_config(cfg, r);
      if (!rc.learn()) continue;
      Robot robot;
      robot.state_size = robot_state_size(cfg, r, n);
      robot.critic_size = central ? robot.state_size + kTeamStateFeatures : 0;
      if (shared && !robots.empty()) {
        robot.learner = robots.begin()->second.learner;
      } else {
        robot.learner = build_learner(e, r, robot.state_size, options.seed, "", robot.critic_size);
      }
      robot.episode_return.assign(static_cast<size_t>(options.envs), 0.0);
      robot.rng.reseed(hash_seed(options.seed, 0x7472616eULL + static_cast<std::uint64_t>(r)));  // robot 0: the shared network's (rng)
      robots.emplace(r, std::move(robot));
    }
    if (robots.empty()) throw BuildError(e.path + ": no robot learns (every robot[r].learn is false)");
    pool = std::make_unique<WorkerPool>(resolve_learner_threads(cfg.ppo().learner_threads()));
    limits.robots = n;
    limits.envs = options.envs;
    // A session id the agents have not seen: this start's, whatever the seed.
    session = new_session_id();
    if (options.resume) resume();
    policy_writer = participant.writer(participant.topic<gen::PolicyUpdatePubSubType>(topic_name(TopicKind::kPolicy)),
                                       writer_qos(TopicKind::kPolicy));
    for (const auto& [r, robot] : robots) {
      rollout_readers[r] =
          participant.reader(participant.topic<gen::RolloutPubSubType>(topic_name(TopicKind::kRollout, r)),
                             reader_qos(TopicKind::kRollout));
    }
    if (!options.out_dir.empty()) {
      std::error_code ec;
      fs::create_directories(options.out_dir, ec);
      if (ec) throw BuildError("--out " + options.out_dir + ": " + ec.message());
    }
  }

  // Restores every learning robot from out_dir/robot<r>.ckpt; throws BuildError naming the file.
  void resume() {
    if (options.out_dir.empty()) throw BuildError("--resume needs --out DIR, the folder of the checkpoints");
    std::optional<std::int64_t> updates_at, steps_at;
    for (auto& [r, robot] : robots) {
      // A shared network has one checkpoint, robot0.ckpt, that every robot's round follows.
      const int file = shared ? 0 : r;
      const std::string path = (fs::path(options.out_dir) / ("robot" + std::to_string(file) + ".ckpt")).string();
      auto ckpt = value_or_throw(load_checkpoint(path));
      if (!shared || r == robots.begin()->first) throw_if_error(restore_learner(ckpt, path, *robot.learner));
      if (updates_at && (*updates_at != ckpt.updates() || *steps_at != ckpt.env_steps())) {
        throw BuildError(path + ": at update " + std::to_string(ckpt.updates()) +
                         ", another robot's checkpoint at update " + std::to_string(*updates_at) +
                         " (checkpoints of different runs?)");
      }
      updates_at = ckpt.updates();
      steps_at = ckpt.env_steps();
      robot.round = static_cast<std::uint64_t>(ckpt.updates());
    }
    start_update = *updates_at;
    env_steps = *steps_at;
    updates = start_update;
  }

  // Publishes robot r's actor as `version` (again, if it is the current one).
  bool publish(int r, std::uint32_t version) {
    robots.at(r).published_at = std::chrono::steady_clock::now();
    const auto& actor = robots.at(r).learner->actor();
    gen::PolicyUpdate u;
    u.robot_id(static_cast<std::uint16_t>(r));
    u.session(session);
    u.version(version);
    u.sizes().assign(actor.sizes().begin(), actor.sizes().end());
    u.params().assign(actor.params().data(), actor.params().data() + actor.num_params());
    const auto& core = robots.at(r).learner->core();
    u.core_params().assign(core.params().data(), core.params().data() + core.num_params());
    const auto& points = robots.at(r).learner->points();
    u.points_params().assign(points.params().data(), points.params().data() + points.num_params());
    return policy_writer->write(&u);
  }

  // Every learning robot's round made a Rollout (in robots' order), side by side on the learner's
  // threads: the robots' rollouts and critics are apart (a shared network is only read).
  void prepare_all() {
    std::vector<Robot*> rs;
    for (auto& [r, robot] : robots) rs.push_back(&robot);
    std::vector<double> gaps(rs.size(), 0.0);
    const size_t step = static_cast<size_t>(pool->threads());
    pool->run_each([&](int s) {
      for (size_t k = static_cast<size_t>(s); k < rs.size(); k += step) gaps[k] = prepare(*rs[k], rs[k]->part);
    });
    for (double g : gaps) max_logprob_gap = std::max(max_logprob_gap, g);
  }

  // The robot's round of rollouts as one Rollout with advantages and returns, from the critic that
  // was current while they were taken. Returns the largest difference between the agent's
  // log-probabilities and the learner's (0 with policy lag, where they may differ by design).
  double prepare(Robot& robot, Rollout& ro) {
    const auto& ppo = experiment.config.ppo();
    const int envs = options.envs, steps = ppo.rollout_steps(), size = robot.state_size;
    const int batch = envs * steps;
    ro.resize(size, batch, robot.critic_size);
    const int hd = robot.learner->core().hidden();
    if (hd > 0) {
      // One sequence per environment, already step-major; the core state each began from.
      ro.sequences = envs;
      ro.core_h0.resize(hd, envs);
    }
    std::vector<float>& rewards = robot.rewards;
    std::vector<std::uint8_t>& dones = robot.dones;
    rewards.resize(static_cast<size_t>(batch));
    dones.resize(static_cast<size_t>(batch));
    Eigen::MatrixXf& next = robot.next;
    next.resize(central ? robot.critic_size : size, envs);
    constexpr int kTeam = kTeamStateFeatures;
    for (int e = 0; e < envs; ++e) {
      const gen::Rollout& in = robot.pending.at(e);
      for (int t = 0; t < steps; ++t) {
        const int i = t * envs + e;  // step-major, as compute_gae expects
        ro.states.col(i) = Eigen::Map<const Eigen::VectorXf>(in.states().data() + static_cast<size_t>(t) * size, size);
        if (central) {
          ro.critic_states.col(i) << ro.states.col(i),
              Eigen::Map<const Eigen::VectorXf>(in.team_states().data() + static_cast<size_t>(t) * kTeam, kTeam);
        }
        ro.actions[static_cast<size_t>(i)] = in.actions()[static_cast<size_t>(t)] % kNumActions;
        ro.masks[static_cast<size_t>(i)] = in.masks()[static_cast<size_t>(t)];
        ro.logprobs(i) = in.logprobs()[static_cast<size_t>(t)];
        ro.starts[static_cast<size_t>(i)] = in.starts()[static_cast<size_t>(t)];
        rewards[static_cast<size_t>(i)] = in.rewards()[static_cast<size_t>(t)];
        dones[static_cast<size_t>(i)] = in.dones()[static_cast<size_t>(t)];
        auto& ret = robot.episode_return[static_cast<size_t>(e)];
        ret += rewards[static_cast<size_t>(i)];  // before any bootstrap: the return as earned
        if (dones[static_cast<size_t>(i)]) {
          robot.finished_returns.push_back(ret);
          ret = 0.0;
        }
      }
      if (hd > 0) ro.core_h0.col(e) = Eigen::Map<const Eigen::VectorXf>(in.core_h0().data(), hd);
      next.col(e).head(size) = Eigen::Map<const Eigen::VectorXf>(in.next_state().data(), size);
      if (central) next.col(e).tail(kTeam) = Eigen::Map<const Eigen::VectorXf>(in.next_team_state().data(), kTeam);
    }
    // Values of the critic that was current while these transitions were taken.
    Mlp<float>::Cache& cache = robot.value_cache;
    ro.values = robot.learner->critic().forward(central ? ro.critic_states : ro.states, cache).row(0).transpose();
    // A time limit is not a terminal state. The state where the cut happened never reached the
    // agent (the simulator starts the next episode instead), so the bootstrap uses the value of the
    // last state before it, one step earlier.
    for (int i = 0; i < batch; ++i) {
      if (dones[static_cast<size_t>(i)] == 2) {
        rewards[static_cast<size_t>(i)] += static_cast<float>(ppo.gamma()) * ro.values(i);
        dones[static_cast<size_t>(i)] = 1;
      }
    }
    const Eigen::MatrixXf& last = robot.learner->critic().forward(next, robot.next_cache);
    compute_gae(steps, envs, rewards, {ro.values.data(), static_cast<size_t>(batch)}, dones,
                {last.data(), static_cast<size_t>(envs)}, ppo.gamma(), ppo.gae_lambda(),
                {ro.advantages.data(), static_cast<size_t>(batch)}, {ro.returns.data(), static_cast<size_t>(batch)});
    if (policy_lag > 0) return 0.0;  // some transitions were acted by the weights before these
    return static_cast<double>((robot.learner->action_logprobs(ro) - ro.logprobs).cwiseAbs().maxCoeff());
  }

  // The learning rate of the robot's next update (annealed over the run's updates).
  double learning_rate(const Robot& robot) const {
    const auto& ppo = experiment.config.ppo();
    const std::int64_t total_updates = std::max<std::int64_t>(1, total_steps / (options.envs * ppo.rollout_steps()));
    return ppo.anneal_lr() ? (1.0 - static_cast<double>(robot.round) / static_cast<double>(total_updates)) *
                                 ppo.learning_rate()
                           : ppo.learning_rate();
  }

  // Updates every learning robot's network from its complete round: one update per robot, or with
  // a shared network one update over every robot's rollouts.
  Status update_all(std::ofstream& updates_csv, TensorBoardWriter* tb) {
    prepare_all();
    if (!shared) {
      // Each robot's update by itself, side by side (update_each), from its own generator.
      std::vector<PpoLearner*> learners;
      std::vector<const Rollout*> rollouts;
      std::vector<double> lrs;
      std::vector<Rng*> rngs;
      size_t k = 0;
      for (auto& [r, robot] : robots) {
        learners.push_back(robot.learner.get());
        rollouts.push_back(&robot.part);
        lrs.push_back(learning_rate(robot));
        rngs.push_back(&robot.rng);
      }
      const std::vector<PpoStats> stats = update_each(learners, rollouts, lrs, rngs, *pool);
      k = 0;
      for (auto& [r, robot] : robots) {
        if (auto s = finish(r, robot, stats[k++], updates_csv, tb); !s.is_ok()) return s;
      }
      return Status::ok();
    }
    std::vector<const Rollout*> parts;
    for (const auto& [r, robot] : robots) parts.push_back(&robot.part);
    int total = 0;
    for (const Rollout* part : parts) total += part->size();
    Robot& first = robots.begin()->second;
    all.resize(first.state_size, total, first.critic_size);
    if (first.learner->recurrent()) {
      // A recurrent update takes whole sequences, step-major: robot k's env e is sequence
      // k * envs + e, its step t slot t * (robots * envs) + k * envs + e.
      const int envs = options.envs, seqs = static_cast<int>(parts.size()) * envs;
      all.sequences = seqs;
      all.core_h0.resize(first.learner->core().hidden(), seqs);
      for (size_t p = 0; p < parts.size(); ++p) {
        const int k = static_cast<int>(p);
        all.core_h0.middleCols(k * envs, envs) = parts[p]->core_h0;
        for (int i = 0; i < parts[p]->size(); ++i) all.copy_from(*parts[p], i, (i / envs) * seqs + k * envs + i % envs);
      }
    } else {
      int at = 0;
      for (const Rollout* part : parts) {
        for (int i = 0; i < part->size(); ++i) all.copy_from(*part, i, at++);
      }
    }
    const PpoStats st = first.learner->update(all, learning_rate(first), rng, pool.get());
    for (auto& [r, robot] : robots) {
      if (auto s = finish(r, robot, st, updates_csv, tb); !s.is_ok()) return s;
    }
    return Status::ok();
  }

  // After the robot's network was updated: the next round, the new version sent, the figures logged.
  Status finish(int r, Robot& robot, const PpoStats& st, std::ofstream& updates_csv, TensorBoardWriter* tb) {
    rollouts_used += robot.pending.size();
    for (auto& [e, used] : robot.pending) robot.spare.push_back(std::move(used));
    robot.pending.clear();
    std::swap(robot.pending, robot.ahead);
    ++robot.round;
    if (!publish(r, static_cast<std::uint32_t>(robot.round)))
      return Status::internal("mapless-trainer: DDS write failed");
    if (updates_csv.is_open()) {
      updates_csv << robot.round << "," << env_steps << "," << r << "," << st.learning_rate << "," << st.policy_loss
                  << "," << st.value_loss << "," << st.entropy << "," << st.approx_kl << "," << st.clip_fraction << ","
                  << st.grad_norm << "\n";
    }
    if (tb) {
      const std::string p = "robot" + std::to_string(r) + "/";
      for (const auto& [tag, v] : {std::pair{"policy_loss", st.policy_loss},
                                   {"value_loss", st.value_loss},
                                   {"entropy", st.entropy},
                                   {"approx_kl", st.approx_kl},
                                   {"clip_fraction", st.clip_fraction},
                                   {"learning_rate", st.learning_rate}}) {
        if (auto s = tb->add_scalar(p + tag, v, env_steps); !s.is_ok()) return s;
      }
      if (!robot.finished_returns.empty()) {
        if (auto s = tb->add_scalar(p + "episodic_return", robot.finished_returns.back(), env_steps); !s.is_ok())
          return s;
      }
      if (auto s = tb->flush(); !s.is_ok()) return s;
    }
    return Status::ok();
  }

  Status checkpoints() {
    if (options.out_dir.empty()) return Status::ok();
    for (const auto& [r, robot] : robots) {
      if (shared && r != robots.begin()->first) continue;  // one network, one checkpoint
      const auto ckpt =
          make_checkpoint(*robot.learner, r, experiment.config, env_steps, static_cast<std::int64_t>(robot.round));
      if (auto s =
              save_checkpoint(ckpt, (fs::path(options.out_dir) / ("robot" + std::to_string(r) + ".ckpt")).string());
          !s.is_ok())
        return s;
    }
    return Status::ok();
  }
};

TrainerApp::TrainerApp(const ExperimentFile& experiment, TrainerOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(options))) {}

TrainerApp::~TrainerApp() = default;

std::int64_t TrainerApp::env_steps() const { return impl_->env_steps; }
std::uint64_t TrainerApp::rejected_samples() const { return impl_->rejects.total(); }
std::string TrainerApp::rejected_summary() const { return impl_->rejects.summary(); }
std::uint64_t TrainerApp::stale_rollouts() const { return impl_->stale_rollouts; }
std::optional<double> TrainerApp::max_logprob_gap() const {
  if (impl_->policy_lag > 0 || impl_->rollouts_used == 0) return std::nullopt;
  return impl_->max_logprob_gap;
}
std::uint64_t TrainerApp::rollouts_received() const { return impl_->rollouts_received; }
std::uint64_t TrainerApp::rollouts_used() const { return impl_->rollouts_used; }
double TrainerApp::collecting_s() const { return impl_->collecting_s; }
double TrainerApp::updating_s() const { return impl_->updating_s; }
std::int64_t TrainerApp::resumed_from_update() const { return impl_->start_update; }

double TrainerApp::recent_return(int robot, int n) const {
  const auto it = impl_->robots.find(robot);
  if (it == impl_->robots.end() || it->second.finished_returns.empty()) return 0.0;
  const auto& v = it->second.finished_returns;
  const int k = std::min<int>(n, static_cast<int>(v.size()));
  double s = 0;
  for (int i = 0; i < k; ++i) s += v[v.size() - 1 - static_cast<size_t>(i)];
  return s / k;
}

double TrainerApp::first_return(int robot, int n) const {
  const auto it = impl_->robots.find(robot);
  if (it == impl_->robots.end() || it->second.finished_returns.empty()) return 0.0;
  const auto& v = it->second.finished_returns;
  const int k = std::min<int>(n, static_cast<int>(v.size()));
  double s = 0;
  for (int i = 0; i < k; ++i) s += v[static_cast<size_t>(i)];
  return s / k;
}

std::vector<int> TrainerApp::learning_robots() const {
  std::vector<int> out;
  for (const auto& [r, robot] : impl_->robots) out.push_back(r);
  return out;
}

Status TrainerApp::run(const std::atomic<bool>& stop) {
  Impl& t = *impl_;
  const int batch = t.options.envs * t.experiment.config.ppo().rollout_steps();
  const std::int64_t total_updates = std::max<std::int64_t>(1, t.total_steps / batch);
  std::ofstream updates_csv;
  std::unique_ptr<TensorBoardWriter> tb;
  if (!t.options.out_dir.empty()) {
    const auto csv = fs::path(t.options.out_dir) / "updates.csv";
    const bool append = t.options.resume && fs::exists(csv);
    updates_csv.open(csv, append ? std::ios::app : std::ios::trunc);
    if (!updates_csv) return Status::io_error(t.options.out_dir + ": cannot write updates.csv");
    if (!append)
      updates_csv
          << "update,env_steps,robot,learning_rate,policy_loss,value_loss,entropy,approx_kl,clip_fraction,grad_norm\n";
    try {
      tb = std::make_unique<TensorBoardWriter>(t.options.out_dir);
    } catch (const BuildError& e) {
      return Status::io_error(e.what());
    }
  }
  for (const auto& [r, robot] : t.robots) {
    if (!t.publish(r, static_cast<std::uint32_t>(robot.round)))
      return Status::internal("mapless-trainer: DDS write failed");
  }
  if (t.start_update > 0) {
    std::fprintf(stderr, "mapless-trainer: resumed from update %lld (%lld env steps) of %s\n",
                 static_cast<long long>(t.start_update), static_cast<long long>(t.env_steps),
                 t.options.out_dir.c_str());
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0, last_update_end = t0;
  std::int64_t done_updates = t.start_update;
  gen::Rollout ro;
  fdds::SampleInfo info;
  while (!stop.load() && done_updates < total_updates) {
    bool got = false;
    for (auto& [from, reader] : t.rollout_readers) {
      while (reader->take_next_sample(&ro, &info) == kOk) {
        if (!info.valid_data) continue;
        got = true;
        if (!t.rejects.on_own_topic(SampleTopic::kRollout, ro.robot_id(), from)) continue;
        const auto it = t.robots.find(ro.robot_id());
        if (it == t.robots.end()) {
          t.rejects.ok(SampleTopic::kRollout, SampleFault::kRobotId,
                       "robot " + std::to_string(ro.robot_id()) + " is not one that learns");
          continue;
        }
        auto& robot = it->second;
        if (!t.rejects.ok(SampleTopic::kRollout,
                          check(ro, t.limits, robot.state_size, t.experiment.config.ppo().rollout_steps(),
                                robot.learner->core().hidden()),
                          "robot " + std::to_string(ro.robot_id()) + ", env " + std::to_string(ro.env_id()))) {
          continue;
        }
        ++t.rollouts_received;
        // A rollout belongs to the round of the policy that acted; one from an older policy is stale
        // (an agent that restarted, or one whose earlier rollout of this round was already taken).
        if (ro.policy_version() < robot.round) {
          ++t.stale_rollouts;
          continue;
        }
        // With policy lag an agent may send the next round's rollout before this round is complete.
        const bool ahead = t.policy_lag > 0 && ro.policy_version() == robot.round + 1;
        if (!t.rejects.ok(SampleTopic::kRollout,
                          ro.policy_version() == robot.round || ahead ? SampleFault::kNone : SampleFault::kFuture,
                          "policy version " + std::to_string(ro.policy_version()) + " while at " + std::to_string(robot.round))) {
          continue;
        }
        auto [slot, fresh] = (ahead ? robot.ahead : robot.pending).try_emplace(ro.env_id());
        if (fresh && !robot.spare.empty()) {
          slot->second = std::move(robot.spare.back());
          robot.spare.pop_back();
        }
        // The slot's old buffers go to `ro`, for the next sample to be read into.
        std::swap(slot->second, ro);
      }
    }
    bool all_ready = true;
    for (auto& [r, robot] : t.robots) all_ready = all_ready && static_cast<int>(robot.pending.size()) == t.options.envs;
    if (all_ready) {
      const auto ready = std::chrono::steady_clock::now();
      t.collecting_s += std::chrono::duration<double>(ready - last_update_end).count();
      t.env_steps += batch;
      if (auto s = t.update_all(updates_csv, tb.get()); !s.is_ok()) return s;
      last_update_end = std::chrono::steady_clock::now();
      t.updating_s += std::chrono::duration<double>(last_update_end - ready).count();
      ++done_updates;
      if (done_updates % t.experiment.config.train().checkpoint_every_updates() == 0) {
        if (auto s = t.checkpoints(); !s.is_ok()) return s;
      }
      const auto now = std::chrono::steady_clock::now();
      if (t.options.progress &&
          (std::chrono::duration<double>(now - last_print).count() > 5.0 || done_updates == total_updates)) {
        last_print = now;
        const double sps = static_cast<double>(t.env_steps) / std::chrono::duration<double>(now - t0).count();
        std::fprintf(
            stderr,
            "mapless-trainer: update %lld/%lld, %lld env steps, %.0f steps/s, recent return of robot %d: %.1f\n",
            static_cast<long long>(done_updates), static_cast<long long>(total_updates),
            static_cast<long long>(t.env_steps), sps, t.robots.begin()->first,
            recent_return(t.robots.begin()->first, 20));
      }
      continue;
    }
    if (!got) {
      // Transient-local keeps the current version for a late reader, but a reader whose history a
      // flood of other samples filled may have lost it before taking it; the agent is then waiting
      // for this version while the trainer waits for its rollouts. Sent again every kRepublishMs
      // while a round is incomplete; an agent takes an equal version as a duplicate.
      const auto now = std::chrono::steady_clock::now();
      for (auto& [r, robot] : t.robots) {
        if (static_cast<int>(robot.pending.size()) < t.options.envs &&
            now - robot.published_at > std::chrono::milliseconds(kRepublishMs)) {
          if (!t.publish(r, static_cast<std::uint32_t>(robot.round)))
            return Status::internal("mapless-trainer: DDS write failed");
        }
      }
      // The reader of the first robot whose round is not complete.
      fdds::DataReader* reader = t.rollout_readers.begin()->second;
      for (auto& [r, robot] : t.robots) {
        if (static_cast<int>(robot.pending.size()) < t.options.envs) {
          reader = t.rollout_readers.at(r);
          break;
        }
      }
      reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000));
    }
  }
  return t.checkpoints();
}

}  // namespace mapless::dds
