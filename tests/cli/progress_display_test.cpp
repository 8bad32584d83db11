// ProgressDisplay: the bar and plain lines drawn from progress / state notifications.
#include "cellbench/cli/progress_display.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

namespace {

using cellbench::cli::ProgressDisplay;
using nlohmann::json;

json progress(int done, int total, json eta, json pose, json dev, const std::string& message = "") {
  return json{{"run_id", 7},       {"kind", "test.pose"}, {"phase", "settling"},
              {"done", done},      {"total", total},      {"eta_s", eta},
              {"pose", pose},      {"cycle", 2},          {"latest_deviation_mm", dev},
              {"message", message}};
}

TEST(ProgressDisplay, FormatsDurations) {
  EXPECT_EQ(ProgressDisplay::format_duration(0.4), "0s");
  EXPECT_EQ(ProgressDisplay::format_duration(59.4), "59s");
  EXPECT_EQ(ProgressDisplay::format_duration(65), "1m05s");
  EXPECT_EQ(ProgressDisplay::format_duration(3600 + 125), "1h02m");
  EXPECT_EQ(ProgressDisplay::format_duration(-1), "--");
}

TEST(ProgressDisplay, BarShowsCountEtaPoseDeviationAndPhase) {
  std::ostringstream out;
  ProgressDisplay d(out, 7, true, 120);
  d.progress(progress(3, 12, 95.0, "P3", 0.01234));
  EXPECT_EQ(d.bar_line(),
            "[#####...............] 3/12 25%  ETA 1m35s  P3 c2  dev 0.0123 mm  settling");
  EXPECT_EQ(out.str(), "\r" + d.bar_line() + "\x1b[K");
  // Unknown ETA, a pose number, no deviation yet, unknown total.
  d.progress(progress(0, 0, nullptr, 4, nullptr));
  EXPECT_EQ(d.bar_line(), "[....................] 0/?  ETA --  pose 4 c2  settling");
  // A pause shows in the bar.
  d.state(json{{"run_id", 7}, {"from", "settling"}, {"to", "paused"}, {"reason", "door"}});
  EXPECT_NE(d.bar_line().find("  paused"), std::string::npos) << d.bar_line();
  EXPECT_NE(out.str().find("run #7: settling -> paused (door)\n"), std::string::npos);
}

TEST(ProgressDisplay, BarIsCutToTheTerminalWidth) {
  std::ostringstream out;
  ProgressDisplay d(out, 7, true, 40);
  d.progress(progress(1, 2, 1.0, "P1", 0.5, std::string(200, 'm')));
  EXPECT_EQ(d.bar_line().size(), 39U);
}

TEST(ProgressDisplay, PlainLinesOnlyWhenSomethingChanged) {
  std::ostringstream out;
  ProgressDisplay d(out, 7, false);
  d.progress(progress(1, 4, 30.0, "P1", 0.02));
  d.progress(progress(1, 4, 29.0, "P1", 0.02));  // only the ETA moved: no new line
  d.progress(progress(2, 4, 20.0, "P2", 0.03, "window 2 s"));
  EXPECT_EQ(out.str(),
            "run #7 1/4 (25%) ETA 30s P1 cycle 2 deviation 0.0200 mm settling\n"
            "run #7 2/4 (50%) ETA 20s P2 cycle 2 deviation 0.0300 mm settling: window 2 s\n");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

}  // namespace
