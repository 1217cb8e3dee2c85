// In-process benchmarks of the cores: world step, laser, zones, trajectories, state, policy
// forward, PPO update, end-to-end training. Run by deploy/bench.sh; figures in docs/performance.md.
#include <benchmark/benchmark.h>

#include <functional>

#include <memory>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/common/config.hpp"
#include "mapless/trainer/ppo.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless/trainer/trainer.hpp"

namespace mapless {
namespace {

std::string source(const std::string& rel) { return std::string(MAPLESS_SOURCE_DIR) + "/" + rel; }

std::vector<std::shared_ptr<const MapModel>> reference_map(double radius = 2.0) {
  return value_or_throw(load_map_models({source("simulator/maps/seed/reference.txt")}, 3.5, radius));
}

// An open room of w x h cells with a wall border and a few pillars, for the scaling runs.
std::vector<std::shared_ptr<const MapModel>> room_map(int w, int h) {
  std::string text(static_cast<size_t>(w), '#');
  text += '\n';
  for (int y = 1; y < h - 1; ++y) {
    std::string row(static_cast<size_t>(w), '.');
    row.front() = row.back() = '#';
    for (int x = 5; x < w - 1; x += 10) {
      if (y % 10 == 5) row[static_cast<size_t>(x)] = '#';
    }
    text += row + '\n';
  }
  text += std::string(static_cast<size_t>(w), '#') + '\n';
  auto grid = value_or_throw(parse_ascii_map(text, "room"));
  return {std::make_shared<const MapModel>(std::move(grid), std::make_shared<const RayTable>(3.5), 2.0)};
}

config::WorldConfig world_of(int robots) {
  config::WorldConfig w;
  w.set_num_robots(robots);
  w.set_success_rate(1.0);
  w.set_max_episode_steps(1000000);
  return w;
}

// World step with N robots taking random-walk moves; counts robot-steps. Maps over
// MapModel::kEagerCells are cached lazily: every cell is asked for once first (not timed), so that
// the steady step is measured, not the building of the cache (bench world measures a cold start).
void BM_WorldStep(benchmark::State& state, std::vector<std::shared_ptr<const MapModel>> maps) {
  const int robots = static_cast<int>(state.range(0));
  for (const auto& m : maps) {
    if (m->cache_stats().uncached_lookups == 0 && m->num_reachable() > MapModel::kEagerCells) {
      CellScratch scratch;
      for (int c : m->reachable_cells()) benchmark::DoNotOptimize(m->cell(c, scratch).scan_m);
    }
  }
  World world(maps, world_of(robots), {});
  world.reset(1);
  const ZoneEncoder enc(config::ZoneConfig{});
  Rng rng(2);
  std::vector<Action> actions(static_cast<size_t>(robots));
  for (auto _ : state) {
    for (int r = 0; r < robots; ++r)
      actions[static_cast<size_t>(r)] =
          random_walk_action(enc.encode(world.last().robots[static_cast<size_t>(r)].scan), rng);
    if (!world.step(actions).is_ok() || world.last().done) world.reset(rng.next_u64());
    benchmark::DoNotOptimize(world.last().team_exploration_rate);
  }
  state.SetItemsProcessed(state.iterations() * robots);
  state.counters["robot_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * robots), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_WorldStep, reference, reference_map())->Arg(1)->Arg(2)->Arg(8);
BENCHMARK_CAPTURE(BM_WorldStep, room_40x25, room_map(40, 25))->Arg(1)->Arg(8);
BENCHMARK_CAPTURE(BM_WorldStep, room_100x60, room_map(100, 60))->Arg(1)->Arg(8);
BENCHMARK_CAPTURE(BM_WorldStep, room_400x250, room_map(400, 250))->Arg(1)->Arg(8);

// The laser alone: 360 Bresenham rays walked from a cell (what the cache saves at each step).
void BM_LaserCastUncached(benchmark::State& state) {
  auto maps = reference_map();
  const MapModel& m = *maps[0];
  const auto cells = m.reachable_cells();
  LaserScan scan;
  size_t i = 0;
  for (auto _ : state) {
    const int c = cells[i++ % cells.size()];
    const int x = c % m.grid().width, y = c / m.grid().width;
    for (int b = 0; b < kNumBeams; ++b) {
      const auto offs = m.rays().offsets(b);
      const auto dist = m.rays().distances_m(b);
      float r = 3.5f;
      for (size_t k = 0; k < offs.size(); ++k) {
        if (!m.grid().is_free(x + offs[k].x, y + offs[k].y)) {
          r = dist[k];
          break;
        }
      }
      scan[static_cast<size_t>(b)] = r;
    }
    benchmark::DoNotOptimize(scan);
  }
}
BENCHMARK(BM_LaserCastUncached);

// Reading Nav2's warehouse (1006 x 1674 pixels of 0.03 m) onto the grid, as `mapless eval --map`
// does before a run: the YAML, the image, the resampling; with arg 1 also the cleaning (specks
// below 0.01 m^2, gaps up to 0.3 m).
void BM_LoadWarehouseMap(benchmark::State& state) {
  MapReading reading;
  if (state.range(0) != 0) {
    reading.remove_specks_below_m2 = 0.01;
    reading.close_gaps_up_to_m = 0.3;
  }
  const std::string path = source("simulator/maps/nav2/warehouse.yaml");
  for (auto _ : state) benchmark::DoNotOptimize(value_or_throw(load_map(path, reading)));
}
BENCHMARK(BM_LoadWarehouseMap)->ArgNames({"cleaned"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_ZoneEncoding(benchmark::State& state) {
  auto maps = reference_map();
  const auto scan = maps[0]->static_scan(maps[0]->reachable_cells()[100]);
  const ZoneEncoder enc(config::ZoneConfig{});
  for (auto _ : state) benchmark::DoNotOptimize(enc.encode(scan));
}
BENCHMARK(BM_ZoneEncoding);

void BM_TrajectoryPush(benchmark::State& state) {
  const auto method = static_cast<config::TrajectoryMethod>(state.range(0));
  Trajectory t(50, method);
  t.reset({0, 0});
  Rng rng(1);
  float x = 0;
  for (auto _ : state) {
    t.push({x += 0.2f, 0.0f}, rng);
    benchmark::DoNotOptimize(t.values().data());
  }
  state.SetLabel(config::TrajectoryMethod_Name(method));
}
BENCHMARK(BM_TrajectoryPush)->Arg(config::DROP_RANDOM)->Arg(config::FIFO)->Arg(config::MERGE_LAST);

// State assembly of robot 0 with N robots (zones, own trajectory, the others merged), each other
// robot with a path of its own (50 points no other robot has, as in a team that spreads out).
void BM_StateAssembly(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  config::ExplorationConfig c;
  ExplorationModule m(c, robots, 0);
  LaserScan scan;
  scan.fill(3.5f);
  m.reset(scan, {}, 1);
  std::vector<float> other(100);
  Rng rng(1);
  for (int j = 1; j < robots; ++j) {
    for (auto& v : other) v = static_cast<float>(rng.uniform01() * 8);
    m.receive(j, other);
  }
  for (auto _ : state) benchmark::DoNotOptimize(m.state().data());
}
BENCHMARK(BM_StateAssembly)->Arg(1)->Arg(2)->Arg(8);

// Actor forward: 108 or 208 inputs, 64-64 hidden, 4 outputs; batch 1 (forward_one) or 512.
void BM_PolicyForward(benchmark::State& state) {
  const int inputs = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  Mlp<float> actor({inputs, 64, 64, 4});
  Rng rng(1);
  actor.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(inputs, batch);
  Mlp<float>::Cache cache;
  Mlp<float>::Workspace ws;
  std::vector<float> out(4);
  for (auto _ : state) {
    if (batch == 1) {
      actor.forward_one({x.data(), static_cast<size_t>(inputs)}, out, ws);
      benchmark::DoNotOptimize(out.data());
    } else {
      benchmark::DoNotOptimize(actor.forward(x, cache).data());
    }
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_PolicyForward)->Args({108, 1})->Args({208, 1})->Args({108, 512})->Args({208, 512});

// One decision of the general explorer's actor (208 inputs, 64-64 hidden, 4 outputs) as an agent
// makes it (Actor::decide, allocation-free): feedforward (core 0) or with a GRU core of 32 or 64
// states under it, which also reads the state and carries its own.
void BM_ActorDecide(benchmark::State& state) {
  const int inputs = 208, core = static_cast<int>(state.range(0));
  Actor actor{Mlp<float>({inputs + core, 64, 64, 4}), core > 0 ? Gru<float>(inputs, core) : Gru<float>(), {}};
  Rng rng(1);
  actor.head.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  if (core > 0) actor.core.init_uniform(rng);
  Eigen::VectorXf x = Eigen::VectorXf::Random(inputs);
  std::vector<float> h(static_cast<size_t>(core), 0.0f), logits(4);
  Actor::Workspace ws;
  for (auto _ : state) {
    actor.decide({x.data(), static_cast<size_t>(inputs)}, h, logits, ws);
    benchmark::DoNotOptimize(logits.data());
  }
  state.counters["params"] = static_cast<double>(actor.head.num_params() + actor.core.num_params());
}
BENCHMARK(BM_ActorDecide)->ArgNames({"core"})->Arg(0)->Arg(32)->Arg(64);

// The same decision with a point encoder of `points` tanh units (ppo.network.point_features) over
// the state's two sets of 50 trajectory points: the MLP then reads the state and 2 x points features.
void BM_ActorDecidePoints(benchmark::State& state) {
  const int inputs = 208, features = static_cast<int>(state.range(0));
  Actor actor{Mlp<float>({inputs + 2 * features, 64, 64, 4}), {}, PointEncoder<float>({{8, 50}, {108, 50}}, features)};
  Rng rng(1);
  actor.head.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  actor.points.init_orthogonal(rng);
  Eigen::VectorXf x = Eigen::VectorXf::Random(inputs);
  std::vector<float> logits(4);
  Actor::Workspace ws;
  for (auto _ : state) {
    actor.decide({x.data(), static_cast<size_t>(inputs)}, {}, logits, ws);
    benchmark::DoNotOptimize(logits.data());
  }
  state.counters["params"] = static_cast<double>(actor.head.num_params() + actor.points.num_params());
}
BENCHMARK(BM_ActorDecidePoints)->ArgNames({"points"})->Arg(16);

// One PPO update of a 512-transition rollout: 4 epochs x 4 minibatches of 128, actor and critic,
// each minibatch in one shard per thread.
void BM_PpoUpdate(benchmark::State& state) {
  const int inputs = static_cast<int>(state.range(0));
  WorkerPool pool(static_cast<int>(state.range(1)));
  config::PpoConfig cfg;
  PpoLearner learner(inputs, cfg, 1);
  Rollout ro;
  ro.resize(inputs, 512);
  ro.states = Eigen::MatrixXf::Random(inputs, 512);
  Rng rng(2);
  for (int i = 0; i < 512; ++i) {
    ro.actions[static_cast<size_t>(i)] = static_cast<int>(rng.uniform_int(4));
    ro.logprobs(i) = -1.386f;
    ro.values(i) = 0.0f;
    ro.advantages(i) = static_cast<float>(rng.normal());
    ro.returns(i) = static_cast<float>(rng.normal());
  }
  for (auto _ : state) benchmark::DoNotOptimize(learner.update(ro, 2.5e-4, rng, &pool).policy_loss);
  state.SetItemsProcessed(state.iterations() * 512);
}
BENCHMARK(BM_PpoUpdate)
    ->ArgNames({"inputs", "threads"})
    ->Args({108, 1})
    ->Args({108, 2})
    ->Args({208, 1})
    ->Args({208, 2})
    ->Unit(benchmark::kMillisecond);

// The general explorer's largest matrix product in PPO's update, on one thread: a first layer
// (64 x 232 weights) times one shard's minibatch of states (232 x 940: 7,500 transitions in 4
// minibatches over 2 threads). Its multiply-adds a second bound how fast the update can run here.
void BM_UpdateProduct(benchmark::State& state) {
  const Eigen::MatrixXf w = Eigen::MatrixXf::Random(64, 232), x = Eigen::MatrixXf::Random(232, 940);
  Eigen::MatrixXf y(64, 940);
  for (auto _ : state) {
    y.noalias() = w * x;
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.counters["gmac_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 64.0 * 232.0 * 940.0 / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_UpdateProduct)->Unit(benchmark::kMicrosecond);

// The machine's own ceiling for threads: the same floating-point loop on each of the pool's
// threads, sharing nothing (each its own accumulators in registers), against one thread. No
// training ratio of two threads can beat this one's on the same machine.
void BM_IndependentLoops(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  WorkerPool pool(threads);
  constexpr int kSteps = 1 << 20;
  std::vector<double> sink(static_cast<size_t>(threads));
  for (auto _ : state) {
    pool.run_each([&](int t) {
      double a[8];
      for (int k = 0; k < 8; ++k) a[k] = 1.0 + 0.01 * (k + t);
      for (int i = 0; i < kSteps; ++i) {
        for (double& x : a) x = x * 0.9999999 + 1e-7;
      }
      double sum = 0;
      for (double x : a) sum += x;
      sink[static_cast<size_t>(t)] = sum;
    });
    benchmark::DoNotOptimize(sink.data());
  }
  state.counters["loops_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * threads, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IndependentLoops)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Trains a fresh Trainer from `file` on the maps that `maps` gives (called inside the timed loop)
// once per iteration; reports env steps per second.
template <class Maps>
void run_training(benchmark::State& state, const ExperimentFile& file, const Maps& maps, const TrainOptions& opt) {
  std::int64_t steps = 0;
  for (auto _ : state) {
    Trainer t(file, maps(), opt);
    benchmark::DoNotOptimize(t.run().is_ok());
    steps += t.env_steps();
  }
  state.counters["env_steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

// End to end: in-process PPO training on the reference map (rollouts and updates), env steps,
// against the number of environments stepped between updates (ppo.num_envs; the shipped
// experiments use 4), and against threads (train.threads). The same 51,200 env steps each time:
// fewer, larger updates with more envs.
void BM_TrainReference(benchmark::State& state) {
  auto file = value_or_throw(load_experiment(source("deploy/experiments/reference.pbtxt")));
  file.config.clear_robot();
  file.config.mutable_ppo()->set_num_envs(static_cast<int>(state.range(0)));
  TrainOptions opt;
  opt.progress = false;
  opt.threads = static_cast<int>(state.range(1));
  opt.total_steps = 128 * 4 * 100;
  run_training(state, file, [] { return reference_map(); }, opt);
}
BENCHMARK(BM_TrainReference)
    ->ArgNames({"envs", "threads"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({4, 1})
    ->Args({8, 1})
    ->Args({16, 1})
    ->Args({4, 2})
    ->Args({8, 2})
    ->Args({16, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// The general explorer's training (deploy/experiments/general.pbtxt: one shared network of 208
// inputs, teams of 1 to 8 drawn per episode, 16 envs) on the first 8 of its generated buildings
// (20 x 15 to 120 x 80), fresh networks, against threads: 16 x 128 x 20 = 40,960 env steps each
// time, rollouts and updates.
// The general experiment changed by `change`, trained `threads` threads from fresh networks for
// 40,960 env steps on the first 8 of its generated buildings.
void train_general(benchmark::State& state, int threads, const std::function<void(config::Experiment&)>& change) {
  static const auto file = [] {
    auto f = value_or_throw(load_experiment(source("deploy/experiments/general.pbtxt")));
    f.config.clear_robot();
    return f;
  }();
  static const auto maps = [] {
    std::vector<std::string> generated;
    for (const auto& m : file.map_files) {
      if (is_generated_map_name(m) && generated.size() < 8) generated.push_back(m);
    }
    return value_or_throw(load_map_models(generated, file.config.world().laser_range_m(), file.config.world().exploration_radius_m()));
  }();
  TrainOptions opt;
  opt.progress = false;
  opt.threads = threads;
  opt.total_steps = 16 * 128 * 20;
  auto changed = file;
  change(changed.config);
  run_training(state, changed, [] { return maps; }, opt);
}

void BM_TrainGeneral(benchmark::State& state) {
  train_general(state, static_cast<int>(state.range(0)), [&](config::Experiment& e) {
    e.mutable_ppo()->mutable_network()->set_gru_hidden(static_cast<int>(state.range(1)));
  });
}
// core: the GRU states of a recurrent actor (ppo.network.gru_hidden; 0 = feedforward).
BENCHMARK(BM_TrainGeneral)
    ->ArgNames({"threads", "core"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 32})
    ->Args({2, 32})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// The same with a point encoder of `points` tanh units (ppo.network.point_features).
void BM_TrainGeneralPoints(benchmark::State& state) {
  train_general(state, static_cast<int>(state.range(0)), [&](config::Experiment& e) {
    e.mutable_ppo()->mutable_network()->set_point_features(static_cast<int>(state.range(1)));
  });
}
BENCHMARK(BM_TrainGeneralPoints)->ArgNames({"threads", "points"})->Args({2, 16})->Unit(benchmark::kMillisecond)->Iterations(3);

// The same with a memory of what was seen of `viewpoints` (48 of them in each message, 32
// openings), its 16 nearest openings and 16 nearest viewpoints in the state: what the memory's
// keep, opening and merge rules cost in training (viewpoints 0: no memory, the general state).
void BM_TrainGeneralMemory(benchmark::State& state) {
  const int k = static_cast<int>(state.range(1));
  train_general(state, static_cast<int>(state.range(0)), [&](config::Experiment& e) {
    if (k == 0) return;
    auto* seen = e.mutable_exploration()->mutable_seen();
    seen->set_viewpoints(k);
    seen->set_broadcast_viewpoints(std::min(k, 48));
    seen->set_state_openings(16);
    seen->set_state_viewpoints(16);
  });
}
BENCHMARK(BM_TrainGeneralMemory)
    ->ArgNames({"threads", "viewpoints"})
    ->Args({2, 0})
    ->Args({2, 32})
    ->Args({2, 128})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace mapless

// The training benchmarks run as `mapless train` does, with the allocator keeping freed memory.
int main(int argc, char** argv) {
  mapless::keep_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
