#include "cellbench/cli/tracker_commands.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/tracker/frame_clock.hpp"
#include "cellbench/tracker/ndi_session.hpp"
#include "cellbench/tracker/serial_transport.hpp"
#include "cellbench/tracker/tcp_transport.hpp"
#include "cellbench/tracker/tracker_error.hpp"

namespace cellbench::cli {
namespace {

constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE: the tracker did not answer

struct ProbeOptions {
  std::string tcp;
  std::string serial;
  unsigned baud = 115200;
  int frames = 10;
  bool bx = false;
  bool json = false;
  double timeout_s = 10.0;
};

struct ProbedRecord {
  tracker::ToolRecord tool;
};

const char* status_name(tracker::ToolStatus s) {
  switch (s) {
    case tracker::ToolStatus::kValid:
      return "ok";
    case tracker::ToolStatus::kMissing:
      return "missing";
    case tracker::ToolStatus::kDisabled:
      return "disabled";
    case tracker::ToolStatus::kUnoccupied:
      return "unoccupied";
  }
  return "missing";
}

std::string handle_hex(std::uint8_t h) {
  std::array<char, 4> b{};
  std::snprintf(b.data(), b.size(), "%02X", h);
  return b.data();
}

std::unique_ptr<tracker::Transport> make_transport(const ProbeOptions& o) {
  if (!o.serial.empty()) return std::make_unique<tracker::SerialTransport>(o.serial, 9600);
  std::string host = o.tcp;
  std::uint16_t port = tracker::TcpTransport::kDefaultPort;
  if (const auto colon = o.tcp.rfind(':'); colon != std::string::npos) {
    host = o.tcp.substr(0, colon);
    port = static_cast<std::uint16_t>(std::stoul(o.tcp.substr(colon + 1)));
  }
  return std::make_unique<tracker::TcpTransport>(host, port);
}

int run_probe(CommandContext& ctx, const ProbeOptions& o) {
  using Clock = std::chrono::steady_clock;
  tracker::LinkStats stats;
  std::vector<tracker::ToolRecord> printed;
  std::size_t frames = 0;
  double elapsed_s = 0.0;
  std::string failure;
  try {
    auto transport = make_transport(o);
    transport->open(std::chrono::milliseconds(3000));
    tracker::NdiSessionConfig cfg;
    cfg.use_bx = o.bx;
    cfg.serial_baud = o.baud;
    tracker::NdiSession session(*transport, cfg, stats);
    session.start();
    tracker::FrameClock clock;
    tracker::TrackingReply reply;
    const auto t0 = Clock::now();
    const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(o.timeout_s));
    Clock::time_point first{};
    Clock::time_point last{};
    while (frames < static_cast<std::size_t>(o.frames) && Clock::now() < deadline) {
      std::int64_t t_send = 0;
      std::int64_t t_recv = 0;
      if (session.poll(reply, t_send, t_recv) != tracker::PollOutcome::kReply) continue;
      const tracker::ToolRecord* timed = nullptr;
      for (const auto& t : reply.tools) {
        if (t.has_frame) {
          timed = &t;
          break;
        }
      }
      if (timed == nullptr) continue;
      if (clock.update(timed->frame, static_cast<double>(t_recv) * 1e-6).first !=
          tracker::FrameClock::Verdict::kNew) {
        continue;  // the same frame polled again
      }
      last = Clock::now();
      if (frames == 0) first = last;
      ++frames;
      printed.insert(printed.end(), reply.tools.begin(), reply.tools.end());
    }
    session.stop();
    elapsed_s = std::chrono::duration<double>(last - first).count();
    if (frames < static_cast<std::size_t>(o.frames)) {
      failure = "only " + std::to_string(frames) + " of " + std::to_string(o.frames) +
                " frames within " + std::to_string(o.timeout_s) + " s";
    }
  } catch (const tracker::TrackerError& e) {
    failure = e.what();
  } catch (const std::logic_error& e) {  // bad port number in --tcp
    ctx.err << "cellbench tracker probe: bad --tcp '" << o.tcp << "': " << e.what() << "\n";
    return kExitUsage;
  }
  // Rate between the first and the last new frame.
  const double rate_hz =
      frames > 1 && elapsed_s > 0.0 ? static_cast<double>(frames - 1) / elapsed_s : 0.0;
  std::uint64_t missing = 0;
  for (const auto& t : printed) missing += t.status == tracker::ToolStatus::kMissing;

  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& t : printed) {
      nlohmann::json f{{"handle", handle_hex(t.handle)}, {"frame", t.frame}};
      if (t.status == tracker::ToolStatus::kValid) {
        f["q"] = t.q_tracker_tool;
        f["p_mm"] = t.p_tracker_tool_mm;
        f["rms_mm"] = t.rms_mm;
      } else {
        f["q"] = nullptr;
        f["p_mm"] = nullptr;
        f["rms_mm"] = nullptr;
      }
      f["status"] = status_name(t.status);
      list.push_back(std::move(f));
    }
    const nlohmann::json out{{"frames", std::move(list)},
                             {"stats",
                              {{"frames", frames},
                               {"missing", missing},
                               {"crc_errors", stats.crc_errors},
                               {"timeouts", stats.timeouts},
                               {"rate_hz", rate_hz}}}};
    ctx.out << out.dump() << "\n";
  } else {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    for (const auto& t : printed) {
      s << handle_hex(t.handle) << "  frame " << t.frame << "  " << status_name(t.status);
      if (t.status == tracker::ToolStatus::kValid) {
        s.precision(4);
        s << "  q [" << t.q_tracker_tool[0] << " " << t.q_tracker_tool[1] << " "
          << t.q_tracker_tool[2] << " " << t.q_tracker_tool[3] << "]";
        s.precision(2);
        s << "  p_mm [" << t.p_tracker_tool_mm[0] << " " << t.p_tracker_tool_mm[1] << " "
          << t.p_tracker_tool_mm[2] << "]";
        s.precision(4);
        s << "  rms_mm " << t.rms_mm;
      }
      s << "\n";
    }
    s.precision(1);
    s << "frames " << frames << ", missing " << missing << ", crc errors " << stats.crc_errors
      << ", timeouts " << stats.timeouts << ", rate " << rate_hz << " Hz\n";
    ctx.out << s.str();
  }
  if (!failure.empty()) {
    ctx.err << "cellbench tracker probe: " << failure << "\n";
    return kExitUnavailable;
  }
  return kExitOk;
}

}  // namespace

void add_tracker_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* group = app.add_subcommand("tracker", "Commission and inspect the optical tracker");
  group->require_subcommand(1);
  CLI::App* probe = group->add_subcommand(
      "probe", "Initialise an NDI tracker, stream N frames, print them and the link statistics");
  auto o = std::make_shared<ProbeOptions>();
  auto* tcp = probe->add_option("--tcp", o->tcp, "Tracker at HOST[:PORT] (port 8765 by default)");
  auto* serial =
      probe->add_option("--serial", o->serial, "Tracker on serial DEVICE (e.g. /dev/ttyUSB0)");
  tcp->excludes(serial);
  probe->add_option("--baud", o->baud, "Serial baud after COMM (9600 keeps the power-up rate)")
      ->capture_default_str()
      ->check(CLI::IsMember(
          {9600U, 14400U, 19200U, 38400U, 57600U, 115200U, 230400U, 921600U, 1228739U}))
      ->needs(serial);
  probe->add_option("--frames", o->frames, "Frames to stream")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  probe->add_flag("--bx", o->bx, "Poll with BX (binary) instead of TX");
  probe->add_flag("--json", o->json, "Print one JSON object");
  probe->add_option("--timeout-s", o->timeout_s, "Give up streaming after this long")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  probe->callback([&ctx, o, tcp, serial] {
    if (tcp->count() == 0 && serial->count() == 0) {
      throw CLI::RequiredError("one of --tcp or --serial");
    }
    ctx.action = [&ctx, o] { return run_probe(ctx, *o); };
  });
}

}  // namespace cellbench::cli
