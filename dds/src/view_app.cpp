// The viewer process: DDS readers that only take samples into an inbox, and a loop that follows the
// shown environment's episode with a world of its own and turns each tick into Foxglove messages
// for the live server and the MCAP recording (view/).
#include "mapless/dds/view_app.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

#include "mapless/dds/qos.hpp"
#include "mapless/dds/sample_check.hpp"
#include "mapless/view/mcap_writer.hpp"
#include "mapless/view/scene.hpp"
#include "mapless/view/ws_server.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace mapless::dds {
namespace {

namespace gen = mapless::msg;
using Clock = std::chrono::steady_clock;
constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
// Samples waiting for the loop; past this the viewer is too slow for the run and stops following
// (counted), rather than growing without bound.
constexpr std::size_t kMaxInbox = 200000;
// A robot whose action for a tick has not come this long after the next tick's scan did missed
// its deadline: the simulator moved on with it staying put.
constexpr auto kStayGrace = std::chrono::milliseconds(300);
// How long the current episode may wait for its last moves once the next one has begun.
constexpr auto kNextEpisodeGrace = std::chrono::milliseconds(1000);
// Ticks of moves kept ahead of the episode followed, at most.
constexpr std::size_t kMaxKeptTicks = 100000;

struct ScanEvent {
  int robot;
  std::uint64_t session;
  std::uint32_t episode;
  std::uint64_t tick;
  std::uint64_t seed;
  Pose pose;
};
struct ActionEvent {
  int robot;
  std::uint32_t episode;
  std::uint64_t tick;
  Action action;
};
struct TrajectoryEvent {
  int robot;
  int env;
  std::uint32_t episode;
  std::uint64_t seq;
  std::vector<float> values;
};
struct SummaryEvent {
  int env;
  std::uint32_t episode;
  bool last;
  std::uint64_t steps;
  double exploration_rate;
  bool success, collided;
  std::vector<double> path_length_m;
  std::vector<std::uint32_t> missed_deadlines;
};
struct LinkEvent {
  int to, from;
  std::uint32_t episode;
  std::uint64_t sent, arrived, decided, let_through, bytes_arrived;
};
using Event = std::variant<ScanEvent, ActionEvent, TrajectoryEvent, SummaryEvent, LinkEvent>;

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

struct ViewApp::Impl {
  enum class Source { kScan, kAction, kTrajectory, kSummary, kLinks };
  using Listener = ForwardingListener<Impl, Source>;

  ExperimentFile experiment;
  ViewOptions options;
  int robots;
  World world;
  view::SceneEncoder encoder;
  std::unique_ptr<view::McapWriter> recorder;
  std::unique_ptr<view::FoxgloveServer> server;
  SampleLimits limits;

  std::mutex mutex;  // guards inbox, rejects, overflowed
  std::condition_variable woken;
  std::deque<Event> inbox;
  bool overflowed = false;
  SampleRejects rejects{"mapless-view"};

  // The loop's state of the shown environment.
  bool following = false;
  std::uint64_t session = 0;
  std::uint32_t episode = 0;
  std::uint64_t tick = 0;
  // An episode's start (its tick-0 scan), kept while the current episode is still being finished.
  struct Start {
    std::uint64_t session;
    std::uint32_t episode;
    std::uint64_t seed;
    Clock::time_point seen;
  };
  std::optional<Start> pending;
  using Key = std::pair<std::uint32_t, std::uint64_t>;  // episode, tick
  std::map<Key, std::vector<std::optional<Action>>> actions;
  std::map<Key, std::vector<std::optional<Pose>>> scan_poses;  // for the check
  // When a scan of a later tick of this episode first arrived: the simulator has moved on, and
  // a move still missing for the current tick is late, lost to the viewer, or was never made.
  std::optional<Clock::time_point> later_seen_at;
  std::vector<std::vector<float>> trajectories;  // latest broadcast of each robot in this episode
  struct Link {
    bool any = false;
    std::uint64_t first = 0, last = 0, arrived = 0;
  };
  std::vector<Link> links;                               // per sender, as this viewer receives them
  std::map<std::pair<int, int>, LinkEvent> agent_links;  // (to, from): the receiving agent's figures
  bool links_dirty = false;
  Clock::time_point last_live{};
  std::vector<view::EncodedMessage> messages;
  Status record_status;
  bool finished = false;
  ViewStats stats;
  // What GET /status reads from the server's thread.
  std::atomic<std::uint64_t> status_ticks{0}, status_episodes{0}, status_lost{0};

  std::vector<fdds::DataReader*> action_readers;
  std::deque<Listener> listeners;
  std::unique_ptr<Participant> participant;  // last: destroyed first, so no listener outlives the rest

  Impl(const ExperimentFile& e, std::vector<std::shared_ptr<const MapModel>> maps, ViewOptions o)
      : experiment(e),
        options(std::move(o)),
        robots(e.config.world().num_robots()),
        world(std::move(maps), e.config.world(), e.config.reward()),
        encoder(robots, options.env) {
    if (options.env < 0 || options.env >= options.envs)
      throw BuildError("--env " + std::to_string(options.env) + " is outside [0, " + std::to_string(options.envs) +
                       ") for --envs " + std::to_string(options.envs));
    if (options.max_rate_hz <= 0) throw BuildError("--max-rate must be > 0 frames per second");
    limits.robots = robots;
    limits.envs = options.envs;
    limits.trajectory_values = 2 * e.config.exploration().trajectory_points();
    limits.max_tick = static_cast<std::uint64_t>(e.config.world().max_episode_steps());
    trajectories.resize(static_cast<size_t>(robots));
    links.resize(static_cast<size_t>(robots));
    if (!options.mcap.empty()) {
      recorder = std::make_unique<view::McapWriter>(options.mcap);
      view::add_channels(*recorder, encoder.channels());
    }
    if (options.port >= 0) {
      view::ServerOptions so;
      so.bind = options.bind;
      so.port = options.port;
      so.queue_messages = static_cast<std::size_t>(options.client_queue);
      so.latched_channels = {view::SceneEncoder::kMap};
      so.status = [this] {
        return nlohmann::json{{"env", options.env},
                              {"ticks", status_ticks.load()},
                              {"episodes", status_episodes.load()},
                              {"lost_episodes", status_lost.load()}};
      };
      server = std::make_unique<view::FoxgloveServer>(encoder.channels(), so);
    }
    participant = std::make_unique<Participant>(options.domain_id, options.profile, "mapless-view");
    // The scan readers come last, in run(): see open_scans().
    for (int r = 0; r < robots; ++r) {
      action_readers.push_back(
          participant->reader(participant->topic<gen::ActionBatchPubSubType>(topic_name(TopicKind::kAction, r)),
                              reader_qos(TopicKind::kAction), &listeners.emplace_back(this, Source::kAction, r)));
      participant->reader(participant->topic<gen::TrajectoryBatchPubSubType>(topic_name(TopicKind::kTrajectory, r)),
                          reader_qos(TopicKind::kTrajectory), &listeners.emplace_back(this, Source::kTrajectory, r));
      participant->reader(participant->topic<gen::LinkStatsPubSubType>(topic_name(TopicKind::kLinks, r)),
                          reader_qos(TopicKind::kLinks), &listeners.emplace_back(this, Source::kLinks, r));
    }
    participant->reader(participant->topic<gen::EpisodeSummaryPubSubType>(topic_name(TopicKind::kSummary)),
                        reader_qos(TopicKind::kSummary), &listeners.emplace_back(this, Source::kSummary, -1));
  }

  // A simulator started with --observers ticks once it sees the viewer's scan readers: they are
  // made only when every robot's action writer is matched (and a moment more, for the agents to
  // match this side), so that no move of the first tick is missed. A run already going is joined
  // at its next episode.
  void open_scans(const std::atomic<bool>& stop) {
    const auto until = Clock::now() + std::chrono::milliseconds(options.startup_timeout_ms);
    bool all = false;
    while (!stop.load() && Clock::now() < until && !all) {
      all = true;
      for (auto* reader : action_readers) {
        fdds::SubscriptionMatchedStatus m;
        reader->get_subscription_matched_status(m);
        all = all && m.current_count >= 1;
      }
      if (!all) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!all && !stop.load())
      std::fprintf(stderr, "mapless-view: not every agent was discovered within %d ms; watching anyway\n",
                   options.startup_timeout_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    for (int r = 0; r < robots; ++r)
      participant->reader(participant->topic<gen::LaserScanBatchPubSubType>(topic_name(TopicKind::kScan, r)),
                          reader_qos(TopicKind::kScan), &listeners.emplace_back(this, Source::kScan, r));
  }

  void push(Event e) {
    if (inbox.size() >= kMaxInbox) {
      overflowed = true;
      return;
    }
    inbox.push_back(std::move(e));
  }

  // Listener threads: check, keep what concerns the shown environment, wake the loop.
  void take(Source source, int robot, fdds::DataReader* reader) {
    fdds::SampleInfo info;
    switch (source) {
      case Source::kScan: {
        gen::LaserScanBatch batch;
        while (reader->take_next_sample(&batch, &info) == kOk) {
          if (!info.valid_data) continue;
          std::lock_guard<std::mutex> lock(mutex);
          if (!rejects.ok(SampleTopic::kScan, check(batch, limits)) ||
              !rejects.on_own_topic(SampleTopic::kScan, batch.robot_id(), robot))
            continue;
          for (const gen::LaserScan& s : batch.scans()) {
            if (!rejects.ok(SampleTopic::kScan, check(s, limits)) || s.env_id() != options.env) continue;
            push(ScanEvent{
                robot, s.session(), s.episode(), s.tick(), s.episode_seed(), {s.x_m(), s.y_m(), s.theta_rad()}});
          }
        }
        break;
      }
      case Source::kAction: {
        gen::ActionBatch batch;
        while (reader->take_next_sample(&batch, &info) == kOk) {
          if (!info.valid_data) continue;
          std::lock_guard<std::mutex> lock(mutex);
          if (!rejects.ok(SampleTopic::kAction, check(batch, limits)) ||
              !rejects.on_own_topic(SampleTopic::kAction, batch.robot_id(), robot))
            continue;
          for (const gen::Action& a : batch.actions()) {
            if (!rejects.ok(SampleTopic::kAction, check(a, limits)) || a.env_id() != options.env) continue;
            push(ActionEvent{robot, a.episode(), a.tick(), static_cast<Action>(a.move())});
          }
        }
        break;
      }
      case Source::kTrajectory: {
        gen::TrajectoryBatch batch;
        while (reader->take_next_sample(&batch, &info) == kOk) {
          if (!info.valid_data) continue;
          std::lock_guard<std::mutex> lock(mutex);
          if (!rejects.ok(SampleTopic::kTrajectory, check(batch, limits)) ||
              !rejects.on_own_topic(SampleTopic::kTrajectory, batch.robot_id(), robot))
            continue;
          for (const gen::Trajectory& t : batch.trajectories()) {
            if (!rejects.ok(SampleTopic::kTrajectory, check(t, limits))) continue;
            push(TrajectoryEvent{robot, t.env_id(), t.episode(), t.seq(), t.values_m()});
          }
        }
        break;
      }
      case Source::kSummary: {
        gen::EpisodeSummary s;
        while (reader->take_next_sample(&s, &info) == kOk) {
          if (!info.valid_data) continue;
          std::lock_guard<std::mutex> lock(mutex);
          if (!rejects.ok(SampleTopic::kSummary, check(s, limits))) continue;
          push(SummaryEvent{s.env_id(), s.episode(), s.last(), s.steps(), s.exploration_rate(), s.success(),
                            s.collided(), std::vector<double>(s.path_length_m().begin(), s.path_length_m().end()),
                            std::vector<std::uint32_t>(s.missed_deadlines().begin(), s.missed_deadlines().end())});
        }
        break;
      }
      case Source::kLinks: {
        gen::LinkStats l;
        while (reader->take_next_sample(&l, &info) == kOk) {
          if (!info.valid_data) continue;
          std::lock_guard<std::mutex> lock(mutex);
          if (!rejects.ok(SampleTopic::kLinks, check(l, limits)) ||
              !rejects.on_own_topic(SampleTopic::kLinks, l.robot_id(), robot))
            continue;
          push(LinkEvent{l.robot_id(), l.sender(), l.episode(), l.sent(), l.arrived(), l.decided(), l.let_through(),
                         l.bytes_arrived()});
        }
        break;
      }
    }
    woken.notify_one();
  }

  void lose(const std::string& why) {
    if (following && !world.last().done) status_lost = ++stats.lost_episodes;
    following = false;
    std::fprintf(stderr,
                 "mapless-view: stopped following env %d episode %u at tick %llu: %s; it resumes at the next episode\n",
                 options.env, episode, static_cast<unsigned long long>(tick), why.c_str());
  }

  static bool same(const Pose& a, const Pose& b) {
    return a.x_m == b.x_m && a.y_m == b.y_m && a.theta_rad == b.theta_rad;
  }

  // Checks the scans' poses of the current tick against the world's.
  bool verify() {
    auto it = scan_poses.find({episode, tick});
    if (it == scan_poses.end()) return true;
    for (int r = 0; r < robots; ++r) {
      const auto& p = it->second[static_cast<size_t>(r)];
      if (p && !same(*p, world.last().robots[static_cast<size_t>(r)].pose)) {
        lose(tick == 0
                 ? "its world starts elsewhere than the simulator's: check that both read the same experiment and maps"
                 : "robot " + std::to_string(r) + "'s pose differs from the simulator's (a move it did not see)");
        return false;
      }
    }
    return true;
  }

  bool current(std::uint64_t s, std::uint32_t e) const { return following && s == session && e == episode; }
  bool upcoming(std::uint64_t s, std::uint32_t e) const {
    return pending && s == pending->session && e == pending->episode;
  }

  // Starts following an episode from its seed; what was kept of other episodes goes.
  void begin(const Start& start) {
    world.reset(start.seed);
    following = true;
    session = start.session;
    episode = start.episode;
    tick = 0;
    std::erase_if(actions, [&](const auto& kv) { return kv.first.first != episode; });
    std::erase_if(scan_poses, [&](const auto& kv) { return kv.first.first != episode; });
    later_seen_at.reset();
    if (scan_poses.lower_bound({episode, 1}) != scan_poses.end() &&
        scan_poses.lower_bound({episode, 1})->first.first == episode)
      later_seen_at = Clock::now();
    for (auto& t : trajectories) t.clear();
    if (verify()) emit();
  }

  void on(const ScanEvent& s) {
    // Once done, no new episode is begun; the one being followed is still finished.
    if (s.tick == 0 && !finished && !current(s.session, s.episode) && !upcoming(s.session, s.episode)) {
      // A new episode. The current one may still lack samples that are on their way (a repaired
      // action comes up to a heartbeat later than the simulator's next scan): finish it first.
      pending = Start{s.session, s.episode, s.seed, Clock::now()};
    }
    if (!(current(s.session, s.episode) && s.tick >= tick) && !upcoming(s.session, s.episode)) return;
    auto& poses = scan_poses[{s.episode, s.tick}];
    poses.resize(static_cast<size_t>(robots));
    poses[static_cast<size_t>(s.robot)] = s.pose;
    if (current(s.session, s.episode)) {
      if (s.tick == tick) verify();
      if (s.tick > tick && !later_seen_at) later_seen_at = Clock::now();
    }
  }

  void on(const ActionEvent& a) {
    // Kept for the current episode and any later one: an agent's move can arrive before the
    // simulator's scan that starts its episode (they come by different paths). begin() prunes.
    if (following && (a.episode < episode || (a.episode == episode && a.tick < tick))) return;
    if (actions.size() >= kMaxKeptTicks) actions.erase(actions.begin());
    auto& acts = actions[{a.episode, a.tick}];
    acts.resize(static_cast<size_t>(robots));
    acts[static_cast<size_t>(a.robot)] = a.action;
  }

  void on(const TrajectoryEvent& t) {
    auto& l = links[static_cast<size_t>(t.robot)];
    if (!l.any) l.first = l.last = t.seq;
    l.any = true;
    l.first = std::min(l.first, t.seq);
    l.last = std::max(l.last, t.seq);
    ++l.arrived;
    if (t.env == options.env && following && t.episode == episode)
      trajectories[static_cast<size_t>(t.robot)] = t.values;
  }

  void on(const LinkEvent& l) {
    agent_links[{l.to, l.from}] = l;
    links_dirty = true;
  }

  // The links' figures, once per batch of samples that changed them: each link as its receiving
  // agent counts it (the latest it published, after an episode), and each robot's broadcasts as
  // this viewer receives them.
  void emit_links() {
    if (!links_dirty) return;
    links_dirty = false;
    messages.clear();
    nlohmann::json list = nlohmann::json::array(), seen = nlohmann::json::array();
    std::uint32_t after = 0;
    for (const auto& [key, l] : agent_links) {
      list.push_back({{"from", l.from},
                      {"to", l.to},
                      {"sent", l.sent},
                      {"arrived", l.arrived},
                      {"decided", l.decided},
                      {"let_through", l.let_through},
                      {"bytes_arrived", l.bytes_arrived}});
      after = std::max(after, l.episode);
    }
    for (int r = 0; r < robots; ++r) {
      const auto& l = links[static_cast<size_t>(r)];
      seen.push_back({{"from", r}, {"sent", l.any ? l.last - l.first + 1 : 0}, {"arrived", l.arrived}});
    }
    encoder.encode_links({{"episode", after}, {"links", list}, {"seen_by_view", seen}}, wall_ns(), messages);
    publish(true);
  }

  void on(const SummaryEvent& s) {
    if (finished) return;  // only the last figures of the links are still taken
    if (s.env != options.env) return;
    status_episodes = ++stats.episodes;
    messages.clear();
    const std::uint64_t now = wall_ns();
    encoder.encode_episode({{"env", s.env},
                            {"episode", s.episode},
                            {"steps", s.steps},
                            {"exploration_rate", s.exploration_rate},
                            {"success", s.success},
                            {"collided", s.collided},
                            {"path_length_m", s.path_length_m},
                            {"missed_deadlines", s.missed_deadlines}},
                           now, messages);
    publish(true);
    if (options.progress)
      std::fprintf(stderr, "mapless-view: env %d episode %u: %llu steps, exploration rate %.3f%s\n", s.env, s.episode,
                   static_cast<unsigned long long>(s.steps), s.exploration_rate,
                   s.success ? ", success" : (s.collided ? ", collision" : ""));
    if ((options.episodes > 0 && static_cast<std::int64_t>(stats.episodes) >= options.episodes) ||
        (s.last && options.stop_after_last))
      finished = true;
  }

  void publish(bool live) {
    if (recorder && record_status.is_ok()) {
      record_status = view::write_messages(*recorder, messages);
      if (record_status.is_ok()) stats.recorded_messages = recorder->message_count();
    }
    if (server && live) server->publish(messages);
  }

  // The frame of the world's current state, to the recording, and live when it is due.
  void emit() {
    status_ticks = ++stats.ticks;
    messages.clear();
    view::Frame f = view::world_frame(world, options.env, episode, wall_ns());
    for (int r = 0; r < robots; ++r)
      f.robots[static_cast<size_t>(r)].trajectory_m = trajectories[static_cast<size_t>(r)];
    encoder.encode(f, messages);
    const auto now = Clock::now();
    const bool due =
        tick == 0 || world.last().done || now - last_live >= std::chrono::duration<double>(1.0 / options.max_rate_hz);
    if (due && server) {
      last_live = now;
      ++stats.live_frames;
    }
    publish(due);
  }

  // The moves of the current tick that never came, found from the simulator's scans of the next
  // tick: every combination of the four moves and staying put (a robot that missed its deadline
  // stays) for the robots without a move, the one that gives every robot the pose it was scanned
  // at. False when the next scans are not all here or no combination (or too many) fits.
  bool infer_missing(std::vector<std::optional<Action>>& acts) {
    const auto next = scan_poses.find({episode, tick + 1});
    if (next == scan_poses.end()) return false;
    for (const auto& p : next->second)
      if (!p) return false;
    std::vector<int> unknown;
    for (int r = 0; r < robots; ++r)
      if (!acts[static_cast<size_t>(r)]) unknown.push_back(r);
    if (unknown.size() > 4) return false;  // 5^4 worlds stepped at most
    constexpr Action kChoices[] = {Action::kPlusX, Action::kMinusX, Action::kPlusY, Action::kMinusY, Action::kStay};
    std::vector<Action> step(static_cast<size_t>(robots));
    for (int r = 0; r < robots; ++r)
      if (acts[static_cast<size_t>(r)]) step[static_cast<size_t>(r)] = *acts[static_cast<size_t>(r)];
    int combos = 1;
    for (size_t i = 0; i < unknown.size(); ++i) combos *= 5;
    for (int c = 0; c < combos; ++c) {
      int code = c;
      for (int r : unknown) {
        step[static_cast<size_t>(r)] = kChoices[code % 5];
        code /= 5;
      }
      World trial = world;
      if (!trial.step(step).is_ok() || trial.last().done) continue;  // scans of the next tick: it went on
      bool fits = true;
      for (int r = 0; r < robots && fits; ++r)
        fits = same(*next->second[static_cast<size_t>(r)], trial.last().robots[static_cast<size_t>(r)].pose);
      if (!fits) continue;
      for (int r : unknown) acts[static_cast<size_t>(r)] = step[static_cast<size_t>(r)];
      stats.inferred_moves += unknown.size();
      return true;
    }
    return false;
  }

  // Steps the world while every robot's action for the current tick is known; moves on to the
  // next episode once this one is done (or given up on).
  void advance() {
    for (;;) {
      const bool open = following && !world.last().done;
      if (!open) {
        if (!pending) return;
        const Start start = *pending;
        pending.reset();
        begin(start);
        continue;
      }
      auto& acts = actions[{episode, tick}];
      acts.resize(static_cast<size_t>(robots));
      bool all = true;
      for (const auto& a : acts) all = all && a.has_value();
      if (!all) {
        if (pending && Clock::now() - pending->seen > kNextEpisodeGrace) {
          lose("the next episode began and this one's moves did not all come");
          continue;
        }
        if (!later_seen_at || Clock::now() - *later_seen_at < kStayGrace) return;
        if (!infer_missing(acts)) {
          lose("the moves of tick " + std::to_string(tick) +
               " did not all come and the next scans do not tell them (samples lost: the viewer fell behind the run)");
          continue;
        }
      }
      std::vector<Action> step(static_cast<size_t>(robots));
      for (int r = 0; r < robots; ++r) step[static_cast<size_t>(r)] = *acts[static_cast<size_t>(r)];
      if (auto st = world.step(step); !st.is_ok()) {
        lose(st.message());
        continue;
      }
      actions.erase({episode, tick});
      scan_poses.erase({episode, tick});
      ++tick;
      later_seen_at.reset();
      if (const auto it = scan_poses.upper_bound({episode, tick}); it != scan_poses.end() && it->first.first == episode)
        later_seen_at = Clock::now();
      if (!verify()) continue;
      emit();
    }
  }
};

ViewApp::ViewApp(const ExperimentFile& experiment, std::vector<std::shared_ptr<const MapModel>> maps,
                 ViewOptions options)
    : impl_(std::make_unique<Impl>(experiment, std::move(maps), std::move(options))) {}

ViewApp::~ViewApp() = default;

int ViewApp::port() const { return impl_->server ? impl_->server->port() : -1; }

Status ViewApp::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  s.open_scans(stop);
  std::deque<Event> batch;
  // After the last episode, the agents' figures of it are still on their way, and the episode
  // followed may still lack a late move: a moment for them (longer while that episode is open).
  std::optional<Clock::time_point> finished_at;
  auto done = [&] {
    if (!finished_at) return false;
    const auto waited = Clock::now() - *finished_at;
    const bool open = s.following && !s.world.last().done;
    return waited >= std::chrono::milliseconds(open ? 1500 : 500);
  };
  while (!stop.load() && !done()) {
    if (s.finished && !finished_at) finished_at = Clock::now();
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      s.woken.wait_for(lock, std::chrono::milliseconds(20), [&] { return !s.inbox.empty() || stop.load(); });
      batch.swap(s.inbox);
      if (s.overflowed) {
        s.overflowed = false;
        lock.unlock();
        s.lose("more samples waited than it could take (the viewer is too slow for this run)");
      }
    }
    for (const auto& e : batch) {
      std::visit([&](const auto& ev) { s.on(ev); }, e);
      s.advance();
    }
    batch.clear();
    s.emit_links();
    s.advance();  // a missing action may have timed out
    if (!s.record_status.is_ok()) break;
  }
  if (s.following && !s.world.last().done) {
    std::string missing;
    auto it = s.actions.find({s.episode, s.tick});
    for (int r = 0; r < s.robots; ++r)
      if (it == s.actions.end() || it->second.size() <= static_cast<size_t>(r) || !it->second[static_cast<size_t>(r)])
        missing.append(" ").append(std::to_string(r));
    std::fprintf(stderr,
                 "mapless-view: stopped in env %d episode %u at tick %llu, waiting for the moves of robot(s)%s%s\n",
                 s.options.env, s.episode, static_cast<unsigned long long>(s.tick),
                 missing.empty() ? " (none)" : missing.c_str(), s.later_seen_at ? "" : " (and later scans)");
  }
  Status closed = s.recorder ? s.recorder->close() : Status::ok();
  if (s.server) {
    const auto st = s.server->stats();
    s.stats.dropped_client_messages = st.messages_dropped;
    s.stats.dropped_clients = st.clients_dropped;
    s.server->stop();
  }
  if (!s.record_status.is_ok()) return s.record_status;
  return closed;
}

ViewStats ViewApp::stats() const {
  ViewStats out = impl_->stats;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  out.rejected_samples = impl_->rejects.total();
  if (impl_->server) {
    const auto st = impl_->server->stats();
    out.dropped_client_messages = st.messages_dropped;
    out.dropped_clients = st.clients_dropped;
  }
  return out;
}

std::string ViewApp::rejected_summary() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->rejects.summary();
}

}  // namespace mapless::dds
