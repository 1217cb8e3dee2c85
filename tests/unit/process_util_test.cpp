#include "process_util.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <vector>

namespace mapless::cli {
namespace {

// Samples every 20 ms of processes that burn `startup_cores` for the first `startup_s`, then
// `steady_cores`, then nearly nothing for the last `tail_s` (shutting down).
std::vector<CpuSample> samples(double total_s, double startup_s, double startup_cores, double steady_cores,
                               double tail_s) {
  std::vector<CpuSample> out;
  double cpu = 0;
  for (double t = 0; t <= total_s + 1e-9; t += 0.02) {
    out.push_back({t, cpu});
    const double rate = t < startup_s ? startup_cores : t < total_s - tail_s ? steady_cores : 0.01;
    cpu += rate * 0.02;
  }
  return out;
}

TEST(BusyCores, MeasuresTheRunNotItsStartOrEnd) {
  // Given 0.5 s of start-up at 2 cores, a run at 1.5 cores until 3.5 s and shutting down after,
  // when the run's span is given, then the cores busy are the run's, not the start-up's.
  const auto s = samples(3.6, 0.5, 2.0, 1.5, 0.1);
  EXPECT_NEAR(busy_cores(s, 0.5, 3.5), 1.5, 0.01);
  // A span that takes in the start-up says so.
  EXPECT_GT(busy_cores(s, 0.0, 1.0), 1.6);
}

TEST(BusyCores, TooShortARunIsNotMeasured) {
  const auto s = samples(1.0, 0.0, 1.0, 1.0, 0.0);
  EXPECT_LT(busy_cores(s, 0.5, 0.52), 0.0);  // no two samples in the middle of 20 ms
  EXPECT_LT(busy_cores({}, 0.0, 1.0), 0.0);
  EXPECT_LT(busy_cores(s, 0.5, 0.5), 0.0);
}

TEST(CpuSeconds, CountsThisProcessAndRefusesAMissingOne) {
  const double before = cpu_seconds(::getpid());
  ASSERT_GE(before, 0.0);
  // Busy for 50 ms of CPU as std::clock counts it (not of wall time: on a loaded machine that can
  // be far less CPU), then the /proc reading must have seen most of it.
  volatile double x = 0;
  const std::clock_t start = std::clock();
  while (static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC < 0.05) x = x + std::sqrt(x + 1.0);
  const double after = cpu_seconds(::getpid());
  EXPECT_GT(after - before, 0.03);
  EXPECT_LT(cpu_seconds(-1), 0.0);
}

}  // namespace
}  // namespace mapless::cli
