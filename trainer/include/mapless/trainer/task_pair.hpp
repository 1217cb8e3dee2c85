#pragma once
// Two tasks at once: one on the caller's thread, one on a helper thread (the PPO update runs the
// actor's and the critic's passes side by side).

#include <atomic>
#include <cstdint>
#include <thread>
#include <type_traits>

namespace mapless {

/// Runs pairs of tasks at once, the first on a helper thread and the second on the caller's, and
/// returns when both are done. Each side waiting for the other spins for up to 50 us before it
/// sleeps: handing work to a sleeping thread costs tens of microseconds where idle CPUs halt
/// (virtual machines), and a pair of the PPO update takes about a hundred; past 50 us the other
/// thread is not running (a busy machine) and spinning would only take its CPU. Make one object for
/// a burst of work (one update), not for a whole run. With one thread both tasks run on the
/// caller's thread, the first first. Either way each task computes exactly what it would alone.
class TaskPair {
 public:
  /// `threads` is 1 (no helper) or 2.
  explicit TaskPair(int threads);
  ~TaskPair();
  TaskPair(const TaskPair&) = delete;
  TaskPair& operator=(const TaskPair&) = delete;

  /// Runs first() and second() and returns when both have returned. Neither may throw.
  template <class F, class G>
  void run(F&& first, G&& second) {
    if (!helper_.joinable()) {
      first();
      second();
      return;
    }
    post(&invoke<F>, &first);
    second();
    wait();
  }

  /// The number of threads the tasks run on (1 or 2).
  int threads() const { return helper_.joinable() ? 2 : 1; }

 private:
  template <class F>
  static void invoke(void* f) {
    (*static_cast<std::remove_reference_t<F>*>(f))();
  }
  void post(void (*fn)(void*), void* arg);
  void wait();
  void loop();

  void (*fn_)(void*) = nullptr;
  void* arg_ = nullptr;
  std::atomic<std::uint64_t> posted_{0}, done_{0};
  std::atomic<bool> stop_{false};
  std::thread helper_;  // last: started once the members it reads exist
};

/// The learner threads a PpoConfig's `learner_threads` asks for: 0 = two when this machine has two
/// cores or more, else one.
int resolve_learner_threads(int configured);

}  // namespace mapless
