#include "cellbench/cli/progress_display.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cellbench::cli {
namespace {

using nlohmann::json;

std::string number_text(const json& v, int decimals) {
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (!v.is_number()) return "";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v.get<double>();
  return s.str();
}

/// "P3" for a pose name, "pose 3" for a pose number, "" otherwise.
std::string pose_text(const json& p) {
  const json& pose = p.contains("pose") ? p["pose"] : json();
  if (pose.is_string()) return pose.get<std::string>();
  if (pose.is_number()) return "pose " + number_text(pose, 0);
  return "";
}

std::string text_of(const json& p, const char* key) {
  const auto it = p.find(key);
  return it != p.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool terminal(const std::string& state) {
  return state == "done" || state == "aborted" || state == "failed" || state == "interrupted";
}

}  // namespace

ProgressDisplay::ProgressDisplay(std::ostream& out, std::int64_t run_id, bool tty, int width)
    : out_(out), run_id_(run_id), tty_(tty), width_(std::max(width, 20)) {}

std::string ProgressDisplay::format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "--";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

std::string ProgressDisplay::bar_line() const {
  const json& p = last_;
  const std::int64_t done = p.is_object() ? p.value("done", std::int64_t{0}) : 0;
  const std::int64_t total = p.is_object() ? p.value("total", std::int64_t{0}) : 0;
  const double frac =
      total > 0 ? std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0)
                : 0.0;
  constexpr int kBar = 20;
  const int filled = static_cast<int>(frac * kBar);
  std::string line = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                     std::string(static_cast<std::size_t>(kBar - filled), '.') + "] ";
  line += std::to_string(done) + "/" + (total > 0 ? std::to_string(total) : "?");
  if (total > 0) line += " " + std::to_string(static_cast<int>(frac * 100.0)) + "%";
  const json eta = p.is_object() && p.contains("eta_s") ? p["eta_s"] : json();
  line += "  ETA " + (eta.is_number() ? format_duration(eta.get<double>()) : std::string("--"));
  const std::string pose = p.is_object() ? pose_text(p) : "";
  if (!pose.empty()) {
    line += "  " + pose;
    if (p.contains("cycle") && p["cycle"].is_number()) line += " c" + number_text(p["cycle"], 0);
  }
  const json dev =
      p.is_object() && p.contains("latest_deviation_mm") ? p["latest_deviation_mm"] : json();
  if (dev.is_number()) line += "  dev " + number_text(dev, 4) + " mm";
  std::string phase = p.is_object() ? text_of(p, "phase") : "";
  if (state_ == "paused") phase = "paused";
  if (phase.empty()) phase = state_;
  if (!phase.empty()) line += "  " + phase;
  const std::string message = p.is_object() ? text_of(p, "message") : "";
  if (!message.empty()) line += ": " + message;
  if (static_cast<int>(line.size()) > width_ - 1) {
    line.resize(static_cast<std::size_t>(width_ - 1));
  }
  return line;
}

std::string ProgressDisplay::plain_line() const {
  const json& p = last_;
  std::ostringstream s;
  s << "run #" << run_id_;
  if (!p.is_object()) return s.str();
  const std::int64_t done = p.value("done", std::int64_t{0});
  const std::int64_t total = p.value("total", std::int64_t{0});
  s << " " << done << "/" << (total > 0 ? std::to_string(total) : "?");
  if (total > 0) {
    s << " (" << static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total))
      << "%)";
  }
  const json eta = p.contains("eta_s") ? p["eta_s"] : json();
  s << " ETA " << (eta.is_number() ? format_duration(eta.get<double>()) : std::string("--"));
  const std::string pose = pose_text(p);
  if (!pose.empty()) s << " " << pose;
  if (!pose.empty() && p.contains("cycle") && p["cycle"].is_number()) {
    s << " cycle " << number_text(p["cycle"], 0);
  }
  const json dev = p.contains("latest_deviation_mm") ? p["latest_deviation_mm"] : json();
  if (dev.is_number()) s << " deviation " << number_text(dev, 4) << " mm";
  const std::string phase = text_of(p, "phase");
  if (!phase.empty()) s << " " << phase;
  const std::string message = text_of(p, "message");
  if (!message.empty()) s << ": " << message;
  return s.str();
}

void ProgressDisplay::clear_bar() {
  if (tty_ && bar_drawn_) {
    out_ << "\r\x1b[K";
    bar_drawn_ = false;
  }
}

void ProgressDisplay::draw() {
  if (tty_) {
    out_ << "\r" << bar_line() << "\x1b[K";
    bar_drawn_ = true;
  }
  out_.flush();
}

void ProgressDisplay::progress(const json& params) {
  last_ = params;
  if (tty_) {
    draw();
    return;
  }
  // One line per change of what the run is doing; repeated identical updates are not printed.
  std::ostringstream key;
  key << params.value("done", std::int64_t{0}) << "|" << text_of(params, "phase") << "|"
      << pose_text(params) << "|" << text_of(params, "message");
  if (key.str() == last_plain_) return;
  last_plain_ = key.str();
  out_ << plain_line() << "\n";
  out_.flush();
}

void ProgressDisplay::state(const json& params) {
  const std::string from = text_of(params, "from");
  const std::string to = text_of(params, "to");
  state_ = to;
  const std::string reason = text_of(params, "reason");
  // The moving/settling/measuring cycle shows in the bar; pauses, resumes, calibration and the
  // end are worth a line of their own.
  if (to == "paused" || from == "paused" || to == "calibrating" || terminal(to)) {
    note("run #" + std::to_string(run_id_) + ": " + from + " -> " + to +
         (reason.empty() ? "" : " (" + reason + ")"));
  } else if (tty_) {
    draw();
  }
}

void ProgressDisplay::note(const std::string& line) {
  if (tty_ && bar_drawn_ && terminal(state_)) {
    draw();  // the final bar stays on screen, the end follows below it
    out_ << "\n";
    bar_drawn_ = false;
  }
  clear_bar();
  out_ << line << "\n";
  if (tty_ && last_.is_object() && !terminal(state_)) {
    draw();
  } else {
    out_.flush();
  }
}

void ProgressDisplay::finish() {
  if (tty_ && bar_drawn_) {
    out_ << "\n";
    bar_drawn_ = false;
  }
  out_.flush();
}

}  // namespace cellbench::cli
