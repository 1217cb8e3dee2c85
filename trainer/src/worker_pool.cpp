#include "mapless/trainer/worker_pool.hpp"

#include <algorithm>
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

WorkerPool::WorkerPool(int threads) {
  for (int i = 1; i < threads; ++i) {
    Helper& h = helpers_.emplace_back();
    h.index = i;
    h.thread = std::thread([this, &h] { loop(h); });
  }
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_release);
  for (auto& h : helpers_) {
    h.posted.fetch_add(1, std::memory_order_release);  // wakes the helper to see stop_
    h.posted.notify_one();
  }
  for (auto& h : helpers_) h.thread.join();
}

void WorkerPool::post(int helper, void (*fn)(void*, int), void* arg) {
  Helper& h = helpers_[static_cast<size_t>(helper)];
  h.fn = fn;
  h.arg = arg;
  h.posted.fetch_add(1, std::memory_order_release);
  h.posted.notify_one();
}

void WorkerPool::wait_all() {
  for (auto& h : helpers_) {
    const std::uint64_t want = h.posted.load(std::memory_order_relaxed);
    for (std::uint64_t now = h.done.load(std::memory_order_acquire); now != want; now = h.done.load(std::memory_order_acquire)) {
      await_change(h.done, now);
    }
  }
}

void WorkerPool::loop(Helper& h) {
  std::uint64_t seen = 0;
  for (;;) {
    await_change(h.posted, seen);
    seen = h.posted.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    h.fn(h.arg, h.index);
    h.done.store(seen, std::memory_order_release);
    h.done.notify_one();
  }
}

int resolve_learner_threads(int configured) {
  if (configured > 0) return configured;
  return std::thread::hardware_concurrency() >= 2 ? 2 : 1;
}

int resolve_train_threads(int configured) {
  if (configured > 0) return configured;
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace mapless
