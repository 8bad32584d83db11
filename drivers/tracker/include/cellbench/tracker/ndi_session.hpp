#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cellbench/tracker/bx_reply_parser.hpp"
#include "cellbench/tracker/link_stats.hpp"
#include "cellbench/tracker/reply_framer.hpp"
#include "cellbench/tracker/tracking_reply.hpp"
#include "cellbench/tracker/transport.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"

namespace cellbench::tracker {

/// A tool definition (.rom) to load into the tracker with PHRQ + PVWR before PINIT.
struct ToolDefinition {
  std::string rom_path;  ///< read when the session starts; up to 1024 bytes
  char priority = 'D';   ///< PENA priority: S static reference, D dynamic, B button box
};

struct NdiSessionConfig {
  bool use_bx = false;  ///< BX (binary) instead of TX (ASCII)
  std::uint16_t reply_options = 0x0001;
  bool crc_commands = true;           ///< `CMD:`+CRC form; false sends the space form without CRC
  unsigned serial_baud = 115200;      ///< serial: the baud COMM switches to (9600 keeps it)
  bool serial_reset_by_break = true;  ///< serial: start with a break and expect RESETBE6F
  bool tstart_reset_frame_counter =
      false;                          ///< send `TSTART:80` (uncertain option) instead of `TSTART:`
  char default_priority = 'D';        ///< PENA priority for ports that need no .rom
  std::vector<ToolDefinition> tools;  ///< wireless/passive tool definitions to load
  std::chrono::milliseconds reset_timeout{7000};    ///< break -> RESET reply
  std::chrono::milliseconds init_timeout{5000};     ///< INIT, PINIT
  std::chrono::milliseconds command_timeout{1000};  ///< other set-up commands
  std::chrono::milliseconds reply_timeout{500};     ///< TX/BX replies while tracking
  std::chrono::milliseconds comm_switch_delay{
      100};                 ///< after COMM's OKAY, before the host switches
  int command_retries = 2;  ///< extra attempts of a set-up command after a timeout or bad CRC
};

/// How one TX/BX poll ended.
enum class PollOutcome : std::uint8_t {
  kReply,        ///< `reply` holds a checked, parsed tracking reply
  kTimeout,      ///< no complete reply in time (counted; stale bytes drained)
  kBadCrc,       ///< CRC failed (counted, dropped)
  kGarbage,      ///< good CRC but broken layout, or not a reply (counted, dropped)
  kDeviceError,  ///< ERRORxx (counted); see last_device_error()
  kWarning,      ///< WARNING (counted)
};

/// One Combined API session over a transport, run from a single thread: reset, INIT, COMM, tool
/// set-up, TSTART, then TX/BX polls, TSTOP. Set-up failures throw TrackerError (NdiDeviceError
/// for `ERRORxx`); polls never throw for bad data, only when the link itself fails.
class NdiSession {
 public:
  NdiSession(Transport& transport, NdiSessionConfig config, LinkStats& stats);

  /// Brings the tracker from any state to tracking. Throws TrackerError.
  void start();
  /// Sends one TX/BX and reads its reply. `t_send_us`/`t_recv_us` get host monotonic times.
  PollOutcome poll(TrackingReply& reply, std::int64_t& t_send_us, std::int64_t& t_recv_us);
  /// TSTOP (and COMM:00000 on serial, as PLUS does); never throws.
  void stop() noexcept;

  /// Sends a set-up command and returns its checked reply payload (retries on timeout / bad CRC).
  std::string command(std::string_view name, std::string_view params,
                      std::chrono::milliseconds timeout);

  /// Port handles enabled by the last start().
  [[nodiscard]] const std::vector<std::uint8_t>& enabled_handles() const { return handles_; }
  [[nodiscard]] std::uint8_t last_device_error() const { return last_error_code_; }
  [[nodiscard]] bool tracking() const { return tracking_; }

 private:
  /// Reads one frame; false on timeout. Bytes after the frame stay in the framer.
  bool read_frame(std::chrono::milliseconds timeout, std::string& frame);
  void discard_stale();
  void reset_serial();
  void set_up_tools();
  std::vector<std::pair<std::uint8_t, std::uint32_t>> port_handles(std::string_view which);

  Transport& transport_;
  NdiSessionConfig config_;
  LinkStats& stats_;
  TxReplyParser tx_parser_;
  BxReplyParser bx_parser_;
  ReplyFramer framer_;
  std::string rx_;
  std::string poll_command_;
  std::vector<std::uint8_t> handles_;
  std::uint8_t last_error_code_ = 0;
  bool tracking_ = false;
};

}  // namespace cellbench::tracker
