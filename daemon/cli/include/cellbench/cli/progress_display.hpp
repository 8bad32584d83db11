#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

namespace cellbench::cli {

/// Shows the progress of one run from its `progress` and `state` notifications (docs/api.md).
///
/// On a terminal (tty) it redraws one bar line in place with '\r' (cut to `width` columns) and
/// prints state changes above it; otherwise it prints one plain line per change of the progress
/// (done, phase, pose or message), so logs stay readable.
class ProgressDisplay {
 public:
  ProgressDisplay(std::ostream& out, std::int64_t run_id, bool tty, int width = 80);

  /// A `progress` notification's params (of this run).
  void progress(const nlohmann::json& params);
  /// A `state` notification's params (of this run); shows pauses, resumes and the end.
  void state(const nlohmann::json& params);
  /// A line of text above the bar (or a plain line).
  void note(const std::string& line);
  /// Ends the bar line so what follows starts on a fresh line.
  void finish();

  /// The bar line as drawn (without '\r'), for tests.
  [[nodiscard]] std::string bar_line() const;
  /// The plain line for the last progress (without '\n').
  [[nodiscard]] std::string plain_line() const;

  /// "42s", "3m05s", "1h02m" ("--" for a negative or unknown time).
  static std::string format_duration(double seconds);

 private:
  void draw();
  void clear_bar();

  std::ostream& out_;
  std::int64_t run_id_;
  bool tty_;
  int width_;
  nlohmann::json last_;     ///< the latest progress params (null before the first)
  std::string state_;       ///< the latest run state seen
  std::string last_plain_;  ///< the key of the last plain line printed (done|phase|pose|message)
  bool bar_drawn_ = false;
};

}  // namespace cellbench::cli
