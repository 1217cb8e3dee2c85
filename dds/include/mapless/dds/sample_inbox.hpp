#pragma once
// The inbox of received samples: the last few samples of one kind (an env's scans; another
// robot's trajectories) by (episode, tick), in fixed slots, so that receiving allocates nothing and
// a stray sample (a far-future tick, a duplicate) cannot displace the one a tick waits for.
// Plain C++: works on any type with episode() and tick() accessors (the generated DDS types).

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace mapless::dds {

/// (episode, tick) of a sample; ordered by episode, then tick.
using TickKey = std::pair<std::uint32_t, std::uint64_t>;

/// The last `Slots` samples of type `T` by (episode, tick).
template <class T, std::size_t Slots = 4>
struct RecentSamples {
  static constexpr std::size_t kSlots = Slots;
  std::array<T, kSlots> samples;
  // Each slot's (episode, tick), kept beside the samples: the generated accessors are calls, and
  // scanning 64 slots of 7 senders through them was 1.5 % of an 8-agent run.
  std::array<TickKey, kSlots> keys{};
  std::array<bool, kSlots> used{};

  static TickKey key(const T& s) { return {s.episode(), s.tick()}; }
  static std::size_t residue(const TickKey& k) { return static_cast<std::size_t>(k.second % kSlots); }

  /// Keeps `s`, in place of the same tick's sample, else of a free slot, else of the oldest.
  void put(const T& s) {
    const TickKey k = key(s);
    std::size_t same = kSlots, free = kSlots, oldest = kSlots;
    for (std::size_t i = 0; i < kSlots; ++i) {
      if (!used[i]) {
        if (free == kSlots) free = i;
      } else if (keys[i] == k) {
        same = i;
        break;
      } else if (oldest == kSlots || keys[i] < keys[oldest]) {
        oldest = i;
      }
    }
    const std::size_t slot = same != kSlots ? same : free != kSlots ? free : oldest;
    if (used[slot]) --per_residue_[residue(keys[slot])];
    samples[slot] = s;
    keys[slot] = k;
    used[slot] = true;
    ++per_residue_[residue(k)];
    hint_[residue(k)] = static_cast<std::uint16_t>(slot);
  }

  /// The sample of (episode, tick) `k`, or nullptr. Usually without a scan of the slots: the slot
  /// the last sample of k's tick residue went to is looked at first, and a residue with no sample
  /// (a tick not yet in) is known at once. (Scanning 64 slots of 7 senders for every environment
  /// was 9 % of an 8-agent run with 16 environments per sample.)
  const T* at(const TickKey& k) const {
    const std::size_t r = residue(k);
    if (per_residue_[r] == 0) return nullptr;
    const std::size_t h = hint_[r];
    if (used[h] && keys[h] == k) return &samples[h];
    if (per_residue_[r] == 1 && used[h] && residue(keys[h]) == r) return nullptr;  // the only one is another tick
    for (std::size_t i = 0; i < kSlots; ++i) {
      if (used[i] && keys[i] == k) return &samples[i];
    }
    return nullptr;
  }

  /// The slot of the newest sample later than `after` (of any sample when `after` is null), or
  /// kSlots when there is none.
  std::size_t newest_after(const TickKey* after) const {
    std::size_t newest = kSlots;
    for (std::size_t i = 0; i < kSlots; ++i) {
      if (!used[i] || (after != nullptr && keys[i] <= *after)) continue;
      if (newest == kSlots || keys[i] > keys[newest]) newest = i;
    }
    return newest;
  }

  /// True when a sample later than `k` is in.
  bool any_after(const TickKey& k) const { return newest_after(&k) != kSlots; }

  /// Forgets every sample up to and including `k`.
  void forget_up_to(const TickKey& k) {
    forget_if([&](const T&, const TickKey& key) { return key <= k; });
  }

  /// Forgets every sample of an episode before `episode`.
  void forget_before_episode(std::uint32_t episode) {
    forget_if([&](const T&, const TickKey& key) { return key.first < episode; });
  }

  /// Forgets every sample for which `drop(sample, key)` is true.
  template <class Drop>
  void forget_if(Drop drop) {
    per_residue_.fill(0);
    for (std::size_t i = 0; i < kSlots; ++i) {
      used[i] = used[i] && !drop(samples[i], keys[i]);
      if (used[i]) ++per_residue_[residue(keys[i])];
    }
  }

  /// Forgets everything.
  void clear() {
    used.fill(false);
    per_residue_.fill(0);
  }

 private:
  // By tick residue (tick % kSlots): how many used slots hold such a tick, and the slot the last
  // one was put in. Kept by put() and forget_if(); `used` is to be changed through them only.
  std::array<std::uint16_t, kSlots> per_residue_{};
  std::array<std::uint16_t, kSlots> hint_{};
};

}  // namespace mapless::dds
