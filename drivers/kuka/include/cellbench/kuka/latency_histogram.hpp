#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

namespace cellbench::kuka {

/// Percentiles of a latency distribution [us].
struct LatencyPercentiles {
  std::uint64_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;
};

/// Fixed-bin histogram of latencies with 1 us resolution up to kBins us (larger values go into
/// the last bin; the exact maximum is kept). One thread records (no allocation, relaxed atomics),
/// any thread may read a snapshot.
class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 100000;  // 100 ms

  LatencyHistogram();

  void record(double latency_us) noexcept;
  LatencyPercentiles percentiles() const;
  void reset() noexcept;
  /// Adds `other`'s counts (call when `other`'s writer has stopped).
  void merge(const LatencyHistogram& other) noexcept;

 private:
  std::unique_ptr<std::array<std::atomic<std::uint32_t>, kBins>> bins_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> max_us_{0.0};
};

}  // namespace cellbench::kuka
