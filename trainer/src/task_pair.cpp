#include "mapless/trainer/task_pair.hpp"

#include <chrono>

namespace mapless {
namespace {

// Tells the core this is a spin-wait (lets a sibling hyper-thread run, saves power).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#else
  std::this_thread::yield();
#endif
}

// Spinning longer than this means the other thread is not running (the machine is busy): then
// wait the blocking way, which costs a wake-up but no CPU.
constexpr auto kSpinFor = std::chrono::microseconds(50);

// Waits until `value` is no longer `old`: spins for up to kSpinFor, then blocks.
void await_change(const std::atomic<std::uint64_t>& value, std::uint64_t old) {
  const auto until = std::chrono::steady_clock::now() + kSpinFor;
  for (int i = 0; value.load(std::memory_order_acquire) == old; ++i) {
    if ((i & 63) == 63 && std::chrono::steady_clock::now() >= until) {
      while (value.load(std::memory_order_acquire) == old) value.wait(old, std::memory_order_acquire);
      return;
    }
    cpu_relax();
  }
}

}  // namespace

TaskPair::TaskPair(int threads) {
  if (threads >= 2) helper_ = std::thread([this] { loop(); });
}

TaskPair::~TaskPair() {
  if (!helper_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  posted_.fetch_add(1, std::memory_order_release);  // wakes the helper to see stop_
  posted_.notify_one();
  helper_.join();
}

void TaskPair::post(void (*fn)(void*), void* arg) {
  fn_ = fn;
  arg_ = arg;
  posted_.fetch_add(1, std::memory_order_release);
  posted_.notify_one();
}

void TaskPair::wait() {
  const std::uint64_t want = posted_.load(std::memory_order_relaxed);
  for (std::uint64_t now = done_.load(std::memory_order_acquire); now != want; now = done_.load(std::memory_order_acquire)) {
    await_change(done_, now);
  }
}

void TaskPair::loop() {
  std::uint64_t seen = 0;
  for (;;) {
    await_change(posted_, seen);
    seen = posted_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    fn_(arg_);
    done_.store(seen, std::memory_order_release);
    done_.notify_one();
  }
}

int resolve_learner_threads(int configured) {
  if (configured > 0) return configured;
  return std::thread::hardware_concurrency() >= 2 ? 2 : 1;
}

}  // namespace mapless
