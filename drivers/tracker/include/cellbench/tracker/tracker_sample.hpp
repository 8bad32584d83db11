#pragma once

#include <cstdint>
#include <vector>

#include "cellbench/tracker/tracking_reply.hpp"

namespace cellbench::tracker {

/// One tracking reply as the daemon receives it: the tools' records plus both time bases.
struct TrackerSample {
  std::uint64_t frame = 0;          ///< unwrapped device frame number (monotonic within a session)
  std::uint32_t frame_raw = 0;      ///< the 32-bit number on the wire
  std::uint32_t session = 0;        ///< 1 for the first session, +1 after every re-initialisation
  double t_frame_s = 0.0;           ///< frame × configured period, device time base of the session
  std::int64_t t_host_send_us = 0;  ///< host monotonic time the poll was sent (0 for streams)
  std::int64_t t_host_recv_us = 0;  ///< host monotonic time the reply was complete
  double offset_s = 0.0;            ///< online estimate of host time − device time
  std::vector<ToolRecord> tools;
  std::vector<MarkerPosition> strays;
  std::uint16_t system_status = 0;

  /// The measurement time on the host clock: t_frame_s + offset_s.
  [[nodiscard]] double t_host_estimate_s() const { return t_frame_s + offset_s; }
};

}  // namespace cellbench::tracker
