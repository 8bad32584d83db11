#include "cellbench/tracker/ndi_session.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <thread>

#include "cellbench/tracker/ascii_reply.hpp"
#include "cellbench/tracker/bx_reply_parser.hpp"
#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/ndi_messages.hpp"
#include "cellbench/tracker/tracker_error.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"
#include "wire_format.hpp"

namespace cellbench::tracker {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

std::string hex(unsigned value, int digits) {
  std::array<char, 16> b{};
  std::snprintf(b.data(), b.size(), "%0*X", digits, value);
  return b.data();
}

char baud_code(unsigned baud) {
  switch (baud) {
    case 9600:
      return '0';
    case 14400:
      return '1';
    case 19200:
      return '2';
    case 38400:
      return '3';
    case 57600:
      return '4';
    case 115200:
      return '5';
    case 921600:
      return '6';
    case 1228739:
      return '7';
    case 230400:
      return 'A';
    default:
      throw TrackerError("baud " + std::to_string(baud) + " has no NDI COMM code");
  }
}

}  // namespace

NdiSession::NdiSession(Transport& transport, NdiSessionConfig config, LinkStats& stats)
    : transport_(transport),
      config_(std::move(config)),
      stats_(stats),
      tx_parser_(config_.reply_options),
      bx_parser_(config_.reply_options) {
  if (transport_.is_serial()) (void)baud_code(config_.serial_baud);
  poll_command_ = format_ndi_command(config_.use_bx ? "BX" : "TX", hex(config_.reply_options, 4),
                                     config_.crc_commands);
}

bool NdiSession::read_frame(std::chrono::milliseconds timeout, std::string& frame) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (auto f = framer_.next()) {
      frame.assign(f->bytes);
      return true;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    rx_.clear();
    if (transport_.read_some(rx_, 4096, left) > 0) framer_.append(rx_);
  }
}

void NdiSession::discard_stale() {
  rx_.clear();
  transport_.drain(rx_);
  stats_.garbage_bytes += rx_.size() + framer_.clear();
}

std::string NdiSession::command(std::string_view name, std::string_view params,
                                std::chrono::milliseconds timeout) {
  const std::string cmd = format_ndi_command(name, params, config_.crc_commands);
  std::string label(name);  // appended piecewise: GCC 12 warns falsely on " " + string (-Wrestrict)
  if (!params.empty()) label.append(" ").append(params);
  std::string frame;
  std::string failure;
  for (int attempt = 0; attempt <= config_.command_retries; ++attempt) {
    discard_stale();
    transport_.write(cmd, config_.command_timeout);
    if (!read_frame(timeout, frame)) {
      ++stats_.timeouts;
      failure = "no reply within " + std::to_string(timeout.count()) + " ms";
      continue;
    }
    const AsciiReply r = AsciiReply::check(frame);
    switch (r.result.kind) {
      case ReplyKind::kOk:
        return std::string(r.payload);
      case ReplyKind::kDeviceError:
        last_error_code_ = r.result.error_code;
        ++stats_.device_errors;
        throw NdiDeviceError(label, r.result.error_code);
      case ReplyKind::kDeviceWarning:
        ++stats_.warnings;
        return std::string(r.payload);
      case ReplyKind::kBadCrc:
        ++stats_.crc_errors;
        failure = "reply failed its CRC";
        break;
      case ReplyKind::kMalformed:
        ++stats_.garbage;
        failure = std::string("malformed reply: ") + r.result.what;
        break;
    }
  }
  throw TrackerError(transport_.describe() + ": " + label + ": " + failure);
}

void NdiSession::reset_serial() {
  transport_.set_baud(9600);
  framer_.clear();
  transport_.send_break();
  std::string frame;
  const auto deadline = Clock::now() + config_.reset_timeout;
  while (Clock::now() < deadline) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (!read_frame(left, frame)) break;
    const AsciiReply r = AsciiReply::check(frame);
    if (r.result.ok() && r.payload == "RESET") return;
    ++stats_.garbage;  // line noise around the break
  }
  throw TrackerError(transport_.describe() + ": no RESET reply to the serial break");
}

std::vector<std::pair<std::uint8_t, std::uint32_t>> NdiSession::port_handles(
    std::string_view which) {
  const std::string reply = command("PHSR", which, config_.command_timeout);
  std::uint32_t n = 0;
  if (reply.size() < 2 || !wire::hex(reply.data(), 2, n) || reply.size() != 2 + 5 * n) {
    ++stats_.garbage;
    throw TrackerError(transport_.describe() + ": malformed PHSR reply '" + reply + "'");
  }
  std::vector<std::pair<std::uint8_t, std::uint32_t>> out;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t h = 0;
    std::uint32_t s = 0;
    if (!wire::hex(reply.data() + 2 + 5 * i, 2, h) || !wire::hex(reply.data() + 4 + 5 * i, 3, s)) {
      throw TrackerError(transport_.describe() + ": malformed PHSR reply '" + reply + "'");
    }
    out.emplace_back(static_cast<std::uint8_t>(h), s);
  }
  return out;
}

void NdiSession::set_up_tools() {
  std::vector<std::pair<std::uint8_t, char>> priorities;
  for (const auto& tool : config_.tools) {
    std::ifstream in(tool.rom_path, std::ios::binary);
    if (!in) throw TrackerError("cannot read tool definition '" + tool.rom_path + "'");
    std::string rom((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (rom.empty() || rom.size() > 1024) {
      throw TrackerError("tool definition '" + tool.rom_path + "' must be 1 to 1024 bytes, is " +
                         std::to_string(rom.size()));
    }
    rom.resize((rom.size() + 63) / 64 * 64, '\0');
    const std::string h = command("PHRQ", "*********1****", config_.command_timeout);
    std::uint32_t handle = 0;
    if (h.size() != 2 || !wire::hex(h.data(), 2, handle)) {
      throw TrackerError("malformed PHRQ reply '" + h + "'");
    }
    for (std::size_t addr = 0; addr < rom.size(); addr += 64) {
      std::string params = hex(handle, 2) + hex(static_cast<unsigned>(addr), 4);
      for (std::size_t i = 0; i < 64; ++i)
        params += hex(static_cast<unsigned char>(rom[addr + i]), 2);
      command("PVWR", params, config_.command_timeout);
    }
    priorities.emplace_back(static_cast<std::uint8_t>(handle), tool.priority);
  }
  for (const auto& [h, s] : port_handles("01")) command("PHF", hex(h, 2), config_.command_timeout);
  for (int round = 0; round < 8; ++round) {
    const auto pending = port_handles("02");
    if (pending.empty()) break;
    for (const auto& [h, s] : pending) command("PINIT", hex(h, 2), config_.init_timeout);
  }
  for (const auto& [h, s] : port_handles("03")) {
    char priority = config_.default_priority;
    for (const auto& [ph, p] : priorities) {
      if (ph == h) priority = p;
    }
    command("PENA", hex(h, 2) + priority, config_.command_timeout);
  }
  handles_.clear();
  for (const auto& [h, s] : port_handles("04")) handles_.push_back(h);
}

void NdiSession::start() {
  tracking_ = false;
  framer_.clear();
  if (transport_.is_serial()) {
    if (config_.serial_reset_by_break) reset_serial();
  } else {
    // No break over TCP: leave tracking mode if an earlier session left the tracker in it.
    try {
      command("TSTOP", "", config_.command_timeout);
    } catch (const NdiDeviceError&) {
      // ERROR0C: not tracking; fine.
    }
  }
  command("INIT", "", config_.init_timeout);
  if (transport_.is_serial() && config_.serial_baud != 9600) {
    const std::string params = std::string(1, baud_code(config_.serial_baud)) + "0000";
    command("COMM", params, config_.command_timeout);
    std::this_thread::sleep_for(config_.comm_switch_delay);
    transport_.set_baud(config_.serial_baud);
  }
  set_up_tools();
  command("TSTART", config_.tstart_reset_frame_counter ? "80" : "", config_.init_timeout);
  tracking_ = true;
}

PollOutcome NdiSession::poll(TrackingReply& reply, std::int64_t& t_send_us,
                             std::int64_t& t_recv_us) {
  t_send_us = now_us();
  transport_.write(poll_command_, config_.command_timeout);
  std::string frame;
  if (!read_frame(config_.reply_timeout, frame)) {
    ++stats_.timeouts;
    discard_stale();
    return PollOutcome::kTimeout;
  }
  t_recv_us = now_us();
  const ReplyParseResult r =
      config_.use_bx ? bx_parser_.parse(frame, reply) : tx_parser_.parse(frame, reply);
  switch (r.kind) {
    case ReplyKind::kOk:
      ++stats_.replies;
      for (const auto& t : reply.tools) {
        if (t.status == ToolStatus::kMissing) ++stats_.missing;
      }
      if (framer_.buffered() > 0) discard_stale();  // nothing may follow a reply
      return PollOutcome::kReply;
    case ReplyKind::kBadCrc:
      ++stats_.crc_errors;
      discard_stale();
      return PollOutcome::kBadCrc;
    case ReplyKind::kMalformed:
      ++stats_.garbage;
      discard_stale();
      return PollOutcome::kGarbage;
    case ReplyKind::kDeviceError:
      ++stats_.device_errors;
      last_error_code_ = r.error_code;
      return PollOutcome::kDeviceError;
    case ReplyKind::kDeviceWarning:
      ++stats_.warnings;
      return PollOutcome::kWarning;
  }
  return PollOutcome::kGarbage;
}

void NdiSession::stop() noexcept {
  try {
    if (!transport_.is_open()) return;
    if (tracking_) command("TSTOP", "", config_.command_timeout);
    tracking_ = false;
    if (transport_.is_serial() && config_.serial_baud != 9600) {
      command("COMM", "00000", config_.command_timeout);
      transport_.set_baud(9600);
    }
  } catch (const std::exception&) {
    // Shutting down: a tracker that does not answer TSTOP is dropped.
  }
}

}  // namespace cellbench::tracker
