#pragma once

#include <cstdint>

namespace cellbench::sim_tracker {

/// A fault the simulated tracker applies to its next tracking replies.
struct SimFault {
  enum class Kind : std::uint8_t {
    kFlipCrc,    ///< the next `count` TX/BX replies carry a wrong CRC
    kTruncate,   ///< the next `count` TX/BX replies stop half way (no terminator)
    kStall,      ///< for `duration_s` the link swallows input and sends nothing
    kFrameWrap,  ///< jump the frame counter so it wraps past 2^32 after `frames_before_wrap`
  };
  Kind kind = Kind::kFlipCrc;
  std::uint32_t count = 1;
  double duration_s = 0.0;
  std::uint32_t frames_before_wrap = 10;
};

}  // namespace cellbench::sim_tracker
