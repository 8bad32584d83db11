#include "cellbench/cli/rsi_commands.hpp"

#include <signal.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/kuka/rsi_link.hpp"

namespace cellbench::cli {
namespace {

struct ListenOptions {
  std::string bind = "0.0.0.0:49152";
  std::string sentype = "ImFree";
  std::string correction_tag = "RKorr";
  bool axis = false;
  std::uint64_t cycles = 0;
  bool json = false;
  bool realtime = false;
};

void print_text(std::ostream& out, const kuka::RsiLinkStats& s) {
  out << std::fixed << std::setprecision(1);
  out << "cycles " << s.cycles << "  late " << s.late << "  malformed " << s.malformed << "\n";
  out << "period mean " << s.period_mean_us << " us  jitter " << s.period_jitter_us << " us\n";
  out << "reply latency [us]  p50 " << s.latency.p50_us << "  p99 " << s.latency.p99_us
      << "  p99.9 " << s.latency.p999_us << "  max " << s.latency.max_us << "\n";
}

int listen(const ListenOptions& o, CommandContext& ctx) {
  const auto colon = o.bind.rfind(':');
  int port = -1;
  if (colon != std::string::npos) {
    try {
      port = std::stoi(o.bind.substr(colon + 1));
    } catch (const std::exception&) {
      port = -1;
    }
  }
  if (colon == std::string::npos || port < 0 || port > 65535) {
    ctx.err << "cellbench rsi listen: --bind expects HOST:PORT, got '" << o.bind << "'\n";
    return kExitUsage;
  }
  kuka::RsiLinkConfig cfg;
  cfg.bind_host = o.bind.substr(0, colon);
  cfg.bind_port = static_cast<std::uint16_t>(port);
  cfg.writer.sentype = o.sentype;
  cfg.writer.correction_tag = o.correction_tag;
  cfg.writer.cartesian = !o.axis;
  cfg.realtime = o.realtime;

  // Ctrl-C is taken synchronously with sigtimedwait: no handler, no global flag. The mask is set
  // before the reply thread starts, so it inherits it and the signal comes to this thread.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  sigset_t old;
  pthread_sigmask(SIG_BLOCK, &sigs, &old);
  int code = kExitOk;
  try {
    kuka::RsiLink link(cfg);
    link.start();
    if (!o.json) {
      ctx.err << "cellbench rsi listen: answering on " << cfg.bind_host << ":" << link.local_port()
              << " as <Sen Type=\"" << cfg.writer.sentype << "\"> with zero corrections\n";
    }
    kuka::RsiState st;
    for (;;) {
      while (link.try_pop(st)) {
      }
      if (o.cycles > 0 && link.stats().cycles >= o.cycles) break;
      const timespec ts{0, 5 * 1000 * 1000};
      const int sig = sigtimedwait(&sigs, nullptr, &ts);
      if (sig == SIGINT || sig == SIGTERM) break;
    }
    link.stop();
    const kuka::RsiLinkStats s = link.stats();
    if (o.json) {
      const nlohmann::json j{{"cycles", s.cycles},
                             {"late", s.late},
                             {"malformed", s.malformed},
                             {"period_jitter_us", s.period_jitter_us},
                             {"latency_us",
                              {{"p50", s.latency.p50_us},
                               {"p99", s.latency.p99_us},
                               {"p999", s.latency.p999_us},
                               {"max", s.latency.max_us}}}};
      ctx.out << j.dump() << "\n";
    } else {
      print_text(ctx.out, s);
    }
  } catch (const std::exception& e) {
    ctx.err << "cellbench rsi listen: " << e.what() << "\n";
    code = kExitUsage;
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return code;
}

}  // namespace

void add_rsi_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* rsi = app.add_subcommand("rsi", "KUKA RSI link tools");
  rsi->require_subcommand(1);
  auto opts = std::make_shared<ListenOptions>();
  CLI::App* l = rsi->add_subcommand(
      "listen", "answer a KRC's RSI datagrams with zero corrections and print link statistics");
  l->add_option("--bind", opts->bind, "local HOST:PORT the KRC's IP_NUMBER/PORT point at")
      ->required();
  l->add_option("--sentype", opts->sentype, "SENTYPE of the KRC's RSI_EthernetConfig.xml")
      ->capture_default_str();
  l->add_option("--correction-tag", opts->correction_tag, "RECEIVE correction element")
      ->capture_default_str();
  l->add_flag("--axis", opts->axis, "corrections are A1..A6 (AK/AKorr) instead of X..C");
  l->add_option("--cycles", opts->cycles, "stop after N answered cycles (default: Ctrl-C)");
  l->add_flag("--json", opts->json, "print one JSON object");
  l->add_flag("--realtime", opts->realtime, "try SCHED_FIFO for the reply thread");
  l->callback([opts, &ctx] { ctx.action = [opts, &ctx] { return listen(*opts, ctx); }; });
}

}  // namespace cellbench::cli
