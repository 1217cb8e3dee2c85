#include "mapless/dds/sim_app.hpp"

#include <google/protobuf/text_format.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <utility>

#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/trainer/evaluate.hpp"
#include "mapless/trainer/frontier.hpp"
#include "mapless/trainer/team_env.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace mapless::dds {
namespace {

using Clock = std::chrono::steady_clock;
namespace gen = mapless::msg;  // the types generated from idl/mapless_dds.idl
static_assert(gen::kTeamState == kTeamStateFeatures, "a scan's team_state holds the world's team_state_features");
static_assert(std::tuple_size_v<std::remove_reference_t<decltype(std::declval<gen::LaserScan&>().team_state())>> == gen::kTeamState,
              "the IDL's team_state array has kTeamState numbers");

}  // namespace

struct SimApp::Impl {
  struct Env {
    explicit Env(World w) : world(std::move(w)) {}
    World world;
    std::uint32_t episode = 0;
    std::uint64_t seed = 0;
    std::vector<mapless::Action> actions;
    std::vector<bool> got;
    record::Episode record;
    Cell frame_origin{};  // where the team frame's origin lies on the episode's grid
  };

  ExperimentFile experiment;
  SimOptions options;
  // Actions are taken where they arrive, on Fast DDS's receive threads, and the tick whose last
  // action that was is stepped there at once (one thread hand-off less per tick); the run() thread
  // keeps the deadlines. All of it under `mutex`. Declared ahead of the participant, whose readers
  // may call the listeners until they are deleted.
  struct Listener : fdds::DataReaderListener {
    Listener(Impl* i, int r) : impl(i), robot(r) {}
    Impl* impl;
    int robot;
    void on_data_available(fdds::DataReader* reader) override { impl->on_actions(robot, reader); }
  };
  std::mutex mutex;
  std::condition_variable woken;  // run() waits on it: the run ended, or failed
  bool closing = false;           // actions are left alone (run() returned, or the app is being deleted)
  std::deque<Listener> listeners;
  // How many readers a writer has, kept by its listener (on Fast DDS's discovery thread): the
  // poses are written only when someone reads them (they are for observers). The topic is
  // volatile, so a sample written with no reader matched would reach no one anyway.
  struct Readers : fdds::DataWriterListener {
    std::atomic<int> matched{0};
    void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
      matched.store(s.current_count, std::memory_order_relaxed);
    }
    bool any() const { return matched.load(std::memory_order_relaxed) > 0; }
  };
  Readers pose_readers;
  Participant participant;
  std::vector<fdds::DataWriter*> scan_writers;  // per robot
  fdds::DataWriter* pose_writer;
  fdds::DataWriter* summary_writer;
  std::vector<fdds::DataReader*> action_readers;  // per robot
  std::vector<Env> envs;
  int robots;
  std::uint32_t next_episode = 0;
  std::vector<std::vector<int>> misses_in_a_row;
  std::vector<std::vector<std::uint32_t>> missed;
  // What a tick sends, per robot and batch part (robot * parts + part): scans and step feedback,
  // filled by publish_observations(), written by flush_observations().
  std::vector<gen::LaserScanBatch> scan_batches;
  std::vector<std::uint32_t> in_sight;  // per robot, of the observations being published
  gen::Pose pose_msg;
  gen::ActionBatch action_batch;
  SampleLimits limits;
  SampleRejects rejects{"mapless-sim"};
  std::uint64_t late_actions = 0;
  std::uint64_t session = new_session_id();

  Impl(const ExperimentFile& e, std::vector<std::shared_ptr<const MapModel>> maps, SimOptions o)
      : experiment(e),
        options(std::move(o)),
        participant(options.domain_id, options.profile, "mapless-sim"),
        robots(e.config.world().num_robots()) {
    // A robot's scans and feedback on a topic of its own: each agent receives only its robot's.
    for (int r = 0; r < robots; ++r) {
      scan_writers.push_back(
          participant.writer(participant.topic<gen::LaserScanBatchPubSubType>(topic_name(TopicKind::kScan, r)),
                             writer_qos(TopicKind::kScan)));
    }
    pose_writer = participant.writer(participant.topic<gen::PosePubSubType>(topic_name(TopicKind::kPose)),
                                     writer_qos(TopicKind::kPose), &pose_readers);
    summary_writer =
        participant.writer(participant.topic<gen::EpisodeSummaryPubSubType>(topic_name(TopicKind::kSummary)),
                           writer_qos(TopicKind::kSummary));
    for (int r = 0; r < robots; ++r) {
      // Created before the worlds exist: no actions are taken until ticking starts (see on_actions).
      action_readers.push_back(
          participant.reader(participant.topic<gen::ActionBatchPubSubType>(topic_name(TopicKind::kAction, r)),
                             reader_qos(TopicKind::kAction), &listeners.emplace_back(this, r)));
    }
    if (options.envs < 1 || options.envs > 1024)
      throw BuildError("--envs " + std::to_string(options.envs) + " is outside [1, 1024]");
    std::lock_guard<std::mutex> lock(mutex);
    for (int i = 0; i < options.envs; ++i) {
      envs.emplace_back(World(maps, e.config.world(), e.config.reward()));
      envs.back().actions.assign(static_cast<size_t>(robots), mapless::Action::kStay);
      envs.back().got.assign(static_cast<size_t>(robots), false);
    }
    in_sight.assign(static_cast<size_t>(robots), 0);
    // One batch per robot and part, kept with its capacity.
    const int parts = batch_parts(options.envs);
    scan_batches.resize(static_cast<size_t>(robots * parts));
    for (int r = 0; r < robots; ++r) {
      for (int p = 0; p < parts; ++p) {
        const auto i = static_cast<size_t>(r * parts + p);
        scan_batches[i].robot_id(static_cast<std::uint16_t>(r));
        scan_batches[i].part(static_cast<std::uint16_t>(p));
        scan_batches[i].scans().reserve(gen::kBatchEnvs);
        scan_batches[i].feedback().reserve(gen::kBatchEnvs);
      }
    }
    limits.robots = robots;
    limits.envs = options.envs;
    limits.max_tick = static_cast<std::uint64_t>(e.config.world().max_episode_steps());
    misses_in_a_row.assign(envs.size(), std::vector<int>(static_cast<size_t>(robots), 0));
    missed.assign(envs.size(), std::vector<std::uint32_t>(static_cast<size_t>(robots), 0));
    if (!options.records_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(options.records_dir, ec);
      if (ec) throw BuildError("--records " + options.records_dir + ": " + ec.message());
    }
  }

  void start_episode(Env& env) {
    env.episode = next_episode++;
    env.seed = hash_seed(options.seed, env.episode);
    env.world.reset(env.seed);
    // Episodes are recorded only to be written (--records): at thousands of ticks a second the
    // record of every step was the simulator's third cost (perf, 2 agents x 32 environments).
    if (!options.records_dir.empty()) record_start(env.record, env.world, env.seed);
  }

  // Adds env e's scans and each robot's step feedback to the tick's batches, and writes its poses.
  // After the last step of an episode only the feedback, which goes out with the next episode's
  // first scans (or before the run's last summary). flush_observations() writes the batches.
  Status publish_observations(int e) {
    Env& env = envs[static_cast<size_t>(e)];
    const StepResult& res = env.world.last();
    const int parts = batch_parts(options.envs);
    const auto batch = [&](int r) { return static_cast<size_t>(r * parts + batch_part(e)); };
    if (res.step == 0) env.frame_origin = team_frame_origin(res);
    const GridMap& grid = env.world.map().grid();
    // A grid too large for the sample's 16 bits reads as none (0 x 0): a frontier agent refuses it.
    const bool fits = grid.width <= 65535 && grid.height <= 65535 && std::abs(env.frame_origin.x) <= 32767 &&
                      std::abs(env.frame_origin.y) <= 32767;
    for (int r = 0; r < robots && !res.done; ++r) {
      const RobotStep& rs = res.robots[static_cast<size_t>(r)];
      gen::LaserScan& scan_msg = scan_batches[batch(r)].scans().emplace_back();
      scan_msg.session(session);
      scan_msg.env_id(static_cast<std::uint16_t>(e));
      scan_msg.robot_id(static_cast<std::uint16_t>(r));
      scan_msg.episode(env.episode);
      scan_msg.tick(static_cast<std::uint64_t>(res.step));
      scan_msg.episode_seed(env.seed);
      std::copy(rs.scan.begin(), rs.scan.end(), scan_msg.ranges_m().begin());
      scan_msg.x_m(rs.pose.x_m);
      scan_msg.y_m(rs.pose.y_m);
      scan_msg.theta_rad(rs.pose.theta_rad);
      // Who this robot can reach by radio: the map decides, and only the simulator has it.
      in_sight[static_cast<size_t>(r)] = experiment.config.comm().line_of_sight() ? env.world.in_sight_mask(r) : 0;
      scan_msg.in_sight(in_sight[static_cast<size_t>(r)]);
      team_state_features(env.world, r, scan_msg.team_state());
      scan_msg.map_width_cells(fits ? static_cast<std::uint16_t>(grid.width) : 0);
      scan_msg.map_height_cells(fits ? static_cast<std::uint16_t>(grid.height) : 0);
      scan_msg.origin_x_cells(fits ? static_cast<std::int16_t>(env.frame_origin.x) : 0);
      scan_msg.origin_y_cells(fits ? static_cast<std::int16_t>(env.frame_origin.y) : 0);
    }
    for (int r = 0; r < robots; ++r) {
      const RobotStep& rs = res.robots[static_cast<size_t>(r)];
      if (res.step > 0) {
        // A training agent needs it before it decides on the scan it comes with; an agent that
        // does not train ignores it (its two dozen bytes cost less than a topic of their own).
        gen::StepFeedback& feedback_msg = scan_batches[batch(r)].feedback().emplace_back();
        feedback_msg.env_id(static_cast<std::uint16_t>(e));
        feedback_msg.robot_id(static_cast<std::uint16_t>(r));
        feedback_msg.episode(env.episode);
        feedback_msg.tick(static_cast<std::uint64_t>(res.step));
        feedback_msg.reward(static_cast<float>(rs.reward));
        feedback_msg.done(res.done);
        feedback_msg.truncated(res.truncated);
        feedback_msg.collided(rs.collided);
        feedback_msg.team_exploration_rate(static_cast<float>(res.team_exploration_rate));
        feedback_msg.move(static_cast<std::uint8_t>(env.actions[static_cast<size_t>(r)]));  // still this step's
      }
      if (res.done || !pose_readers.any()) continue;  // the next episode's tick 0 follows
      pose_msg.session(session);
      pose_msg.env_id(static_cast<std::uint16_t>(e));
      pose_msg.robot_id(static_cast<std::uint16_t>(r));
      pose_msg.episode(env.episode);
      pose_msg.tick(static_cast<std::uint64_t>(res.step));
      pose_msg.x_m(rs.pose.x_m);
      pose_msg.y_m(rs.pose.y_m);
      pose_msg.theta_rad(rs.pose.theta_rad);
      pose_msg.in_sight(in_sight[static_cast<size_t>(r)]);
      if (auto st = check(pose_writer->write(&pose_msg, fdds::HANDLE_NIL),
                          [] { return std::string("writing a pose on ") + topic_name(TopicKind::kPose); });
          !st.is_ok())
        return st;
    }
    return Status::ok();
  }

  // Writes the batches publish_observations() filled, one sample per robot and part whatever the
  // number of envs: a robot's scans with the feedback of the step that led to them.
  Status flush_observations() {
    Status status = Status::ok();
    for (auto& b : scan_batches) {
      if (b.scans().empty() && b.feedback().empty()) continue;
      auto st = check(scan_writers[static_cast<size_t>(b.robot_id())]->write(&b, fdds::HANDLE_NIL), [&b] {
        return "writing " + std::to_string(b.scans().size()) + " scans and " + std::to_string(b.feedback().size()) +
               " step feedbacks on " + topic_name(TopicKind::kScan, b.robot_id());
      });
      if (status.is_ok()) status = st;
      b.scans().clear();
      b.feedback().clear();
    }
    return status;
  }

  // Takes every action sample waiting in robot `from`'s reader into the open tick. Only from that
  // reader's listener: taking from another reader while holding `mutex` could deadlock with its
  // receive thread, which holds the reader's lock while calling us.
  void take_actions(int from, fdds::DataReader* reader) {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&action_batch, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (!rejects.ok(SampleTopic::kAction, check(action_batch, limits))) continue;
      if (!rejects.on_own_topic(SampleTopic::kAction, action_batch.robot_id(), from)) continue;
      for (const gen::Action& action_msg : action_batch.actions()) {
        if (!tick_open) {
          ++late_actions;  // between ticks, or before the first: no tick can take it
          continue;
        }
        if (!rejects.ok(SampleTopic::kAction, check(action_msg, limits))) continue;
        const int e = action_msg.env_id(), r = action_msg.robot_id();
        Env& env = envs[static_cast<size_t>(e)];
        const auto now = static_cast<std::uint64_t>(env.world.last().step);
        const auto when = check_time(action_msg.episode(), action_msg.tick(), env.episode, now, limits);
        if (when == SampleFault::kStale) {
          ++late_actions;  // after its deadline, or from an old episode: normal under load, not a fault
          continue;
        }
        // An action for a tick not yet published cannot be real.
        if (!rejects.ok(SampleTopic::kAction,
                        when == SampleFault::kNone && action_msg.tick() != now ? SampleFault::kFuture : when))
          continue;
        env.got[static_cast<size_t>(r)] = true;
        env.actions[static_cast<size_t>(r)] = static_cast<mapless::Action>(action_msg.move());
        misses_in_a_row[static_cast<size_t>(e)][static_cast<size_t>(r)] = 0;
      }
    }
  }

  // The run's state, kept by open_tick() and close_tick() under `mutex`.
  bool tick_open = false;  // observations published, actions awaited
  // With a tick period: the next tick is opened by run() at open_at instead of at once.
  bool open_pending = false;
  Clock::time_point open_at{};
  bool done = false;  // the episode or tick count is reached (or stepping failed)
  Status failure = Status::ok();
  Clock::time_point tick_t0, deadline, grace, t0, last_print, last_tick_end;
  std::uint64_t ticks = 0;
  std::vector<SimEpisode> finished;
  std::vector<float> tick_us;
  // The summary of the run's last episode was written: run() waits for the agents to have it.
  bool last_summary_written = false;

  ~Impl() {
    std::lock_guard<std::mutex> lock(mutex);
    closing = true;  // the members below the participant go first; its readers must leave them be
  }

  // Robot `robot`'s actions, on its reader's receive thread; the tick steps as soon as it has all.
  void on_actions(int robot, fdds::DataReader* reader) {
    std::lock_guard<std::mutex> lock(mutex);
    if (closing) return;
    take_actions(robot, reader);
    if (!tick_open) return;
    const auto [live, dead] = missing();
    if (live + dead == 0) {
      advance_tick();
    } else if (live == 0) {
      // Only robots that stopped answering are left: run() sleeps towards the live robots'
      // deadline and must wait only their short grace now.
      woken.notify_all();
    }
  }

  // How many live and how many dead robots' actions the open tick still lacks.
  std::pair<int, int> missing() const {
    int live = 0, dead = 0;
    for (size_t e = 0; e < envs.size(); ++e) {
      for (int r = 0; r < robots; ++r) {
        if (envs[e].got[static_cast<size_t>(r)]) continue;
        (misses_in_a_row[e][static_cast<size_t>(r)] < options.dead_after_misses ? live : dead) += 1;
      }
    }
    return {live, dead};
  }

  // Closes the open tick and opens the next, unless the run is done; a failure ends the run.
  void advance_tick() {
    if (auto st = close_tick(); !st.is_ok()) {
      failure = st;
      done = true;
    }
    if (!done && options.ticks > 0 && static_cast<std::int64_t>(ticks) >= options.ticks) {
      done = true;
      // The feedback of episodes that ended on this last tick would otherwise wait for a next tick.
      if (auto st = flush_observations(); !st.is_ok()) failure = st.with_context("mapless-sim");
    }
    if (!done && options.tick_period_ms > 0) {
      open_pending = true;
      open_at = tick_t0 + std::chrono::milliseconds(options.tick_period_ms);
      woken.notify_all();
      return;
    }
    if (!done) {
      if (auto st = open_tick(); !st.is_ok()) {
        failure = st;
        done = true;
      }
    }
    if (done) woken.notify_all();
  }

  // Publishes every env's observations and starts waiting for the actions.
  Status open_tick() {
    tick_t0 = Clock::now();
    for (int e = 0; e < static_cast<int>(envs.size()); ++e) {
      if (auto st = publish_observations(e); !st.is_ok()) return st.with_context("mapless-sim");
    }
    if (auto st = flush_observations(); !st.is_ok()) return st.with_context("mapless-sim");
    for (auto& env : envs) {
      std::fill(env.got.begin(), env.got.end(), false);
      std::fill(env.actions.begin(), env.actions.end(), mapless::Action::kStay);
    }
    // Live robots are waited for up to the deadline; robots that stopped answering only for a
    // short grace, so that a restarted agent can catch up with the clock again.
    const auto start = Clock::now();
    deadline = start + std::chrono::milliseconds(options.deadline_ms);
    grace = start + std::chrono::milliseconds(std::min(options.deadline_ms, options.dead_grace_ms));
    tick_open = true;
    // run() sleeps until the last deadline it saw (at most 100 ms): a shorter wait of this tick
    // must wake it. Not in the common case: each wake-up costs a thread hand-off.
    bool short_wait = options.deadline_ms < 100;
    for (const auto& row : misses_in_a_row) {
      for (int m : row) short_wait = short_wait || m >= options.dead_after_misses;
    }
    if (short_wait) woken.notify_all();
    return Status::ok();
  }

  // Steps every world with the actions in (a robot without one stays, counted as a miss), then
  // publishes the feedback, and for each finished episode its summary and the next one's start.
  Status close_tick() {
    tick_open = false;
    for (size_t e = 0; e < envs.size(); ++e) {
      auto& env = envs[e];
      for (int r = 0; r < robots; ++r) {
        if (!env.got[static_cast<size_t>(r)]) {
          ++missed[e][static_cast<size_t>(r)];
          ++misses_in_a_row[e][static_cast<size_t>(r)];
        }
      }
      if (auto st = env.world.step(env.actions); !st.is_ok()) return st.with_context("mapless-sim");
      if (!options.records_dir.empty()) record_step(env.record, env.world.last(), env.actions);
    }
    ++ticks;
    last_tick_end = Clock::now();
    tick_us.push_back(static_cast<float>(std::chrono::duration<double, std::micro>(last_tick_end - tick_t0).count()));
    // Feedback of this step for the envs whose episode ended (the others' comes with their next
    // observations), then their summaries and the next episodes' starts. That feedback goes out
    // with the next tick's scans, one write per robot and tick, unless this tick ends the run: then
    // before the last summary, so that a training agent completes its last transitions.
    std::int64_t ended = 0;
    for (int e = 0; e < static_cast<int>(envs.size()); ++e) {
      if (!envs[static_cast<size_t>(e)].world.last().done) continue;
      ++ended;
      if (auto st = publish_observations(e); !st.is_ok()) return st.with_context("mapless-sim");
    }
    if (options.episodes > 0 && static_cast<std::int64_t>(finished.size()) + ended >= options.episodes) {
      if (auto st = flush_observations(); !st.is_ok()) return st.with_context("mapless-sim");
    }
    for (int e = 0; e < static_cast<int>(envs.size()); ++e) {
      auto& env = envs[static_cast<size_t>(e)];
      if (!env.world.last().done) continue;
      if (auto st = finish_episode(e); !st.is_ok()) return st;
      if (done) return Status::ok();
      start_episode(env);
    }
    const auto now = Clock::now();
    if (options.progress && std::chrono::duration<double>(now - last_print).count() > 10.0) {
      last_print = now;
      std::fprintf(stderr, "mapless-sim: %llu ticks, %.0f ticks/s, %zu episodes\n",
                   static_cast<unsigned long long>(ticks),
                   static_cast<double>(ticks) / std::chrono::duration<double>(now - t0).count(), finished.size());
    }
    return Status::ok();
  }

  // Records env e's finished episode and publishes its summary; the last one ends the run.
  Status finish_episode(int e) {
    auto& env = envs[static_cast<size_t>(e)];
    const StepResult& res = env.world.last();
    SimEpisode ep;
    ep.env = e;
    ep.episode = env.episode;
    ep.seed = env.seed;
    ep.steps = res.step;
    ep.exploration_rate = res.team_exploration_rate;
    ep.success = res.success;
    for (const auto& rs : res.robots) {
      ep.path_length_m.push_back(rs.path_length_m);
      ep.collided = ep.collided || rs.collided;
    }
    ep.missed_deadlines = missed[static_cast<size_t>(e)];
    std::fill(missed[static_cast<size_t>(e)].begin(), missed[static_cast<size_t>(e)].end(), 0);
    if (!options.records_dir.empty()) {
      record_finish(env.record, res);
      const auto path =
          std::filesystem::path(options.records_dir) / ("episode_" + std::to_string(ep.episode) + ".pbtxt");
      if (auto w = write_record(env.record, path.string()); !w.is_ok()) return w.with_context("mapless-sim");
    }
    finished.push_back(ep);
    const bool last = options.episodes > 0 && static_cast<std::int64_t>(finished.size()) >= options.episodes;
    gen::EpisodeSummary summary;
    summary.env_id(static_cast<std::uint16_t>(e));
    summary.episode(ep.episode);
    summary.last(last);
    summary.steps(static_cast<std::uint64_t>(ep.steps));
    summary.exploration_rate(static_cast<float>(ep.exploration_rate));
    summary.success(ep.success);
    summary.collided(ep.collided);
    for (double p : ep.path_length_m) summary.path_length_m().push_back(static_cast<float>(p));
    for (auto m : ep.missed_deadlines) summary.missed_deadlines().push_back(m);
    if (auto st = check(summary_writer->write(&summary, fdds::HANDLE_NIL), "writing an episode summary"); !st.is_ok())
      return st.with_context("mapless-sim");
    if (options.progress) {
      double path = 0;
      for (double p : ep.path_length_m) path += p / static_cast<double>(ep.path_length_m.size());
      std::uint32_t missed_total = 0;
      for (auto m : ep.missed_deadlines) missed_total += m;
      std::fprintf(stderr,
                   "mapless-sim: episode %u (env %d): exploration rate %.3f, path per robot %.2f m, %d steps%s, %u "
                   "missed deadlines\n",
                   ep.episode, e, ep.exploration_rate, path, ep.steps,
                   ep.success ? ", success" : (ep.collided ? ", collision" : ""), missed_total);
    }
    if (last) {
      done = true;
      last_summary_written = true;
    }
    return Status::ok();
  }
};

SimApp::SimApp(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps, SimOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(maps), std::move(options))) {}

SimApp::~SimApp() = default;

std::uint64_t SimApp::rejected_samples() const { return impl_->rejects.total(); }
std::uint64_t SimApp::late_actions() const { return impl_->late_actions; }
std::string SimApp::rejected_summary() const { return impl_->rejects.summary(); }

const std::vector<SimEpisode>& SimApp::finished() const { return impl_->finished; }
const std::vector<float>& SimApp::tick_us() const { return impl_->tick_us; }
std::pair<double, double> SimApp::ticking_s() const {
  if (impl_->ticks == 0) return {0.0, 0.0};
  const auto s = [](Clock::time_point t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); };
  return {s(impl_->t0), s(impl_->last_tick_end)};
}

Status SimApp::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  const int robots = s.robots;
  // Ticking before the agents are matched would make them miss the first deadlines.
  const auto startup_deadline = Clock::now() + std::chrono::milliseconds(s.options.startup_timeout_ms);
  while (!stop.load() && Clock::now() < startup_deadline) {
    int actions_matched = 0;
    for (auto* reader : s.action_readers) {
      fdds::SubscriptionMatchedStatus m;
      reader->get_subscription_matched_status(m);
      actions_matched += m.current_count >= 1 ? 1 : 0;
    }
    int scans_matched = 0;
    for (auto* writer : s.scan_writers) {
      fdds::PublicationMatchedStatus m;
      writer->get_publication_matched_status(m);
      scans_matched += m.current_count >= 1 + s.options.observers ? 1 : 0;
    }
    if (actions_matched >= robots && scans_matched >= robots) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::unique_lock<std::mutex> lock(s.mutex);
  for (auto& env : s.envs) s.start_episode(env);
  s.t0 = s.last_print = Clock::now();
  if (auto st = s.open_tick(); !st.is_ok()) return st;
  // The listeners step the ticks whose actions are all in; this thread steps those whose deadline
  // passed first, and notices a stop.
  while (!stop.load() && !s.done) {
    if (s.open_pending) {
      if (Clock::now() < s.open_at) {
        s.woken.wait_until(lock, std::min(s.open_at, Clock::now() + std::chrono::milliseconds(100)));
        continue;
      }
      s.open_pending = false;
      if (auto st = s.open_tick(); !st.is_ok()) {
        s.failure = st;
        s.done = true;
      }
      continue;
    }
    const auto [live, dead] = s.missing();
    const auto until = live > 0 ? s.deadline : s.grace;
    if (s.tick_open && (live + dead == 0 || Clock::now() >= until)) {
      s.advance_tick();
      continue;
    }
    s.woken.wait_until(lock, std::min(until, Clock::now() + std::chrono::milliseconds(100)));
  }
  s.closing = true;  // what the run counted stays as it is
  if (!s.failure.is_ok()) return s.failure;
  if (s.last_summary_written) {
    lock.unlock();
    // The last summary is what lets the agents stop: it must reach them before this writer goes.
    if (s.summary_writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0)) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "mapless-sim: not every agent acknowledged the last episode summary within 2 s\n");
    }
  }
  return Status::ok();
}

}  // namespace mapless::dds
