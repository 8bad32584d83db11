#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "cellbench/tracker/tracking_reply.hpp"

namespace cellbench::tracker {

/// One parsed line of the simple tracker line stream (docs/formats.md, "Tracker line stream").
struct LineSample {
  std::uint32_t frame = 0;
  ToolRecord tool;
};

/// Parses the line stream for trackers without the NDI API: one sample per line, either a JSON
/// object `{"handle":"0A","frame":n,"q":[w,x,y,z],"p_mm":[x,y,z],"rms_mm":e,"status":"ok"}` or a
/// CSV row `frame,handle,status,qw,qx,qy,qz,x_mm,y_mm,z_mm,rms_mm`. The format of each line is
/// recognised by its first character ('{' = JSON). Blank lines, `#` comments and a CSV header
/// row starting with "frame" are skipped.
class LineStreamParser {
 public:
  enum class Result : std::uint8_t { kSample, kSkip, kError };

  /// On kError `error` says which field is wrong.
  Result parse(std::string_view line, LineSample& out, std::string& error) const;
};

}  // namespace cellbench::tracker
