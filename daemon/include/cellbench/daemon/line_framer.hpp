#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace cellbench::daemon {

/// Splits a byte stream into '\n'-terminated lines with a length limit.
///
/// Hand-written rather than asio::read_until because read_until gives up on the whole stream when
/// the limit is hit; here an oversized line is reported once (when it passes the limit), its rest
/// is skipped up to the next '\n', and the following lines are delivered normally, so the
/// connection stays usable. A trailing '\r' is removed.
class LineFramer {
 public:
  explicit LineFramer(std::size_t max_line_bytes) : max_(max_line_bytes) {}

  void feed(std::string_view data, const std::function<void(std::string_view)>& on_line,
            const std::function<void()>& on_oversized);

  /// Bytes of the incomplete line held so far.
  [[nodiscard]] std::size_t pending() const { return line_.size(); }

 private:
  std::size_t max_;
  std::string line_;
  bool discarding_ = false;
};

}  // namespace cellbench::daemon
