#pragma once

#include <cstdint>

#include "cellbench/kuka/latency_histogram.hpp"

namespace cellbench::kuka {

/// A snapshot of the RSI link as seen from the PC.
struct RsiLinkStats {
  std::uint64_t cycles = 0;         ///< well-formed <Rob> datagrams answered
  std::uint64_t late = 0;           ///< late replies reported by the controller (rises of Delay)
  std::uint64_t malformed = 0;      ///< datagrams rejected by the parser (never answered)
  std::uint64_t ring_overflow = 0;  ///< states dropped because the consumer fell behind
  std::uint64_t send_errors = 0;    ///< replies the socket refused
  std::uint64_t clamped = 0;        ///< cycles whose correction hit a limit
  std::int64_t last_delay = 0;      ///< last <Delay D> value
  double period_mean_us = 0.0;      ///< mean host receive interval of consecutive cycles
  double period_jitter_us = 0.0;    ///< standard deviation of that interval
  LatencyPercentiles latency;       ///< receive -> reply sent, on the host
};

}  // namespace cellbench::kuka
