#include "cellbench/kuka/latency_histogram.hpp"

#include <cmath>

namespace cellbench::kuka {

LatencyHistogram::LatencyHistogram()
    : bins_(std::make_unique<std::array<std::atomic<std::uint32_t>, kBins>>()) {
  reset();
}

void LatencyHistogram::record(double latency_us) noexcept {
  if (!(latency_us >= 0.0)) latency_us = 0.0;
  const double capped =
      latency_us < static_cast<double>(kBins - 1) ? latency_us : static_cast<double>(kBins - 1);
  auto& bin = (*bins_)[static_cast<std::size_t>(capped)];
  // Single writer: a relaxed load + store is enough and cheaper than fetch_add.
  bin.store(bin.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (latency_us > max_us_.load(std::memory_order_relaxed)) {
    max_us_.store(latency_us, std::memory_order_relaxed);
  }
}

LatencyPercentiles LatencyHistogram::percentiles() const {
  LatencyPercentiles p;
  std::uint64_t total = 0;
  for (const auto& b : *bins_) total += b.load(std::memory_order_relaxed);
  p.count = total;
  p.max_us = max_us_.load(std::memory_order_relaxed);
  if (total == 0) return p;
  // Rank-based quantiles (nearest rank); a value in bin k is reported as k + 0.5 us.
  const auto rank = [total](double q) {
    const auto r = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
    return r == 0 ? std::uint64_t{1} : r;
  };
  const std::uint64_t r50 = rank(0.50);
  const std::uint64_t r99 = rank(0.99);
  const std::uint64_t r999 = rank(0.999);
  std::uint64_t seen = 0;
  bool got50 = false;
  bool got99 = false;
  for (std::size_t k = 0; k < kBins; ++k) {
    seen += (*bins_)[k].load(std::memory_order_relaxed);
    const double v = std::fmin(static_cast<double>(k) + 0.5, p.max_us);
    if (!got50 && seen >= r50) {
      p.p50_us = v;
      got50 = true;
    }
    if (!got99 && seen >= r99) {
      p.p99_us = v;
      got99 = true;
    }
    if (seen >= r999) {
      p.p999_us = v;
      break;
    }
  }
  return p;
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  for (std::size_t k = 0; k < kBins; ++k) {
    auto& b = (*bins_)[k];
    b.store(b.load(std::memory_order_relaxed) + (*other.bins_)[k].load(std::memory_order_relaxed),
            std::memory_order_relaxed);
  }
  count_.store(
      count_.load(std::memory_order_relaxed) + other.count_.load(std::memory_order_relaxed),
      std::memory_order_relaxed);
  const double m = other.max_us_.load(std::memory_order_relaxed);
  if (m > max_us_.load(std::memory_order_relaxed)) max_us_.store(m, std::memory_order_relaxed);
}

void LatencyHistogram::reset() noexcept {
  for (auto& b : *bins_) b.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_us_.store(0.0, std::memory_order_relaxed);
}

}  // namespace cellbench::kuka
