#pragma once
// A fixed set of threads for bursts of work: in-process training collects each environment chunk's
// rollout on a thread of its own, and the PPO update runs the actor's and the critic's passes side
// by side.

#include <atomic>
#include <cstdint>
#include <deque>
#include <thread>
#include <type_traits>

namespace mapless {

/// Runs tasks at once on the caller's thread and `threads - 1` helper threads, and returns when
/// all are done. Each side waiting for another spins for up to 50 us before it sleeps: handing
/// work to a sleeping thread costs tens of microseconds where idle CPUs halt (virtual machines),
/// and a task of the PPO update takes about a hundred; past 50 us the other thread is not running
/// (a busy machine) and spinning would only take its CPU. Tasks run on the same threads every
/// time, and each computes exactly what it would alone.
class WorkerPool {
 public:
  /// `threads` >= 1; 1 runs everything on the caller's thread.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// The threads the tasks run on, the caller's included.
  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  /// Runs task(i) for every i in [0, threads()) at once: task 0 on the caller's thread, task i on
  /// helper i. Returns when all have returned. No task may throw.
  template <class F>
  void run_each(F&& task) {
    auto call = [&task](int i) { task(i); };
    for (int h = 0; h < static_cast<int>(helpers_.size()); ++h) post(h, &invoke_indexed<decltype(call)>, &call);
    call(0);
    wait_all();
  }

  /// Runs first() and second() at once, the first on a helper thread (on the caller's, before the
  /// second, when there is no helper), and returns when both have returned. Neither may throw.
  template <class F, class G>
  void run(F&& first, G&& second) {
    if (helpers_.empty()) {
      first();
      second();
      return;
    }
    post(0, &invoke<F>, &first);
    second();
    wait_all();
  }

 private:
  struct Helper {
    void (*fn)(void*, int) = nullptr;
    void* arg = nullptr;
    int index = 0;
    std::atomic<std::uint64_t> posted{0}, done{0};
    std::thread thread;  // last: started once the members it reads exist
  };

  template <class F>
  static void invoke(void* f, int) {
    (*static_cast<std::remove_reference_t<F>*>(f))();
  }
  template <class F>
  static void invoke_indexed(void* f, int i) {
    (*static_cast<F*>(f))(i);
  }
  void post(int helper, void (*fn)(void*, int), void* arg);
  void wait_all();
  void loop(Helper& h);

  std::atomic<bool> stop_{false};
  std::deque<Helper> helpers_;  // addresses stay put
};

/// The learner threads a PpoConfig's `learner_threads` asks for: 0 = two when this machine has two
/// cores or more, else one.
int resolve_learner_threads(int configured);

/// The threads in-process training uses, for train.threads: 0 = every core of this machine.
int resolve_train_threads(int configured);

}  // namespace mapless
