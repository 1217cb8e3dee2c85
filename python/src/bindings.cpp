// The Python module's core (_mapless): a thin binding over the team environment, the exploration
// and communication modules it runs, and the policy files. No logic of its own beyond checking
// what Python hands it: mapless/__init__.py puts the PettingZoo and Gymnasium faces on it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapless/agent/policy_file.hpp"
#include "mapless/common/config.hpp"
#include "mapless/common/rng.hpp"
#include "mapless/simulator/map_model.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/render.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless/trainer/worker_pool.hpp"

namespace py = pybind11;

namespace mapless {
namespace {

// An experiment file read for Python: its config (robots overridden) and its maps, loaded once.
struct Loaded {
  config::Experiment config;
  std::vector<std::shared_ptr<const MapModel>> maps;
  std::string name;
};

Loaded load(const std::string& path, int robots, const std::optional<std::string>& map) {
  auto e = load_experiment(path);
  if (!e.ok()) throw std::invalid_argument(e.status().message());
  Loaded out;
  out.config = e->config;
  out.name = e->config.name();
  if (robots != 0) {
    if (robots < 1 || robots > 16)
      throw std::invalid_argument("robots = " + std::to_string(robots) + ": expected 1 to 16");
    out.config.mutable_world()->set_num_robots(robots);
  }
  std::vector<std::string> paths = e->map_files;
  if (map) {
    auto resolved = resolve_map_paths({*map}, "", "map");
    if (!resolved.ok()) throw std::invalid_argument(resolved.status().message());
    paths = std::move(resolved).value();
  }
  auto models = load_world_maps(paths, out.config.world(), false);
  if (!models.ok()) throw std::invalid_argument(models.status().message());
  out.maps = std::move(models).value();
  return out;
}

// The moves of an (n,) or (envs, n) array of integers, checked: shape and range.
void read_actions(const py::array& a, const std::vector<py::ssize_t>& shape, std::vector<Action>& out) {
  if (a.ndim() != static_cast<py::ssize_t>(shape.size())) {
    throw std::invalid_argument("actions: an array of " + std::to_string(shape.size()) +
                                " dimension(s) expected, got " + std::to_string(a.ndim()));
  }
  for (size_t d = 0; d < shape.size(); ++d) {
    if (a.shape(static_cast<py::ssize_t>(d)) != shape[d]) {
      std::string want, got;
      for (size_t k = 0; k < shape.size(); ++k) {
        want += (k ? ", " : "") + std::to_string(shape[k]);
        got += (k ? ", " : "") + std::to_string(a.shape(static_cast<py::ssize_t>(k)));
      }
      throw std::invalid_argument("actions: shape (" + want + ") expected, got (" + got + ")");
    }
  }
  if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') {
    throw std::invalid_argument(std::string("actions: integers expected (moves 0 to 3), got dtype ") +
                                py::str(a.dtype()).cast<std::string>());
  }
  const auto moves = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const std::int64_t* p = moves.data();
  out.resize(static_cast<size_t>(moves.size()));
  for (py::ssize_t i = 0; i < moves.size(); ++i) {
    if (p[i] < 0 || p[i] >= kNumActions) {
      throw std::out_of_range("actions: move " + std::to_string(p[i]) + " at index " + std::to_string(i) +
                              " is outside [0, 4) (0 = +x, 1 = -x, 2 = +y, 3 = -y)");
    }
    out[static_cast<size_t>(i)] = static_cast<Action>(p[i]);
  }
}

// The moves `bits` allows (bit a = move a) as kNumActions numbers, 1 = allowed, into `out`.
void write_mask(std::uint8_t bits, std::int8_t* out) {
  for (int a = 0; a < kNumActions; ++a) out[a] = static_cast<std::int8_t>((bits >> a) & 1u);
}

void check_ok(const Status& s) {
  if (!s.is_ok()) throw std::runtime_error(s.message());
}

// One team environment (ParallelEnv's core).
class Team {
 public:
  // `seed` none: the experiment's, as `mapless eval` takes it.
  Team(const std::string& path, int robots, const std::optional<std::string>& map, std::optional<std::uint64_t> seed)
      : loaded_(load(path, robots, map)),
        env_(std::make_unique<TeamEnv>(loaded_.maps, loaded_.config)),
        seed_(seed.value_or(loaded_.config.seed())) {}

  // Episode k of stream `seed` (as `mapless eval --seed`: its episode k has hash_seed(seed, k)). A
  // seed starts the stream afresh: a new team, whose loss models count episodes from 0 again.
  void reset(std::optional<std::uint64_t> seed) {
    if (seed) {
      seed_ = *seed;
      episode_ = 0;
      env_ = std::make_unique<TeamEnv>(loaded_.maps, loaded_.config);
    }
    env_->reset(hash_seed(seed_, episode_++));
    ended_ = false;
    paths_.assign(static_cast<size_t>(env_->num_robots()), {});
    for (int r = 0; r < env_->num_robots(); ++r) paths_[static_cast<size_t>(r)].push_back(env_->world().cell(r));
  }

  void step(const py::array& actions) {
    if (ended_) throw std::runtime_error("step() after the episode ended: call reset()");
    read_actions(actions, {env_->num_robots()}, actions_);
    Status s;
    {
      py::gil_scoped_release release;
      s = env_->step(actions_);
    }
    check_ok(s);
    ended_ = env_->last().done;
    for (int r = 0; r < env_->num_robots(); ++r) paths_[static_cast<size_t>(r)].push_back(env_->world().cell(r));
  }

  int robots() const { return env_->num_robots(); }
  int state_size(int r) const { return env_->state_size(check_robot(r)); }
  py::array_t<float> state(int r) const {
    const auto s = env_->state(check_robot(r));
    return py::array_t<float>(static_cast<py::ssize_t>(s.size()), s.data());
  }
  py::array_t<std::int8_t> mask(int r) const {
    py::array_t<std::int8_t> out(kNumActions);
    write_mask(env_->module(check_robot(r)).action_mask(), out.mutable_data());
    return out;
  }
  py::dict robot(int r) const {
    const RobotStep& s = env_->last().robots[static_cast<size_t>(check_robot(r))];
    py::dict d;
    d["reward"] = s.reward;
    d["new_cells"] = s.new_cells;
    d["collided"] = s.collided;
    d["hit_robot"] = s.hit_robot;
    d["cell"] = py::make_tuple(s.cell.x, s.cell.y);
    d["pose"] = py::make_tuple(s.pose.x_m, s.pose.y_m, s.pose.theta_rad);
    d["path_length_m"] = s.path_length_m;
    return d;
  }
  py::dict team() const {
    const StepResult& s = env_->last();
    py::dict d;
    d["step"] = s.step;
    d["exploration_rate"] = s.team_exploration_rate;
    d["done"] = s.done;
    d["success"] = s.success;
    d["truncated"] = s.truncated;
    d["map"] = env_->world().map().grid().source;
    d["message_bytes"] = env_->module(0).message_bytes();
    return d;
  }
  py::array_t<std::uint8_t> render(int cell_px) const {
    if (cell_px < 1 || cell_px > 64)
      throw std::invalid_argument("cell_px = " + std::to_string(cell_px) + ": expected 1 to 64");
    const Image img = render_world(env_->world(), paths_, cell_px);
    py::array_t<std::uint8_t> out({img.height, img.width, 3});
    std::copy(img.rgb.begin(), img.rgb.end(), out.mutable_data());
    return out;
  }
  std::string name() const { return loaded_.name; }
  std::uint64_t seed() const { return seed_; }

 private:
  int check_robot(int r) const {
    if (r < 0 || r >= env_->num_robots()) {
      throw std::out_of_range("robot " + std::to_string(r) + " is outside [0, " + std::to_string(env_->num_robots()) +
                              ")");
    }
    return r;
  }
  Loaded loaded_;
  std::unique_ptr<TeamEnv> env_;
  std::uint64_t seed_;
  std::uint64_t episode_ = 0;
  bool ended_ = true;
  std::vector<Action> actions_;
  std::vector<std::vector<Cell>> paths_;
};

// Many team environments stepped together, on `threads` threads with the GIL released, into
// buffers that numpy arrays view without a copy (VectorEnv's core). Autoreset in the same step:
// an environment whose episode ended is reset at once; its last observations go to
// final_observations, and the returned observations are the next episode's first.
class Vector {
 public:
  Vector(const std::string& path, int num_envs, int robots, const std::optional<std::string>& map,
         std::optional<std::uint64_t> seed, int threads)
      : loaded_(load(path, robots, map)), pool_(check_threads(threads)), seed_(seed.value_or(loaded_.config.seed())) {
    if (num_envs < 1 || num_envs > 4096)
      throw std::invalid_argument("num_envs = " + std::to_string(num_envs) + ": expected 1 to 4096");
    for (int e = 0; e < num_envs; ++e) envs_.push_back(std::make_unique<TeamEnv>(loaded_.maps, loaded_.config));
    robots_ = envs_[0]->num_robots();
    state_ = envs_[0]->state_size(0);
    for (int r = 1; r < robots_; ++r) {
      if (envs_[0]->state_size(r) != state_) {
        throw std::invalid_argument("the robots' states differ in size (" + std::to_string(state_) + " and " +
                                    std::to_string(envs_[0]->state_size(r)) +
                                    " numbers): VectorEnv needs one size; use ParallelEnv");
      }
    }
    const auto E = static_cast<size_t>(num_envs), R = static_cast<size_t>(robots_), S = static_cast<size_t>(state_);
    obs_.assign(E * R * S, 0.0f);
    final_obs_.assign(E * R * S, 0.0f);
    rewards_.assign(E * R, 0.0f);
    masks_.assign(E * R * kNumActions, 0);
    terminations_.assign(E, 0);
    truncations_.assign(E, 0);
    successes_.assign(E, 0);
    exploration_.assign(E, 0.0);
    episode_.assign(E, 0);
    actions_.resize(E * R);
    status_.resize(E);
  }

  // Every environment's next episode; with `seed`, episode 0 of that seed's streams, on fresh teams
  // (their loss models count episodes from 0 again, so a seed gives the same batch).
  void reset(std::optional<std::uint64_t> seed) {
    if (seed) {
      seed_ = *seed;
      for (auto& env : envs_) env = std::make_unique<TeamEnv>(loaded_.maps, loaded_.config);
      std::fill(episode_.begin(), episode_.end(), 0);
    }
    std::fill(terminations_.begin(), terminations_.end(), 0);
    std::fill(truncations_.begin(), truncations_.end(), 0);
    std::fill(rewards_.begin(), rewards_.end(), 0.0f);
    py::gil_scoped_release release;
    parallel([&](int e) { begin(e); });
  }

  void step(const py::array& actions) {
    read_actions(actions, {num_envs(), robots_}, actions_);
    {
      py::gil_scoped_release release;
      step_all();
    }
    for (const Status& s : status_) check_ok(s);
  }

  // `steps` steps of every environment with uniformly drawn legal moves, drawn here: the work of a
  // Python loop of step() without Python (the benchmark's C++ side). Returns the env steps taken.
  std::uint64_t step_random(int steps, std::uint64_t seed) {
    if (steps < 0) throw std::invalid_argument("steps = " + std::to_string(steps) + ": expected >= 0");
    {
      py::gil_scoped_release release;
      Rng rng(seed);
      for (int t = 0; t < steps; ++t) {
        for (size_t i = 0; i < actions_.size(); ++i) {
          const std::int8_t* m = &masks_[i * kNumActions];
          int allowed[kNumActions], n = 0;
          for (int a = 0; a < kNumActions; ++a) {
            if (m[a] != 0) allowed[n++] = a;
          }
          actions_[i] = static_cast<Action>(n > 0 ? allowed[rng.uniform_int(static_cast<std::uint32_t>(n))] : 0);
        }
        step_all();
        for (const Status& s : status_) {
          if (!s.is_ok()) {
            py::gil_scoped_acquire acquire;
            check_ok(s);
          }
        }
      }
    }
    return static_cast<std::uint64_t>(steps) * envs_.size();
  }

 private:
  void step_all() {
    parallel([&](int e) {
      TeamEnv& env = *envs_[static_cast<size_t>(e)];
      const auto R = static_cast<size_t>(robots_);
      status_[static_cast<size_t>(e)] =
          env.step(std::span<const Action>(actions_.data() + static_cast<size_t>(e) * R, R));
      if (!status_[static_cast<size_t>(e)].is_ok()) return;
      const StepResult& res = env.last();
      for (int r = 0; r < robots_; ++r)
        rewards_[static_cast<size_t>(e) * R + static_cast<size_t>(r)] =
            static_cast<float>(res.robots[static_cast<size_t>(r)].reward);
      terminations_[static_cast<size_t>(e)] = res.done && !res.truncated;
      truncations_[static_cast<size_t>(e)] = res.truncated;
      successes_[static_cast<size_t>(e)] = res.success;
      exploration_[static_cast<size_t>(e)] = res.team_exploration_rate;
      if (res.done) {
        write_observations(e, final_obs_);
        begin(e);
      } else {
        write_observations(e, obs_);
      }
    });
  }

 public:
  int num_envs() const { return static_cast<int>(envs_.size()); }
  int robots() const { return robots_; }
  int state_size() const { return state_; }
  int threads() const { return pool_.threads(); }

  // Views of the buffers (no copy; valid while this object lives, overwritten by each step).
  py::array observations(py::object self) { return view(obs_, {num_envs(), robots_, state_}, self); }
  py::array final_observations(py::object self) { return view(final_obs_, {num_envs(), robots_, state_}, self); }
  py::array rewards(py::object self) { return view(rewards_, {num_envs(), robots_}, self); }
  py::array masks(py::object self) { return view(masks_, {num_envs(), robots_, kNumActions}, self); }
  py::array terminations(py::object self) { return view(terminations_, {num_envs()}, self, py::dtype("bool")); }
  py::array truncations(py::object self) { return view(truncations_, {num_envs()}, self, py::dtype("bool")); }
  py::array successes(py::object self) { return view(successes_, {num_envs()}, self, py::dtype("bool")); }
  py::array exploration_rates(py::object self) { return view(exploration_, {num_envs()}, self); }

 private:
  static int check_threads(int threads) {
    if (threads < 1 || threads > 256)
      throw std::invalid_argument("threads = " + std::to_string(threads) + ": expected 1 to 256");
    return threads;
  }
  template <class T>
  static py::array view(std::vector<T>& v, std::vector<py::ssize_t> shape, py::object self,
                        py::dtype dtype = py::dtype::of<T>()) {
    std::vector<py::ssize_t> strides(shape.size());
    py::ssize_t stride = sizeof(T);
    for (size_t k = shape.size(); k-- > 0;) {
      strides[k] = stride;
      stride *= shape[k];
    }
    return py::array(dtype, shape, strides, v.data(), self);
  }
  // Environment e's next episode: episode k of env e has seed hash_seed(seed, e, k).
  void begin(int e) {
    const auto ue = static_cast<size_t>(e);
    envs_[ue]->reset(hash_seed(seed_, static_cast<std::uint64_t>(e), episode_[ue]++));
    write_observations(e, obs_);
  }
  void write_observations(int e, std::vector<float>& into) {
    TeamEnv& env = *envs_[static_cast<size_t>(e)];
    const auto R = static_cast<size_t>(robots_), S = static_cast<size_t>(state_);
    for (int r = 0; r < robots_; ++r) {
      const auto s = env.state(r);
      std::copy(s.begin(), s.end(),
                into.begin() + static_cast<std::ptrdiff_t>((static_cast<size_t>(e) * R + static_cast<size_t>(r)) * S));
      write_mask(env.module(r).action_mask(),
                 &masks_[(static_cast<size_t>(e) * R + static_cast<size_t>(r)) * kNumActions]);
    }
  }
  template <class F>
  void parallel(F&& f) {
    const int n = num_envs(), t = pool_.threads();
    pool_.run_each([&](int i) {
      for (int e = i * n / t; e < (i + 1) * n / t; ++e) f(e);
    });
  }

  Loaded loaded_;
  WorkerPool pool_;
  std::uint64_t seed_;
  std::vector<std::unique_ptr<TeamEnv>> envs_;
  int robots_ = 0, state_ = 0;
  std::vector<float> obs_, final_obs_, rewards_;
  std::vector<std::int8_t> masks_;
  std::vector<std::uint8_t> terminations_, truncations_, successes_;
  std::vector<double> exploration_;
  std::vector<std::uint64_t> episode_;
  std::vector<Action> actions_;
  std::vector<Status> status_;
};

// A policy file's actor, acting as an agent does: logits of a state, the move a mask allows.
class Policy {
 public:
  Policy(const std::string& path, int state_size) {
    int size = state_size;
    if (size <= 0) {
      auto ckpt = load_checkpoint(path);
      if (!ckpt.ok()) throw std::invalid_argument(ckpt.status().message());
      if (ckpt->has_actor_core() || ckpt->has_actor_points()) {
        throw std::invalid_argument(path + ": a recurrent policy or one with a point encoder: give its state_size");
      }
      size = ckpt->actor().sizes_size() > 0 ? ckpt->actor().sizes(0) : 0;
    }
    auto actor = load_policy(path, size);
    if (!actor.ok()) throw std::invalid_argument(actor.status().message());
    if (actor->head.sizes().back() != kNumActions) {
      throw std::invalid_argument(
          path + ": a policy with the opening action (" + std::to_string(actor->head.sizes().back()) +
          " outputs): Policy runs policies of the four moves; `mapless eval` and mapless-agent run it");
    }
    actor_ = std::move(actor).value();
    core_.assign(static_cast<size_t>(actor_.core_size()), 0.0f);
    logits_.assign(kNumActions, 0.0f);
  }
  int state_size() const { return actor_.state_size(); }
  bool recurrent() const { return actor_.recurrent(); }
  // A recurrent actor's state (its GRU's), as the next decision starts from it.
  py::array_t<float> core_state() const {
    return py::array_t<float>(static_cast<py::ssize_t>(core_.size()), core_.data());
  }
  void reset() { std::fill(core_.begin(), core_.end(), 0.0f); }
  py::array_t<float> logits(const py::array_t<float, py::array::c_style | py::array::forcecast>& state) {
    if (state.ndim() != 1 || state.shape(0) != actor_.state_size()) {
      throw std::invalid_argument(
          "state: " + std::to_string(actor_.state_size()) + " numbers expected, got shape (" +
          (state.ndim() == 1 ? std::to_string(state.shape(0)) : std::to_string(state.ndim()) + " dims") + ")");
    }
    actor_.decide(std::span<const float>(state.data(), static_cast<size_t>(state.shape(0))), core_, logits_, ws_);
    return py::array_t<float>(kNumActions, logits_.data());
  }
  // The greedy move among those `mask` (4 numbers, 1 = allowed) allows, as an agent takes it.
  int act(const py::array_t<float, py::array::c_style | py::array::forcecast>& state, std::optional<py::array> mask) {
    logits(state);
    if (mask) {
      const auto m = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(*mask);
      if (!m || m.ndim() != 1 || m.shape(0) != kNumActions)
        throw std::invalid_argument("mask: 4 numbers expected (1 = allowed)");
      std::uint8_t bits = 0;
      for (int a = 0; a < kNumActions; ++a) bits = static_cast<std::uint8_t>(bits | ((m.at(a) != 0 ? 1u : 0u) << a));
      mask_logits<float>(logits_, bits);
    }
    return argmax<float>(logits_);
  }

 private:
  Actor actor_;
  Actor::Workspace ws_;
  std::vector<float> core_, logits_;
};

// Writes an inference-only checkpoint (an actor, no critic) of an MLP given as layer sizes and flat
// parameters (checkpoint.proto's layout: per layer its weights, outputs x inputs column-major, then
// biases; tanh between layers), with the experiment it is for when `experiment` names one.
void save_actor(const std::string& path, const std::vector<int>& sizes,
                const py::array_t<float, py::array::c_style | py::array::forcecast>& params, int robot,
                const std::optional<std::string>& experiment) {
  if (sizes.size() < 2) throw std::invalid_argument("sizes: at least the inputs and the outputs");
  if (sizes.back() != kNumActions) {
    throw std::invalid_argument("sizes: the actor has " + std::to_string(kNumActions) + " outputs (the moves), not " +
                                std::to_string(sizes.back()));
  }
  size_t expected = 0;
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    if (sizes[l] < 1 || sizes[l + 1] < 1) throw std::invalid_argument("sizes: every layer has at least one unit");
    expected += static_cast<size_t>(sizes[l]) * static_cast<size_t>(sizes[l + 1]) + static_cast<size_t>(sizes[l + 1]);
  }
  if (params.ndim() != 1 || static_cast<size_t>(params.size()) != expected) {
    throw std::invalid_argument("params: " + std::to_string(expected) + " numbers for these sizes, got " +
                                std::to_string(params.size()));
  }
  for (py::ssize_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params.data()[i]))
      throw std::invalid_argument("params: a NaN or infinite number at index " + std::to_string(i));
  }
  checkpoint::Checkpoint ckpt;
  ckpt.set_schema_version(kCheckpointSchemaVersion);
  ckpt.set_robot(robot);
  for (int n : sizes) ckpt.mutable_actor()->add_sizes(n);
  ckpt.mutable_actor()->mutable_params()->Add(params.data(), params.data() + params.size());
  if (experiment) {
    auto e = load_experiment(*experiment, MapFiles::kIgnore);
    if (!e.ok()) throw std::invalid_argument(e.status().message());
    *ckpt.mutable_experiment() = e->config;
  }
  check_ok(save_checkpoint(ckpt, path));
}

}  // namespace
}  // namespace mapless

PYBIND11_MODULE(_mapless, m) {
  using namespace mapless;
  m.doc() = "mapless core: the team environment, batched environments and policy files (see the mapless package)";
  m.attr("NUM_ACTIONS") = kNumActions;
  m.attr("NUM_BEAMS") = kNumBeams;
  m.attr("CELL_SIZE_M") = kCellSizeM;
  py::class_<Team>(m, "Team")
      .def(py::init<const std::string&, int, const std::optional<std::string>&, std::optional<std::uint64_t>>(),
           py::arg("config"), py::arg("robots") = 0, py::arg("map") = py::none(), py::arg("seed") = py::none())
      .def("reset", &Team::reset, py::arg("seed") = py::none())
      .def("step", &Team::step, py::arg("actions"))
      .def_property_readonly("robots", &Team::robots)
      .def_property_readonly("name", &Team::name)
      .def_property_readonly("seed", &Team::seed)
      .def("state_size", &Team::state_size)
      .def("state", &Team::state)
      .def("mask", &Team::mask)
      .def("robot", &Team::robot)
      .def("team", &Team::team)
      .def("render", &Team::render, py::arg("cell_px") = 8);
  py::class_<Vector>(m, "Vector")
      .def(py::init<const std::string&, int, int, const std::optional<std::string>&, std::optional<std::uint64_t>,
                    int>(),
           py::arg("config"), py::arg("num_envs"), py::arg("robots") = 0, py::arg("map") = py::none(),
           py::arg("seed") = py::none(), py::arg("threads") = 1)
      .def("reset", &Vector::reset, py::arg("seed") = py::none())
      .def("step", &Vector::step, py::arg("actions"))
      .def("step_random", &Vector::step_random, py::arg("steps"), py::arg("seed") = 1)
      .def_property_readonly("num_envs", &Vector::num_envs)
      .def_property_readonly("robots", &Vector::robots)
      .def_property_readonly("state_size", &Vector::state_size)
      .def_property_readonly("threads", &Vector::threads)
      .def("observations", [](py::object self) { return self.cast<Vector&>().observations(self); })
      .def("final_observations", [](py::object self) { return self.cast<Vector&>().final_observations(self); })
      .def("rewards", [](py::object self) { return self.cast<Vector&>().rewards(self); })
      .def("masks", [](py::object self) { return self.cast<Vector&>().masks(self); })
      .def("terminations", [](py::object self) { return self.cast<Vector&>().terminations(self); })
      .def("truncations", [](py::object self) { return self.cast<Vector&>().truncations(self); })
      .def("successes", [](py::object self) { return self.cast<Vector&>().successes(self); })
      .def("exploration_rates", [](py::object self) { return self.cast<Vector&>().exploration_rates(self); });
  py::class_<Policy>(m, "Policy")
      .def(py::init<const std::string&, int>(), py::arg("path"), py::arg("state_size") = 0)
      .def_property_readonly("state_size", &Policy::state_size)
      .def_property_readonly("recurrent", &Policy::recurrent)
      .def_property_readonly("core_state", &Policy::core_state)
      .def("reset", &Policy::reset)
      .def("logits", &Policy::logits, py::arg("state"))
      .def("act", &Policy::act, py::arg("state"), py::arg("mask") = py::none());
  m.def("save_actor", &save_actor, py::arg("path"), py::arg("sizes"), py::arg("params"), py::arg("robot") = 0,
        py::arg("experiment") = py::none());
}
