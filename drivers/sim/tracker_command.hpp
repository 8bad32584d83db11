#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cellbench/sim_tracker/sim_tracker_config.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"

namespace CLI {
class App;
}

namespace cellbench::sim {

/// The options of `cellbench-sim tracker` (the device part is shared with `cellbench-sim cell`).
struct TrackerOptions {
  std::uint16_t tcp_port = 8765;
  bool pty = false;
  std::string pty_link;
  std::uint64_t seed = 1;
  double noise_mm = 0.01;
  double rate_hz = 60.0;
  double latency_ms = 0.0;
  std::uint32_t frame_start = 0;
  std::vector<double> base{0, 0, -2000, 1, 0, 0, 0};
  std::vector<double> target{0, 0, 50};
  std::vector<double> circle{500, 0, 800, 100, 10};
  bool reference = false;
  std::vector<double> occlusion;  // period, duration
  int strays = 0;
  std::vector<std::string> faults;
  double duration_s = 0.0;
};

/// Registers the device options (--tcp-port, --pty, --pty-link, --noise-mm, --rate-hz,
/// --latency-ms, --frame-start, --base, --target, --reference, --occlusion, --strays); not
/// --seed, --circle, --fault, --duration-s, which are the tracker command's own.
void add_tracker_device_options(CLI::App& cmd, TrackerOptions& o);
/// The simulated tracker's configuration for `o`.
sim_tracker::SimTrackerConfig make_tracker_config(const TrackerOptions& o);
/// Prints where the started server listens and, with --pty-link, creates the symlink; false
/// (with a message on stderr prefixed by `program`) if the link cannot be made.
bool publish_tracker_link(const sim_tracker::TrackerSimServer& server, const TrackerOptions& o,
                          const std::string& program);
/// Removes the --pty-link symlink, if any.
void unpublish_tracker_link(const TrackerOptions& o);

/// Registers `cellbench-sim tracker ...`; the command's exit status is written to `status`.
void add_tracker_command(CLI::App& app, int& status);

}  // namespace cellbench::sim
