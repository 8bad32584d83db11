#include "cellbench/cli/daemon_commands.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/cli/daemon_connection.hpp"

namespace cellbench::cli {
namespace {

using daemon::ControlClientError;
using nlohmann::json;

std::string utc(const json& us) {
  if (!us.is_number_integer()) return "-";
  const std::time_t t = static_cast<std::time_t>(us.get<std::int64_t>() / 1'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M:%S");
  return s.str();
}

void print_status(std::ostream& out, const json& s) {
  out << "cellbenchd " << s.value("version", "?") << " (pid " << s.value("pid", 0) << ", up "
      << std::fixed << std::setprecision(1) << s.value("uptime_s", 0.0) << " s), protocol "
      << s.value("protocol_version", 0) << "\n";
  out << "config:    " << s.value("config", "") << "\n";
  out << "state dir: " << s.value("state_dir", "") << "\n";
  out << "socket:    " << s.value("socket", "") << "\n";
  if (s.contains("tcp_port") && !s["tcp_port"].is_null()) {
    out << "tcp:       127.0.0.1:" << s["tcp_port"].get<int>() << "\n";
  }
  const json& run = s["run"];
  if (run.is_null()) {
    out << "run:       none\n";
  } else {
    out << "run:       #" << run.value("id", 0) << " " << run.value("kind", "") << ": "
        << run.value("state", "");
    if (run.contains("paused_from") && run["paused_from"].is_string()) {
      out << " (paused while " << run["paused_from"].get<std::string>() << ")";
    }
    out << "\n";
  }
  const json& c = s["control"];
  out << "clients:   " << c.value("clients", 0) << " connected, " << c.value("dropped_slow", 0)
      << " dropped as slow, " << c.value("refused", 0) << " refused\n";
  const json& st = s["storage"];
  out << "storage:   " << st.value("committed_samples", 0) << " samples in "
      << st.value("committed_batches", 0) << " batches, " << st.value("queued", 0) << " queued, "
      << st.value("overflow", 0) << " overflowed, " << st.value("write_errors", 0)
      << " write errors\n";
  if (s.contains("interrupted_runs") && !s["interrupted_runs"].empty()) {
    out << "interrupted at start: ";
    for (std::size_t i = 0; i < s["interrupted_runs"].size(); ++i) {
      out << (i == 0 ? "" : ", ") << "#" << s["interrupted_runs"][i].get<std::int64_t>();
    }
    out << "\n";
  }
}

void print_runs(std::ostream& out, const json& runs) {
  if (runs.empty()) {
    out << "no runs\n";
    return;
  }
  out << std::left << std::setw(6) << "ID" << std::setw(20) << "KIND" << std::setw(13) << "STATE"
      << std::setw(21) << "CREATED (UTC)" << std::setw(21) << "ENDED (UTC)"
      << "NOTE\n";
  for (const auto& r : runs) {
    out << std::left << std::setw(6) << r.value("id", 0) << std::setw(20) << r.value("kind", "")
        << std::setw(13) << r.value("state", "") << std::setw(21) << utc(r["created_at_us"])
        << std::setw(21) << utc(r["ended_at_us"]) << r.value("note", "") << "\n";
  }
}

}  // namespace

void add_daemon_commands(CLI::App& app, CommandContext& ctx) {
  struct StatusOptions {
    DaemonConnection conn;
    bool watch = false;
    bool json_out = false;
    double interval_s = 1.0;
    int updates = 0;
  };
  auto so = std::make_shared<StatusOptions>();
  auto* status = app.add_subcommand("status", "show the state of the running cellbenchd");
  so->conn.add_options(*status);
  status->add_flag("--watch", so->watch, "keep showing the status as it changes (Ctrl-C ends)");
  status->add_option("--interval", so->interval_s, "with --watch: refresh period in seconds")
      ->check(CLI::Range(0.05, 3600.0));
  status->add_option("--updates", so->updates, "with --watch: stop after N updates (0 = never)")
      ->check(CLI::NonNegativeNumber);
  status->add_flag("--json", so->json_out, "print the status object as JSON");
  status->callback([&ctx, so] {
    ctx.action = [&ctx, so] {
      return run_guarded(ctx, [&] {
        auto client = so->conn.connect();
        const auto show = [&](const json& s) {
          if (so->json_out) {
            ctx.out << s.dump() << "\n";
          } else {
            print_status(ctx.out, s);
          }
          ctx.out.flush();
        };
        show(rpc_call(client, "status"));
        if (!so->watch) return static_cast<int>(kExitOk);
        rpc_call(client, "subscribe", json{{"topics", {"state"}}});
        const auto period = std::chrono::milliseconds(static_cast<long>(so->interval_s * 1000.0));
        for (int n = 1; so->updates == 0 || n < so->updates; ++n) {
          // A state change shows at once; otherwise refresh every interval.
          if (const auto note = client.next_notification(period)) {
            const json j = json::parse(*note);
            if (j.value("method", "") == "state" && !so->json_out) {
              const json& p = j["params"];
              ctx.out << "-- run #" << p.value("run_id", 0) << ": " << p.value("from", "") << " -> "
                      << p.value("to", "") << "\n";
            }
          } else if (client.eof()) {
            throw ControlClientError("cellbenchd closed the connection");
          }
          if (!so->json_out) ctx.out << "\n";
          show(rpc_call(client, "status"));
        }
        return static_cast<int>(kExitOk);
      });
    };
  });

  struct RunsOptions {
    DaemonConnection conn;
    int limit = 50;
    bool json_out = false;
  };
  auto ro = std::make_shared<RunsOptions>();
  auto* runs = app.add_subcommand("runs", "list the runs stored by cellbenchd, newest first");
  ro->conn.add_options(*runs);
  runs->add_option("--limit", ro->limit, "at most this many runs")->check(CLI::Range(1, 1000));
  runs->add_flag("--json", ro->json_out, "print the runs as a JSON array");
  runs->callback([&ctx, ro] {
    ctx.action = [&ctx, ro] {
      return run_guarded(ctx, [&] {
        auto client = ro->conn.connect();
        const json r = rpc_call(client, "runs.list", json{{"limit", ro->limit}});
        if (ro->json_out) {
          ctx.out << r["runs"].dump() << "\n";
        } else {
          print_runs(ctx.out, r["runs"]);
        }
        return static_cast<int>(kExitOk);
      });
    };
  });
}

}  // namespace cellbench::cli
