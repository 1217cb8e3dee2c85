#include "mapless/trainer/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "mapless/agent/policy_file.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/tensorboard.hpp"
#include "test_maps.hpp"

namespace mapless {
namespace {

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// A corridor of 6 cells that counts as explored only where the robot has stood: the robot must
// learn to walk to one end and back to the other without touching a wall.
ExperimentFile corridor_experiment() {
  ExperimentFile f;
  f.path = "";
  auto& c = f.config;
  c.add_map("corridor");
  auto* w = c.mutable_world();
  w->set_exploration_radius_m(0.0);
  w->set_success_rate(1.0);
  w->set_max_episode_steps(30);
  c.mutable_exploration()->set_trajectory_points(8);
  auto* p = c.mutable_ppo();
  p->set_learning_rate(2e-3);
  p->set_rollout_steps(64);
  p->set_num_envs(4);
  p->mutable_network()->add_hidden(32);
  p->mutable_network()->add_hidden(32);
  c.mutable_train()->set_total_steps(std::getenv("CORRIDOR_STEPS") ? std::atol(std::getenv("CORRIDOR_STEPS")) : 60000);
  return f;
}

std::vector<std::shared_ptr<const MapModel>> corridor_map() {
  return {test::model_of("########\n#......#\n########\n", 3.5, 0.0)};
}

TEST(Trainer, PpoSolvesAShortCorridorWithinAFixedBudget) {
  TrainOptions opt;
  opt.progress = std::getenv("CORRIDOR_STEPS") != nullptr;
  if (opt.progress) opt.out_dir = "/tmp/corridor";
  Trainer trainer(corridor_experiment(), corridor_map(), opt);
  ASSERT_TRUE(trainer.run().is_ok());
  EXPECT_EQ(trainer.env_steps(), 60000 / 256 * 256);
  // Early on the robot hits walls; by the end it sweeps the corridor.
  double early_success = 0;
  for (int i = 0; i < 50; ++i) early_success += trainer.episodes()[static_cast<size_t>(i)].success ? 1.0 / 50 : 0.0;
  EXPECT_LT(early_success, 0.5);
  EXPECT_GE(trainer.recent_success_rate(100), 0.9) << "early " << early_success;
}

TEST(Trainer, SameSeedSameTraining) {
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(2048);
  TrainOptions opt;
  opt.progress = false;
  Trainer a(exp, corridor_map(), opt), b(exp, corridor_map(), opt);
  ASSERT_TRUE(a.run().is_ok());
  ASSERT_TRUE(b.run().is_ok());
  EXPECT_EQ(a.learner(0).actor().params(), b.learner(0).actor().params());
  EXPECT_EQ(a.episodes().size(), b.episodes().size());
}

TEST(Trainer, SameSeedAndThreadCountGiveIdenticalCheckpoints) {
  // Given the same experiment and seed, when trained twice on 1, 2 and 3 threads (the
  // environments in as many chunks, each minibatch in as many shards), then each pair's
  // weights, Adam moments and episode logs are the same to the bit.
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(4096);
  exp.config.mutable_ppo()->set_num_envs(4);
  for (int threads : {1, 2, 3}) {
    TrainOptions opt;
    opt.progress = false;
    opt.threads = threads;
    Trainer a(exp, corridor_map(), opt), b(exp, corridor_map(), opt);
    EXPECT_EQ(a.threads(), threads);
    ASSERT_TRUE(a.run().is_ok());
    ASSERT_TRUE(b.run().is_ok());
    EXPECT_TRUE(a.learner(0).actor().params() == b.learner(0).actor().params()) << threads;
    EXPECT_TRUE(a.learner(0).critic().params() == b.learner(0).critic().params()) << threads;
    EXPECT_TRUE(a.learner(0).actor_adam().v() == b.learner(0).actor_adam().v()) << threads;
    ASSERT_EQ(a.episodes().size(), b.episodes().size()) << threads;
    for (size_t i = 0; i < a.episodes().size(); ++i) {
      EXPECT_EQ(a.episodes()[i].env_steps, b.episodes()[i].env_steps);
      EXPECT_EQ(a.episodes()[i].returns, b.episodes()[i].returns);
    }
    EXPECT_EQ(a.env_steps(), 4096);
  }
}

TEST(Trainer, RobotsOfTheirOwnNetworksTrainTheSameOnAnyThreadCount) {
  // Given two robots that each learn a network of their own, when trained on 1, 2 and 3 threads,
  // then every run ends with the same weights to the bit: the rollouts do not depend on the
  // threads, and each robot's update runs alone on one thread from its own random stream.
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_num_robots(2);
  exp.config.mutable_train()->set_total_steps(2048);
  const auto room = [] {
    return std::vector<std::shared_ptr<const MapModel>>{
        test::model_of("########\n#......#\n#......#\n########\n", 3.5, 0.0)};
  };
  std::vector<std::unique_ptr<Trainer>> runs;
  for (int threads : {1, 2, 3}) {
    TrainOptions opt;
    opt.progress = false;
    opt.threads = threads;
    runs.push_back(std::make_unique<Trainer>(exp, room(), opt));
    ASSERT_TRUE(runs.back()->run().is_ok());
  }
  for (size_t i = 1; i < runs.size(); ++i) {
    for (int r = 0; r < 2; ++r) {
      EXPECT_TRUE(runs[i]->learner(r).actor().params() == runs[0]->learner(r).actor().params()) << i << ", robot " << r;
      EXPECT_TRUE(runs[i]->learner(r).critic().params() == runs[0]->learner(r).critic().params())
          << i << ", robot " << r;
    }
  }
  // Two networks, trained apart.
  EXPECT_FALSE(runs[0]->learner(0).actor().params() == runs[0]->learner(1).actor().params());
}

TEST(Trainer, ARecurrentActorTrainsTheSameToTheBitOnTheSameThreads) {
  // Given a recurrent actor, when trained twice on one thread and twice on two (the update split
  // into shards of whole sequences), then the runs on the same thread count end with the same
  // core, actor, critic and episodes.
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(4096);
  exp.config.mutable_ppo()->mutable_network()->set_gru_hidden(8);
  std::vector<std::unique_ptr<Trainer>> runs;
  for (int threads : {1, 1, 2, 2}) {
    TrainOptions opt;
    opt.progress = false;
    opt.threads = threads;
    runs.push_back(std::make_unique<Trainer>(exp, corridor_map(), opt));
    ASSERT_TRUE(runs.back()->run().is_ok());
  }
  for (size_t k = 1; k < runs.size(); k += 2) {
    const auto& a = *runs[k - 1];
    const auto& b = *runs[k];
    EXPECT_TRUE(a.learner(0).core().params() == b.learner(0).core().params()) << k;
    EXPECT_TRUE(a.learner(0).actor().params() == b.learner(0).actor().params()) << k;
    EXPECT_TRUE(a.learner(0).critic().params() == b.learner(0).critic().params()) << k;
    EXPECT_TRUE(a.learner(0).core_adam().v() == b.learner(0).core_adam().v()) << k;
    ASSERT_EQ(a.episodes().size(), b.episodes().size()) << k;
    for (size_t i = 0; i < a.episodes().size(); ++i) EXPECT_EQ(a.episodes()[i].returns, b.episodes()[i].returns);
  }
  // And it learned something: the core moved from its initialisation.
  const PpoLearner fresh(runs[0]->learner(0).state_size(), exp.config.ppo(),
                         hash_seed(exp.config.seed(), 0x696e6974ULL, 0));
  EXPECT_FALSE(fresh.core().params() == runs[0]->learner(0).core().params());
}

TEST(Trainer, TheFirstRolloutDoesNotDependOnTheThreadCount) {
  // Given 4 environments, when one rollout is collected on 1, 2 or 4 threads (chunks of 4, 2 and 1
  // environments), then the episodes it ends are the same: each environment samples from its own
  // stream and the policy's forward pass treats each environment's column alone. (The updates
  // that follow differ in their last bits between thread counts: see
  // PpoLearner.ShardsOverThreadsComputeTheUpdateOfOneThread.)
  auto exp = corridor_experiment();
  exp.config.mutable_ppo()->set_num_envs(4);
  exp.config.mutable_train()->set_total_steps(static_cast<std::int64_t>(exp.config.ppo().rollout_steps()) * 4);
  std::vector<std::vector<EpisodeLog>> runs;
  for (int threads : {1, 2, 4}) {
    TrainOptions opt;
    opt.progress = false;
    opt.threads = threads;
    Trainer t(exp, corridor_map(), opt);
    ASSERT_TRUE(t.run().is_ok());
    runs.push_back(t.episodes());
  }
  ASSERT_GT(runs[0].size(), 3u);
  for (size_t k = 1; k < runs.size(); ++k) {
    ASSERT_EQ(runs[k].size(), runs[0].size());
    for (size_t i = 0; i < runs[0].size(); ++i) {
      EXPECT_EQ(runs[k][i].env_steps, runs[0][i].env_steps);
      EXPECT_EQ(runs[k][i].returns, runs[0][i].returns);
      EXPECT_EQ(runs[k][i].length, runs[0][i].length);
    }
  }
}

TEST(Trainer, EpisodesAreLoggedInStepOrderWhateverTheThreads) {
  // Given 4 environments on 2 threads, when training, then the logged episodes come in the order
  // of their last step (env_steps strictly increasing), as a single thread would log them.
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(4096);
  exp.config.mutable_ppo()->set_num_envs(4);
  TrainOptions opt;
  opt.progress = false;
  opt.threads = 2;
  Trainer t(exp, corridor_map(), opt);
  ASSERT_TRUE(t.run().is_ok());
  ASSERT_GT(t.episodes().size(), 10u);
  for (size_t i = 1; i < t.episodes().size(); ++i) EXPECT_LT(t.episodes()[i - 1].env_steps, t.episodes()[i].env_steps);
}

TEST(Trainer, MacroMovesSweepTheCorridorInFewerDecisions) {
  // Given the corridor with decisions of up to 6 cells (a move stops before the wall it would hit),
  auto exp = corridor_experiment();
  exp.config.mutable_exploration()->set_move_cells(6);
  exp.config.mutable_train()->set_total_steps(8192);
  TrainOptions opt;
  opt.progress = false;
  Trainer t(exp, corridor_map(), opt);
  // when it trains on a seventh of the budget the one-cell robot needs,
  ASSERT_TRUE(t.run().is_ok());
  // then it sweeps the corridor: end to end at least, 5 world steps.
  EXPECT_GE(t.recent_success_rate(100), 0.9);
  EXPECT_GE(t.episodes().back().length, 5);
  // Same seed, same training.
  Trainer u(exp, corridor_map(), opt);
  ASSERT_TRUE(u.run().is_ok());
  EXPECT_EQ(t.learner(0).actor().params(), u.learner(0).actor().params());
  // Deciding every cell, the same budget does not suffice.
  exp.config.mutable_exploration()->set_move_cells(1);
  Trainer one(exp, corridor_map(), opt);
  ASSERT_TRUE(one.run().is_ok());
  EXPECT_LT(one.recent_success_rate(100), 0.5) << "macro " << t.recent_success_rate(100);
}

// What building a Trainer throws (BuildError's message), or "built".
std::string build_error(const ExperimentFile& e, const std::vector<std::shared_ptr<const MapModel>>& maps,
                        const TrainOptions& opt) {
  try {
    Trainer t(e, maps, opt);
  } catch (const BuildError& err) {
    return err.what();
  }
  return "built";
}

// 50 greedy episodes of robot 0's network after training.
EvalSummary greedy_run(const Trainer& t, const std::vector<std::shared_ptr<const MapModel>>& maps,
                       const config::Experiment& e) {
  TeamEnv env(maps, e);
  auto s = evaluate(env, network_policy(std::vector<Mlp<float>>{t.learner(0).actor()}, true, 3), 50, 9);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? s.value() : EvalSummary{};
}

TEST(Trainer, AFrontierTeacherTeachesTheCorridorOnABudgetPpoAloneMisses) {
  // Given a corridor explored within a cell of the robot (the frontier explorer's map needs a
  // radius to know a cell free), with the frontier explorer as a teacher,
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_exploration_radius_m(0.2);
  const std::vector<std::shared_ptr<const MapModel>> maps{
      test::model_of("##########\n#........#\n##########\n", 3.5, 0.2)};
  exp.config.mutable_train()->set_total_steps(8192);
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_FRONTIER);
  exp.config.mutable_ppo()->set_teacher_coef(5.0);
  TrainOptions opt;
  opt.progress = false;
  // trained on a budget with which PPO alone does not learn it,
  Trainer t(exp, maps, opt);
  ASSERT_TRUE(t.run().is_ok());
  // when it learns with the teacher, the robot sweeps the corridor without touching a wall,
  const auto taught = greedy_run(t, maps, exp.config);
  EXPECT_GE(taught.success_rate, 0.9);
  EXPECT_EQ(taught.wall_collision_rate, 0.0);
  // the same seed trains the same weights,
  Trainer u(exp, maps, opt);
  ASSERT_TRUE(u.run().is_ok());
  EXPECT_EQ(t.learner(0).actor().params(), u.learner(0).actor().params());
  // and without the teacher it does not.
  exp.config.mutable_ppo()->set_teacher_coef(0.0);
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_NONE);
  Trainer alone(exp, maps, opt);
  ASSERT_TRUE(alone.run().is_ok());
  EXPECT_LT(greedy_run(alone, maps, exp.config).success_rate, 0.6) << "taught " << taught.success_rate;
}

TEST(Trainer, TheExactSearchAsTeacherTeachesTheCorridorOnABudgetPpoAloneMisses) {
  // Given the corridor (every cell must be stood on) with the exact search as the teacher,
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(8192);
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_OPTIMAL);
  exp.config.mutable_ppo()->set_teacher_coef(5.0);
  TrainOptions opt;
  opt.progress = false;
  Trainer t(exp, corridor_map(), opt);
  ASSERT_TRUE(t.run().is_ok());
  // when it learns with the teacher, the greedy robot sweeps the corridor without touching a wall,
  const auto taught = greedy_run(t, corridor_map(), exp.config);
  EXPECT_GE(taught.success_rate, 0.9);
  EXPECT_EQ(taught.wall_collision_rate, 0.0);
  // and without the teacher it does not.
  exp.config.mutable_ppo()->set_teacher_coef(0.0);
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_NONE);
  Trainer alone(exp, corridor_map(), opt);
  ASSERT_TRUE(alone.run().is_ok());
  EXPECT_LT(greedy_run(alone, corridor_map(), exp.config).success_rate, 0.6) << "taught " << taught.success_rate;
}

TEST(Trainer, TheExactSearchTeachesOneRobotOnSmallMapsOnly) {
  TrainOptions opt;
  opt.progress = false;
  auto exp = corridor_experiment();
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_OPTIMAL);
  exp.config.mutable_ppo()->set_teacher_coef(1.0);
  EXPECT_TRUE(contains(build_error(exp, {test::model_of(test::open_room(9, 9))}, opt),
                       "81 reachable cells; the exact search handles at most 64"));
  exp.config.mutable_world()->set_num_robots(2);
  EXPECT_TRUE(contains(build_error(exp, corridor_map(), opt),
                       "ppo.teacher = TEACHER_OPTIMAL: the exact search is for one robot"));
}

TEST(Trainer, ATeacherRefusesMacroMoves) {
  auto exp = corridor_experiment();
  exp.config.mutable_ppo()->set_teacher(config::TEACHER_FRONTIER);
  exp.config.mutable_exploration()->set_move_cells(2);
  TrainOptions opt;
  opt.progress = false;
  const std::string error = build_error(exp, corridor_map(), opt);
  EXPECT_TRUE(contains(error, "ppo.teacher with exploration.move_cells = 2")) << error;
}

TEST(Trainer, WritesCheckpointsAndMetricsThatLoadBack) {
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(1024);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer t(exp, corridor_map(), opt);
  ASSERT_TRUE(t.run().is_ok());
  const auto path = opt.out_dir + "/robot0.ckpt";
  auto ckpt = load_checkpoint(path);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  EXPECT_EQ(ckpt->env_steps(), 1024);
  EXPECT_EQ(ckpt->robot(), 0);
  PpoLearner fresh(t.learner(0).actor().inputs(), exp.config.ppo(), 99);
  ASSERT_TRUE(restore_learner(ckpt.value(), path, fresh).is_ok());
  EXPECT_EQ(fresh.actor().params(), t.learner(0).actor().params());
  EXPECT_EQ(fresh.critic().params(), t.learner(0).critic().params());
  EXPECT_EQ(fresh.adam_steps(), t.learner(0).adam_steps());
  const auto header = test::read_file(opt.out_dir + "/episodes.csv");
  EXPECT_TRUE(contains(header, "env_steps,episode_length,exploration_rate")) << header;
  EXPECT_TRUE(contains(test::read_file(opt.out_dir + "/updates.csv"), "policy_loss,value_loss,entropy,approx_kl"));
  int event_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(opt.out_dir)) {
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) != 0) continue;
    ++event_files;
    auto records = read_tfrecords(e.path().string());
    ASSERT_TRUE(records.ok()) << records.status().message();
    EXPECT_GT(records->size(), 10u);  // file version, episodes and 4 updates of losses
  }
  EXPECT_EQ(event_files, 1);
  // Fine-tuning from it: the networks start where the checkpoint left them.
  TrainOptions again = opt;
  again.out_dir = "";
  again.init[0] = path;
  Trainer tuned(exp, corridor_map(), again);
  EXPECT_EQ(tuned.learner(0).actor().params(), t.learner(0).actor().params());
}

TEST(Trainer, ARecurrentActorSolvesTheCorridorAndItsCheckpointRunsInEvaluation) {
  // Given the corridor experiment with a GRU core under the actor,
  auto exp = corridor_experiment();
  exp.config.mutable_ppo()->mutable_network()->set_gru_hidden(8);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  // when it trains for the feedforward test's budget,
  Trainer t(exp, corridor_map(), opt);
  ASSERT_TRUE(t.learner(0).recurrent());
  ASSERT_TRUE(t.run().is_ok());
  // then it sweeps the corridor as the feedforward actor does,
  EXPECT_GE(t.recent_success_rate(100), 0.9);
  // its checkpoint holds the core, and it runs as well in an evaluation that carries the core's state
  const auto path = opt.out_dir + "/robot0.ckpt";
  const int state = t.learner(0).state_size();
  auto actor = load_policy(path, state);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  ASSERT_TRUE(actor->recurrent());
  EXPECT_EQ(actor->core.params(), t.learner(0).core().params());
  EXPECT_EQ(actor->head.params(), t.learner(0).actor().params());
  TeamEnv env(corridor_map(), exp.config);
  // (sampled as in training, and greedy): an evaluation that did not zero it at each episode's start
  // as training does, or training that did not, would not see the policy that was trained,
  for (bool greedy : {false, true}) {
    auto summary = evaluate(env, network_policy(std::vector<Actor>{actor.value()}, greedy, 1), 50, 7);
    ASSERT_TRUE(summary.ok()) << summary.status().message();
    EXPECT_GE(summary->success_rate, 0.9) << (greedy ? "greedy" : "sampling");
  }
  // programs that run feedforward policies only refuse it by name,
  auto ff = load_actor(path, state);
  ASSERT_FALSE(ff.ok());
  EXPECT_TRUE(contains(ff.status().message(), "a recurrent policy (a GRU core of 8 states)")) << ff.status().message();
  // and training resumes from it only into a recurrent learner.
  auto ckpt = load_checkpoint(path);
  ASSERT_TRUE(ckpt.ok());
  PpoLearner again(state, exp.config.ppo(), 99);
  ASSERT_TRUE(restore_learner(ckpt.value(), path, again).is_ok());
  EXPECT_EQ(again.core().params(), t.learner(0).core().params());
  EXPECT_EQ(again.core_adam().m(), t.learner(0).core_adam().m());
  PpoLearner feedforward(state, corridor_experiment().config.ppo(), 99);
  const auto refused = restore_learner(ckpt.value(), path, feedforward);
  EXPECT_TRUE(contains(refused.message(), "a recurrent policy, the experiment's actor is feedforward"))
      << refused.message();
}

TEST(Trainer, AFeedforwardActorWidensIntoARecurrentOneThatStartsDecidingAsItDid) {
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(1024);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer ff(exp, corridor_map(), opt);
  ASSERT_TRUE(ff.run().is_ok());
  auto rec = exp;
  rec.config.mutable_ppo()->mutable_network()->set_gru_hidden(6);
  TrainOptions init;
  init.progress = false;
  init.init[0] = opt.out_dir + "/robot0.ckpt";
  Trainer tuned(rec, corridor_map(), init);
  const auto& head = tuned.learner(0).actor();
  const int state = ff.learner(0).actor().inputs();
  ASSERT_EQ(head.inputs(), state + 6);
  EXPECT_EQ(Eigen::MatrixXf(head.weight(0).leftCols(state)), Eigen::MatrixXf(ff.learner(0).actor().weight(0)));
  EXPECT_TRUE(head.weight(0).rightCols(6).isZero(0));
  // Whatever the core's state, the logits are the feedforward actor's.
  Actor widened{head, tuned.learner(0).core(), {}};
  Actor::Workspace ws;
  Mlp<float>::Workspace ff_ws;
  Rng rng(4);
  std::vector<float> s(static_cast<size_t>(state)), h(6), logits(kNumActions), ff_logits(kNumActions);
  for (int trial = 0; trial < 5; ++trial) {
    for (auto& v : s) v = static_cast<float>(rng.normal());
    widened.decide(s, h, logits, ws);
    ff.learner(0).actor().forward_one(s, ff_logits, ff_ws);
    for (int a = 0; a < kNumActions; ++a)
      EXPECT_FLOAT_EQ(logits[static_cast<size_t>(a)], ff_logits[static_cast<size_t>(a)]);
    EXPECT_GT(Eigen::Map<Eigen::VectorXf>(h.data(), 6).norm(), 0.0f);  // the core runs all the same
  }
}

TEST(Trainer, AnActorWidensIntoOneWithAPointEncoderThatStartsDecidingAsItDidAndItsCheckpointActsTheSame) {
  // Given a feedforward actor trained on the corridor,
  auto exp = corridor_experiment();
  exp.config.mutable_train()->set_total_steps(1024);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer ff(exp, corridor_map(), opt);
  ASSERT_TRUE(ff.run().is_ok());
  // when an experiment with a point encoder of 3 features starts from it,
  auto pts = exp;
  pts.config.mutable_ppo()->mutable_network()->set_point_features(3);
  TrainOptions init;
  init.progress = false;
  init.out_dir = test::temp_dir();
  init.init[0] = opt.out_dir + "/robot0.ckpt";
  Trainer tuned(pts, corridor_map(), init);
  const int state = ff.learner(0).actor().inputs();
  const auto& head = tuned.learner(0).actor();
  ASSERT_EQ(head.inputs(), state + 3);
  ASSERT_EQ(tuned.learner(0).points().sets(),
            (std::vector<PointSet>{{kNumZones, pts.config.exploration().trajectory_points()}}));
  EXPECT_TRUE(head.weight(0).rightCols(3).isZero(0));
  // then whatever the points, its logits are the feedforward actor's,
  Actor widened{head, {}, tuned.learner(0).points()};
  Actor::Workspace ws;
  Mlp<float>::Workspace ff_ws;
  Rng rng(4);
  std::vector<float> s(static_cast<size_t>(state)), logits(kNumActions), ff_logits(kNumActions);
  for (int trial = 0; trial < 5; ++trial) {
    for (auto& v : s) v = static_cast<float>(rng.normal());
    widened.decide(s, {}, logits, ws);
    ff.learner(0).actor().forward_one(s, ff_logits, ff_ws);
    for (int a = 0; a < kNumActions; ++a)
      EXPECT_FLOAT_EQ(logits[static_cast<size_t>(a)], ff_logits[static_cast<size_t>(a)]);
  }
  // and once trained, its checkpoint holds the encoder and acts as the learner does.
  ASSERT_TRUE(tuned.run().is_ok());
  const auto ckpt = load_checkpoint(init.out_dir + "/robot0.ckpt");
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  ASSERT_TRUE(ckpt->has_actor_points());
  ASSERT_TRUE(ckpt->has_actor_points_adam());
  auto loaded = policy_of(ckpt.value(), "robot0.ckpt", state);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_EQ(loaded->points.params(), tuned.learner(0).points().params());
  EXPECT_GT((tuned.learner(0).points().params() - widened.points.params()).norm(), 0.0f);  // it trained the encoder
  Actor trained{tuned.learner(0).actor(), {}, tuned.learner(0).points()};
  std::vector<float> again(kNumActions);
  loaded->decide(s, {}, logits, ws);
  trained.decide(s, {}, again, ws);
  EXPECT_EQ(logits, again);
  // A learner restored from it takes the encoder and its optimiser state back; one without an
  // encoder refuses it by name.
  PpoLearner back(state, pts.config.ppo(), 9, 0, tuned.learner(0).points().sets());
  ASSERT_TRUE(restore_learner(ckpt.value(), "robot0.ckpt", back).is_ok());
  EXPECT_EQ(back.points().params(), tuned.learner(0).points().params());
  EXPECT_EQ(back.points_adam().m(), tuned.learner(0).points_adam().m());
  PpoLearner plain(state, exp.config.ppo(), 9);
  const Status refused = restore_learner(ckpt.value(), "robot0.ckpt", plain);
  EXPECT_NE(refused.message().find("robot0.ckpt: a policy with a point encoder, the experiment's actor has none"),
            std::string::npos)
      << refused.message();
}

TEST(Trainer, ASharedNetworkLearnsFromTheWholeTeamAndRunsAnyTeamSize) {
  // Given two robots in a room of two rows that one network drives (team.share_policy),
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_num_robots(2);
  exp.config.mutable_team()->set_share_policy(true);
  exp.config.mutable_exploration()->set_mask_collision_moves(true);
  const auto room = [] {
    return std::vector<std::shared_ptr<const MapModel>>{
        test::model_of("########\n#......#\n#......#\n########\n", 3.5, 0.0)};
  };
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer t(exp, room(), opt);
  EXPECT_EQ(&t.learner(0), &t.learner(1));
  EXPECT_EQ(t.learner(0).actor().inputs(), 8 + 4 * 8);
  // when it trains,
  ASSERT_TRUE(t.run().is_ok());
  double early = 0;
  for (int i = 0; i < 50; ++i) early += t.episodes()[static_cast<size_t>(i)].success ? 1.0 / 50 : 0.0;
  // then the team learns to cover the room, one checkpoint holds the network,
  EXPECT_LT(early, 0.5);
  EXPECT_GE(t.recent_success_rate(100), 0.8) << "early " << early;
  EXPECT_TRUE(std::filesystem::exists(opt.out_dir + "/robot0.ckpt"));
  EXPECT_FALSE(std::filesystem::exists(opt.out_dir + "/robot1.ckpt"));
  // and that network, as the policy of a lone robot and of a team of three, takes their states.
  for (int n : {1, 3}) {
    auto other = exp;
    other.config.mutable_world()->set_num_robots(n);
    TeamEnv env(room(), other.config);
    env.reset(5);
    for (int r = 0; r < n; ++r) EXPECT_EQ(env.state_size(r), t.learner(0).actor().inputs()) << n;
  }
  // A second network's start is refused by name.
  TrainOptions init = opt;
  init.out_dir = "";
  init.init[1] = opt.out_dir + "/robot0.ckpt";
  try {
    Trainer refused(exp, room(), init);
    ADD_FAILURE() << "--init 1 was taken with a shared network";
  } catch (const BuildError& e) {
    EXPECT_TRUE(contains(e.what(), "one network, robot 0's")) << e.what();
  }
}

TEST(Trainer, APolicyWidensIntoOneThatReadsTheMemoryAndLearnsFromIt) {
  // Given a policy trained on the corridor without a memory of what was seen,
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_exploration_radius_m(1.0);
  exp.config.mutable_train()->set_total_steps(1024);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer plain(exp, corridor_map(), opt);
  ASSERT_TRUE(plain.run().is_ok());
  // when an experiment whose state reads the memory's 2 nearest openings and 3 nearest viewpoints starts from it,
  auto with = exp;
  auto* seen = with.config.mutable_exploration()->mutable_seen();
  seen->set_viewpoints(8);
  seen->set_min_gain_m2(0.0);  // the corridor is narrow: every scan is kept
  seen->set_state_openings(2);
  seen->set_state_viewpoints(3);
  TrainOptions init;
  init.progress = false;
  init.out_dir = test::temp_dir();
  init.init[0] = opt.out_dir + "/robot0.ckpt";
  Trainer tuned(with, corridor_map(), init);
  const int state = plain.learner(0).actor().inputs();
  // then actor and critic read 10 more numbers, with zero weights to start with (it decides as before),
  ASSERT_EQ(tuned.learner(0).actor().inputs(), state + 10);
  ASSERT_EQ(tuned.learner(0).critic().inputs(), state + 10);
  EXPECT_TRUE(tuned.learner(0).actor().weight(0).rightCols(10).isZero(0));
  EXPECT_EQ(tuned.learner(0).actor().weight(0).leftCols(state), plain.learner(0).actor().weight(0));
  // and training moves those weights: the memory's points reach the networks.
  ASSERT_TRUE(tuned.run().is_ok());
  EXPECT_GT(tuned.learner(0).actor().weight(0).rightCols(10).norm(), 0.0f);
  EXPECT_GT(tuned.learner(0).critic().weight(0).rightCols(10).norm(), 0.0f);
  const auto ckpt = load_checkpoint(init.out_dir + "/robot0.ckpt");
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  EXPECT_EQ(ckpt->actor().sizes(0), state + 10);
}

// The corridor seen from 1 m with a memory of 8 viewpoints, trained for `steps` env steps.
ExperimentFile corridor_with_memory(int steps) {
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_exploration_radius_m(1.0);
  exp.config.mutable_train()->set_total_steps(steps);
  exp.config.mutable_exploration()->mutable_seen()->set_viewpoints(8);
  return exp;
}

TEST(Trainer, APolicyWidensIntoOneWithTheOpeningActionThatStartsDecidingAsItDidAndLearnsWhenToTakeIt) {
  // Given a policy trained on the corridor with a memory of what was seen,
  auto exp = corridor_with_memory(1024);
  exp.config.mutable_exploration()->mutable_seen()->set_min_gain_m2(0.0);
  exp.config.mutable_exploration()->set_mask_collision_moves(true);
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer plain(exp, corridor_map(), opt);
  ASSERT_TRUE(plain.run().is_ok());
  EXPECT_EQ(plain.opening_action_share(), 0.0);
  // when the same experiment with the opening action starts from it,
  auto with = exp;
  with.config.mutable_exploration()->mutable_seen()->set_opening_action(true);
  with.config.mutable_train()->set_total_steps(4096);
  TrainOptions init;
  init.progress = false;
  init.out_dir = test::temp_dir();
  init.init[0] = opt.out_dir + "/robot0.ckpt";
  Trainer tuned(with, corridor_map(), init);
  // then its actor has a fifth output, zero to start with, and the moves' outputs as they were,
  const auto& head = tuned.learner(0).actor();
  const int last = head.num_layers() - 1;
  ASSERT_EQ(head.sizes().back(), kActionsWithOpening);
  EXPECT_TRUE(head.weight(last).row(kOpeningAction).isZero(0));
  EXPECT_EQ(head.bias(last)(kOpeningAction), 0.0f);
  EXPECT_EQ(Eigen::MatrixXf(head.weight(last).topRows(kNumActions)),
            Eigen::MatrixXf(plain.learner(0).actor().weight(last)));
  // its robots take the opening action in some steps, and training moves its weights,
  ASSERT_TRUE(tuned.run().is_ok());
  EXPECT_GT(tuned.opening_action_share(), 0.0);
  EXPECT_LT(tuned.opening_action_share(), 1.0);
  EXPECT_GT(tuned.learner(0).actor().weight(last).row(kOpeningAction).norm(), 0.0f);
  // A bias set in the experiment starts the new output there.
  auto biased = with;
  biased.config.mutable_exploration()->mutable_seen()->set_opening_action_bias(2.5);
  TrainOptions again = init;
  again.out_dir = test::temp_dir();
  again.init[0] = opt.out_dir + "/robot0.ckpt";
  Trainer started(biased, corridor_map(), again);
  EXPECT_EQ(started.learner(0).actor().bias(last)(kOpeningAction), 2.5f);
  EXPECT_TRUE(started.learner(0).actor().weight(last).row(kOpeningAction).isZero(0));
  // and its checkpoint holds five outputs, which an experiment without the action refuses by name.
  const auto ckpt = load_checkpoint(init.out_dir + "/robot0.ckpt");
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  EXPECT_EQ(ckpt->actor().sizes(ckpt->actor().sizes_size() - 1), kActionsWithOpening);
  TrainOptions back;
  back.progress = false;
  back.init[0] = init.out_dir + "/robot0.ckpt";
  try {
    Trainer refused(exp, corridor_map(), back);
    ADD_FAILURE() << "a policy with the opening action was taken by an experiment without it";
  } catch (const BuildError& e) {
    EXPECT_TRUE(contains(e.what(), "a policy of 5 outputs (the opening action)")) << e.what();
    EXPECT_TRUE(contains(e.what(), "exploration.seen.opening_action")) << e.what();
  }
}

TEST(Trainer, TheOpeningActionTrainsTheSameToTheBitWithTheSameSeed) {
  auto exp = corridor_with_memory(2048);
  exp.config.mutable_exploration()->mutable_seen()->set_opening_action(true);
  auto train = [&] {
    TrainOptions opt;
    opt.progress = false;
    Trainer t(exp, corridor_map(), opt);
    EXPECT_TRUE(t.run().is_ok());
    return std::pair{Eigen::VectorXf(t.learner(0).actor().params()), t.opening_action_share()};
  };
  const auto a = train(), b = train();
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
}

TEST(Trainer, ACentralisedCriticSeesTheTeamAndTheActorStaysDecentralised) {
  // Given two robots of one network in a room of two rows, with team.centralized_critic,
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_num_robots(2);
  exp.config.mutable_team()->set_share_policy(true);
  exp.config.mutable_team()->set_centralized_critic(true);
  exp.config.mutable_exploration()->set_mask_collision_moves(true);
  const auto room = [] {
    return std::vector<std::shared_ptr<const MapModel>>{
        test::model_of("########\n#......#\n#......#\n########\n", 3.5, 0.0)};
  };
  TrainOptions opt;
  opt.progress = false;
  opt.out_dir = test::temp_dir();
  Trainer t(exp, room(), opt);
  // the actor takes the robot's state and the critic that state and the team's;
  EXPECT_EQ(t.learner(0).actor().inputs(), 8 + 4 * 8);
  EXPECT_EQ(t.learner(0).critic().inputs(), 8 + 4 * 8 + kTeamStateFeatures);
  // when it trains, the team learns to cover the room
  ASSERT_TRUE(t.run().is_ok());
  EXPECT_GE(t.recent_success_rate(100), 0.8);
  // and the checkpoint's actor is a policy any robot runs without the team's state.
  const auto ckpt = load_checkpoint(opt.out_dir + "/robot0.ckpt");
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  EXPECT_EQ(ckpt->actor().sizes(0), 8 + 4 * 8);
  EXPECT_EQ(ckpt->critic().sizes(0), 8 + 4 * 8 + kTeamStateFeatures);
  // Fine-tuning from a checkpoint without it widens the critic: the same values to start with.
  TrainOptions plain_opt = opt;
  plain_opt.out_dir = test::temp_dir();
  auto plain = exp;
  plain.config.mutable_team()->set_centralized_critic(false);
  plain.config.mutable_train()->set_total_steps(512);
  Trainer p(plain, room(), plain_opt);
  ASSERT_TRUE(p.run().is_ok());
  TrainOptions from = opt;
  from.out_dir = "";
  from.init[0] = plain_opt.out_dir + "/robot0.ckpt";
  Trainer widened(exp, room(), from);
  const auto narrow = load_checkpoint(plain_opt.out_dir + "/robot0.ckpt");
  ASSERT_TRUE(narrow.ok());
  Mlp<float> narrow_critic(std::vector<int>(narrow->critic().sizes().begin(), narrow->critic().sizes().end()));
  ASSERT_TRUE(restore_network(narrow->critic(), "critic", narrow_critic).is_ok());
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(narrow_critic.inputs(), 3);
  Eigen::MatrixXf wide_x(widened.learner(0).critic().inputs(), 3);
  wide_x << x, Eigen::MatrixXf::Random(kTeamStateFeatures, 3);
  Mlp<float>::Cache a, b;
  EXPECT_TRUE(narrow_critic.forward(x, a).isApprox(widened.learner(0).critic().forward(wide_x, b)));
}

TEST(Trainer, TeamSizesDrawnPerEpisodeAllTrainTheOneNetwork) {
  // With and without a centralised critic (whose pooled rollout changes size with the teams).
  for (const bool central : {false, true}) {
    SCOPED_TRACE(central ? "centralised critic" : "own-state critic");
    // Given teams of 1 to 3 robots drawn per episode in a room of two rows, one shared network,
    auto exp = corridor_experiment();
    exp.config.mutable_team()->set_share_policy(true);
    exp.config.mutable_team()->set_min_robots(1);
    exp.config.mutable_team()->set_max_robots(3);
    exp.config.mutable_team()->set_centralized_critic(central);
    exp.config.mutable_exploration()->set_mask_collision_moves(true);
    ASSERT_TRUE(validate_experiment(exp.config, "exp").is_ok());
    TrainOptions opt;
    opt.progress = false;
    opt.out_dir = test::temp_dir();
    Trainer t(exp, {test::model_of("########\n#......#\n#......#\n########\n", 3.5, 0.0)}, opt);
    // when it trains,
    ASSERT_TRUE(t.run().is_ok());
    // then episodes of every size ran, each logged with its own team, and the team learned.
    std::set<size_t> sizes;
    for (const auto& e : t.episodes()) {
      sizes.insert(e.path_length_m.size());
      ASSERT_EQ(e.returns.size(), e.path_length_m.size());
    }
    EXPECT_EQ(sizes, (std::set<size_t>{1, 2, 3}));
    double early = 0;
    for (int i = 0; i < 50; ++i) early += t.episodes()[static_cast<size_t>(i)].success ? 1.0 / 50 : 0.0;
    EXPECT_LT(early, 0.5);
    EXPECT_GE(t.recent_success_rate(100), 0.8) << "early " << early;
    const auto csv = test::read_file(opt.out_dir + "/episodes.csv");
    EXPECT_TRUE(contains(csv, "return_2,path_length_m_2")) << csv.substr(0, 200);
    EXPECT_TRUE(contains(csv, ",,\n")) << "a lone robot's row leaves the other slots empty";
  }
}

TEST(Checkpoint, TruncatedWrongVersionAndWrongShapeAreRefused) {
  const auto dir = test::temp_dir();
  PpoLearner learner(20, config::PpoConfig{}, 1);
  const auto ckpt = make_checkpoint(learner, 0, config::Experiment{}, 10, 1);
  ASSERT_TRUE(save_checkpoint(ckpt, dir + "/ok.ckpt").is_ok());
  std::string bytes = test::read_file(dir + "/ok.ckpt");
  test::write_file(dir + "/cut.ckpt", bytes.substr(0, bytes.size() / 2));
  auto cut = load_checkpoint(dir + "/cut.ckpt");
  ASSERT_FALSE(cut.ok());
  EXPECT_TRUE(contains(cut.status().message(), "cut.ckpt")) << cut.status().message();
  auto v2 = ckpt;
  v2.set_schema_version(2);
  ASSERT_TRUE(save_checkpoint(v2, dir + "/v2.ckpt").is_ok());
  EXPECT_TRUE(contains(load_checkpoint(dir + "/v2.ckpt").status().message(), "schema version 2"));
  auto short_params = ckpt;
  short_params.mutable_actor()->mutable_params()->RemoveLast();
  ASSERT_TRUE(save_checkpoint(short_params, dir + "/short.ckpt").is_ok());
  EXPECT_TRUE(contains(load_checkpoint(dir + "/short.ckpt").status().message(), "parameters"));
  PpoLearner other(30, config::PpoConfig{}, 1);
  const auto s = restore_learner(ckpt, dir + "/ok.ckpt", other);
  ASSERT_FALSE(s.is_ok());
  EXPECT_TRUE(contains(s.message(), "has shape 20-64-64-4, expected 30-64-64-4")) << s.message();
  EXPECT_TRUE(contains(load_checkpoint(dir + "/none.ckpt").status().message(), "cannot open"));
}

TEST(Checkpoint, AtomicWriteLeavesNoTemporaryFile) {
  const auto dir = test::temp_dir();
  ASSERT_TRUE(write_file_atomically(dir + "/f", "one").is_ok());
  ASSERT_TRUE(write_file_atomically(dir + "/f", "two").is_ok());
  EXPECT_EQ(test::read_file(dir + "/f"), "two");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_FALSE(write_file_atomically("/nonexistent/dir/f", "x").is_ok());
}

TEST(Trainer, AFixedRobotWithoutPolicyIsRefused) {
  auto exp = corridor_experiment();
  exp.config.mutable_world()->set_num_robots(2);
  exp.config.add_robot();
  exp.config.add_robot()->set_learn(false);
  TrainOptions opt;
  opt.progress = false;
  const std::string error = build_error(exp, corridor_map(), opt);
  EXPECT_TRUE(contains(error, "robot 1 does not learn but has no policy")) << error;
}

}  // namespace
}  // namespace mapless

namespace mapless {
namespace {

TEST(Checkpoint, AOneRobotPolicyWidensToAListeningRobotWithTheSameOutputs) {
  PpoLearner single(108, config::PpoConfig{}, 3);
  const auto ckpt = make_checkpoint(single, 0, config::Experiment{}, 0, 0);
  PpoLearner wide(208, config::PpoConfig{}, 4);
  ASSERT_TRUE(restore_network_widening(ckpt.actor(), "actor", wide.actor()).is_ok());
  ASSERT_TRUE(restore_network_widening(ckpt.critic(), "critic", wide.critic()).is_ok());
  Rng rng(1);
  std::vector<float> x(208);
  for (auto& v : x) v = static_cast<float>(rng.normal());
  std::vector<float> a(4), b(4);
  Mlp<float>::Workspace w1, w2;
  single.actor().forward_one(std::span<const float>(x.data(), 108), a, w1);
  wide.actor().forward_one(x, b, w2);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[static_cast<size_t>(i)], b[static_cast<size_t>(i)], 1e-5);
  PpoLearner other_hidden(
      208,
      [] {
        config::PpoConfig c;
        c.mutable_network()->add_hidden(32);
        return c;
      }(),
      4);
  EXPECT_FALSE(restore_network_widening(ckpt.actor(), "actor", other_hidden.actor()).is_ok());
}

}  // namespace
}  // namespace mapless
