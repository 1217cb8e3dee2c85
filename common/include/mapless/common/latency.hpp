#pragma once
// A latency histogram that allocates nothing: log-spaced bins from 1 microsecond to 100 seconds,
// each 2 % wide, so that quantiles are within 2 % of the exact ones.

#include <array>
#include <cmath>
#include <cstdint>

namespace mapless {

/// Counts latencies in microseconds; quantiles from the bins. Fixed size, no allocation.
class LatencyHistogram {
 public:
  static constexpr double kMinUs = 1.0;
  static constexpr double kGrowth = 1.02;  // each bin's upper edge over its lower edge
  static constexpr int kBins = 931;        // 1.02^931 > 1e8: up to 100 s

  /// Adds one latency, microseconds; below 1 us counts as 1 us, above 100 s as 100 s.
  void add(double us) {
    int b = 0;
    if (us > kMinUs) b = static_cast<int>(std::log(us / kMinUs) / std::log(kGrowth));
    if (b >= kBins) b = kBins - 1;
    ++bins_[static_cast<size_t>(b)];
    ++count_;
  }
  std::uint64_t count() const { return count_; }
  /// The latency below which a fraction q (0..1) of the samples lie, microseconds (the geometric
  /// middle of its bin); 0 when empty.
  double quantile(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[static_cast<size_t>(b)];
      if (seen >= rank && seen > 0) return kMinUs * std::pow(kGrowth, b + 0.5);
    }
    return kMinUs * std::pow(kGrowth, kBins);
  }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
};

}  // namespace mapless
