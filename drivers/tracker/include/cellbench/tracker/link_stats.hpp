#pragma once

#include <cstdint>

namespace cellbench::tracker {

/// Counters of one tracker link since it was created. Every dropped reply or byte lands in one.
struct LinkStats {
  std::uint64_t replies = 0;        ///< tracking replies that passed CRC and layout checks
  std::uint64_t samples = 0;        ///< samples handed to the queue (new frame numbers)
  std::uint64_t missing = 0;        ///< tool records reported MISSING
  std::uint64_t crc_errors = 0;     ///< replies whose CRC failed (dropped)
  std::uint64_t timeouts = 0;       ///< replies that did not arrive in time
  std::uint64_t garbage = 0;        ///< frames with a good CRC but a broken layout, or unexpected
  std::uint64_t garbage_bytes = 0;  ///< stale or unframeable bytes discarded
  std::uint64_t device_errors = 0;  ///< ERRORxx replies to tracking commands
  std::uint64_t warnings = 0;       ///< WARNING replies
  std::uint64_t duplicates = 0;   ///< replies repeating the previous frame number (polled too fast)
  std::uint64_t stale = 0;        ///< replies with an older frame number (dropped)
  std::uint64_t frame_gaps = 0;   ///< frames skipped between consecutive samples
  std::uint64_t frame_wraps = 0;  ///< 32-bit frame counter wraps seen
  std::uint64_t frame_resyncs = 0;    ///< frame counter restarts (3 older frames in a row)
  std::uint64_t reconnects = 0;       ///< sessions re-established after a failure
  std::uint64_t queue_overflows = 0;  ///< samples dropped because the queue was full
};

}  // namespace cellbench::tracker
