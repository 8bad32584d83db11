#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <string_view>

#include "cellbench/sim_tracker/sim_fault.hpp"
#include "cellbench/sim_tracker/sim_tracker_config.hpp"
#include "cellbench/sim_tracker/truth_source.hpp"

namespace cellbench::sim_tracker {

/// What the simulated tracker counted.
struct SimTrackerCounters {
  std::uint64_t commands = 0;
  std::uint64_t breaks = 0;
  std::uint64_t tracking_replies = 0;
  std::uint64_t errors_sent = 0;
  std::uint64_t crc_flipped = 0;
  std::uint64_t truncated = 0;
  std::uint64_t stalls = 0;
  std::uint64_t connections = 0;
  unsigned baud = 9600;  ///< the baud the simulated tracker is at (COMM / break)
};

/// The protocol engine of the simulated NDI tracker, without any I/O: it takes command lines and
/// returns reply bytes. Modes follow the Combined API: after power-up or a break it needs INIT;
/// tool set-up (PHRQ, PVWR, PHSR, PHF, PINIT, PENA) only outside tracking; TX/BX only while
/// tracking. Accepts both `CMD:params<CRC>` and `CMD params`; answers ERROR04 (bad CRC), ERROR01
/// (unknown command), ERROR0C (wrong mode), ERROR10 (not initialised), ERROR07/0x23 (bad params).
class NdiDevice {
 public:
  struct Reply {
    std::string bytes;
    bool tracking = false;  ///< a TX/BX reply (latency and faults apply)
    unsigned new_baud = 0;  ///< non-zero: switch the link to this baud after sending
  };

  NdiDevice(SimTrackerConfig config, std::shared_ptr<const TruthSource> truth);

  /// One command line without its CR, received at simulation time t_s.
  Reply command(std::string_view line, double t_s);
  /// A serial break: back to the power-up state at 9600 baud; returns "RESETBE6F\r".
  std::string on_break();
  /// Applies a reply fault (flip CRC, truncate, frame wrap). Stalls are the link's business.
  void inject(const SimFault& fault, double t_s);

  [[nodiscard]] std::uint32_t frame_at(double t_s) const;
  [[nodiscard]] unsigned baud() const { return baud_; }
  [[nodiscard]] SimTrackerCounters& counters() { return counters_; }
  [[nodiscard]] const SimTrackerConfig& config() const { return config_; }

 private:
  enum class Mode : std::uint8_t { kReset, kSetup, kTracking };
  struct Port {
    const SimTool* tool = nullptr;
    bool rom_loaded = false;
    bool initialised = false;
    bool enabled = false;
    char priority = 'D';
  };

  Reply dispatch(std::string_view name, std::string_view params, double t_s);
  std::string error(std::uint8_t code);
  std::string tracking_reply(bool binary, std::uint16_t options, double t_s);
  void power_up();

  SimTrackerConfig config_;
  std::shared_ptr<const TruthSource> truth_;
  std::mt19937_64 rng_;
  Mode mode_ = Mode::kReset;
  unsigned baud_ = 9600;
  std::map<std::uint8_t, Port> ports_;
  std::int64_t frame_adjust_ = 0;
  std::uint32_t flip_crc_ = 0;
  std::uint32_t truncate_ = 0;
  SimTrackerCounters counters_;
};

}  // namespace cellbench::sim_tracker
