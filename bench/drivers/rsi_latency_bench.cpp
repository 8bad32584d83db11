// RSI reply latency as the controller sees it (simulated KRC sender: datagram sent -> kernel
// arrival time of the matching reply), for cellbench's RsiLink and for a minimal C-style UDP
// responder (recvfrom, find <IPOC>, sendto) measured in the same run on the same machine.
// Responder 0 = RsiLink (SCHED_OTHER, like the C responder), 1 = C responder, 2 = RsiLink with
// SCHED_FIFO 70 (what the daemon asks for; falls back with a log line if not permitted).
//
// Arguments: real cycle [us], cycles, load (0/1: two busy memcpy threads), responder; the
// responders alternate within each case. The 4 ms runs use a time scale
// of 1, the 1 ms runs 4 ms IPOC cycles at time scale 4. CELLBENCH_RSI_BENCH_CYCLES overrides the
// cycle count (the full 100000 at 4 ms takes 400 s per case).
#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "c_rsi_responder.hpp"
#include "cellbench/kuka/rsi_link.hpp"
#include "cellbench/sim_krc/rsi_sender.hpp"

namespace {

using namespace cellbench;

using CResponder = cellbench::bench::CRsiResponder;  // the minimal C-style reference

class Load {
 public:
  explicit Load(bool on) {
    if (!on) return;
    for (int i = 0; i < 2; ++i) {
      threads_.emplace_back([this] {
        std::vector<char> a(8 << 20), b(8 << 20);
        while (!stop_.load(std::memory_order_relaxed)) {
          std::memcpy(b.data(), a.data(), a.size());
          benchmark::DoNotOptimize(b.data());
        }
      });
    }
  }
  ~Load() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

void BM_RsiReplyLatency(benchmark::State& state) {
  const auto cycle_real_us = state.range(0);
  auto cycles = static_cast<std::uint64_t>(state.range(1));
  if (const char* e = std::getenv("CELLBENCH_RSI_BENCH_CYCLES"))
    cycles = std::strtoull(e, nullptr, 10);
  const bool load = state.range(2) == 1;
  const bool c_responder = state.range(3) == 1;
  const bool realtime = state.range(3) == 2;

  for (auto _ : state) {
    std::unique_ptr<kuka::RsiLink> link;
    std::unique_ptr<CResponder> responder;
    std::uint16_t port = 0;
    if (c_responder) {
      responder = std::make_unique<CResponder>();
      port = responder->port();
    } else {
      kuka::RsiLinkConfig lc;
      lc.bind_host = "127.0.0.1";
      lc.bind_port = 0;
      lc.realtime = realtime;  // logs once if not permitted
      link = std::make_unique<kuka::RsiLink>(lc);
      link->start();
      port = link->local_port();
    }
    Load busy(load);
    sim_krc::RsiSenderConfig sc;
    sc.ethernet = sim_krc::RsiEthernetConfig::cellbench_default();
    sc.ethernet.port = port;
    sc.cycle_ms = 4;
    sc.timeout_cycles = 1 << 30;
    sc.realtime = true;  // the simulated controller's clock: SCHED_FIFO 80 when permitted
    const sim_krc::SimClock clock(4000.0 / static_cast<double>(cycle_real_us));
    sim_krc::RsiSender sender(sc, clock, [](double) { return sim_krc::RsiRobotSample{}; });
    sender.start();
    kuka::RsiState st;
    while (sender.counters().sent < cycles) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      while (link && link->try_pop(st)) {  // the daemon's side of the ring
      }
    }
    sender.stop();
    const auto c = sender.counters();
    const auto l = sender.reply_latency();
    state.counters["cycles"] = static_cast<double>(c.sent);
    state.counters["late"] = static_cast<double>(c.late);
    state.counters["sender_overruns"] = static_cast<double>(c.overruns);
    state.counters["p50_us"] = l.p50_us;
    state.counters["p99_us"] = l.p99_us;
    state.counters["p999_us"] = l.p999_us;
    state.counters["max_us"] = l.max_us;
    if (link) {
      const auto s = link->stats();
      state.counters["host_p999_us"] = s.latency.p999_us;  // receive -> sent, inside RsiLink
      state.counters["ring_overflow"] = static_cast<double>(s.ring_overflow);
    }
  }
  state.SetLabel(std::string(c_responder ? "C responder"
                             : realtime  ? "RsiLink FIFO"
                                         : "RsiLink") +
                 (load ? " +load" : "") + (cycle_real_us == 1000 ? " 1ms" : " 4ms"));
}

BENCHMARK(BM_RsiReplyLatency)
    ->ArgsProduct({{1000}, {100000}, {0, 1}, {0, 1, 2}})
    ->ArgsProduct({{4000}, {100000}, {0, 1}, {0, 1, 2}})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// The fair comparison: blocks of 5000 cycles, RsiLink / C responder / RsiLink FIFO in turn, so
// all three see the same background load; histograms are merged per responder.
void BM_RsiInterleaved(benchmark::State& state) {
  const auto cycle_real_us = state.range(0);
  auto per_responder = static_cast<std::uint64_t>(state.range(1));
  if (const char* e = std::getenv("CELLBENCH_RSI_BENCH_CYCLES")) {
    per_responder = std::strtoull(e, nullptr, 10);
  }
  const bool load = state.range(2) == 1;
  constexpr std::uint64_t kBlock = 5000;
  const char* names[3] = {"link", "c", "fifo"};
  for (auto _ : state) {
    kuka::LatencyHistogram hist[3];
    std::uint64_t sent[3] = {}, late[3] = {}, overruns[3] = {};
    Load busy(load);
    for (std::uint64_t done = 0; done < per_responder; done += kBlock) {
      for (int r = 0; r < 3; ++r) {
        std::unique_ptr<kuka::RsiLink> link;
        std::unique_ptr<CResponder> responder;
        std::uint16_t port = 0;
        if (r == 1) {
          responder = std::make_unique<CResponder>();
          port = responder->port();
        } else {
          kuka::RsiLinkConfig lc;
          lc.bind_host = "127.0.0.1";
          lc.bind_port = 0;
          lc.realtime = r == 2;
          link = std::make_unique<kuka::RsiLink>(lc);
          link->start();
          port = link->local_port();
        }
        sim_krc::RsiSenderConfig sc;
        sc.ethernet = sim_krc::RsiEthernetConfig::cellbench_default();
        sc.ethernet.port = port;
        sc.timeout_cycles = 1 << 30;
        sc.realtime = true;
        const sim_krc::SimClock clock(4000.0 / static_cast<double>(cycle_real_us));
        sim_krc::RsiSender sender(sc, clock, [](double) { return sim_krc::RsiRobotSample{}; });
        sender.start();
        kuka::RsiState st;
        while (sender.counters().sent < std::min(kBlock, per_responder - done)) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          while (link && link->try_pop(st)) {
          }
        }
        sender.stop();
        const auto c = sender.counters();
        hist[r].merge(sender.reply_histogram());
        sent[r] += c.sent;
        late[r] += c.late;
        overruns[r] += c.overruns;
      }
    }
    for (int r = 0; r < 3; ++r) {
      const auto p = hist[r].percentiles();
      const std::string n = names[r];
      state.counters[n + "_cycles"] = static_cast<double>(sent[r]);
      state.counters[n + "_late"] = static_cast<double>(late[r]);
      state.counters[n + "_overruns"] = static_cast<double>(overruns[r]);
      state.counters[n + "_p50"] = p.p50_us;
      state.counters[n + "_p99"] = p.p99_us;
      state.counters[n + "_p999"] = p.p999_us;
      state.counters[n + "_max"] = p.max_us;
    }
  }
  state.SetLabel(std::string("interleaved") + (load ? " +load" : "") +
                 (cycle_real_us == 1000 ? " 1ms" : " 4ms"));
}

BENCHMARK(BM_RsiInterleaved)
    ->ArgsProduct({{1000}, {100000}, {0, 1}})
    ->ArgsProduct({{4000}, {100000}, {0, 1}})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
