// Daemon hot paths: request dispatch, line framing, and the storage writer's sample throughput.
// Run from a release build:
//   cmake --preset release && cmake --build --preset release --target bench_daemon
//   build/release/bench/daemon/bench_daemon
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cellbench/daemon/json_rpc_dispatcher.hpp"
#include "cellbench/daemon/line_framer.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/storage.hpp"

namespace {

using namespace cellbench::daemon;

class BenchSession final : public RpcSession {
 public:
  [[nodiscard]] std::uint64_t id() const override { return 1; }
  [[nodiscard]] std::string peer() const override { return "bench"; }
  [[nodiscard]] bool authenticated() const override { return true; }
  void set_authenticated() override {}
  [[nodiscard]] const std::set<std::string>& topics() const override { return topics_; }
  void subscribe(const std::string& t) override { topics_.insert(t); }
  void unsubscribe(const std::string& t) override { topics_.erase(t); }

 private:
  std::set<std::string> topics_;
};

// One request line in, one response line out (parse, validate, dispatch, serialise).
void BM_DispatchRequest(benchmark::State& state) {
  MethodRegistry registry;
  registry.add(
      "echo", [](const nlohmann::json& p, RpcSession&) { return p; }, "echo");
  JsonRpcDispatcher dispatcher(registry);
  BenchSession session;
  const std::string line =
      R"({"jsonrpc":"2.0","id":17,"method":"echo","params":{"id":3,"reason":"door opened"}})";
  for (auto _ : state) {
    auto r = dispatcher.handle_line(line, session);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DispatchRequest);

void BM_LineFramer(benchmark::State& state) {
  std::string data;
  while (data.size() < (1 << 20))
    data += R"({"jsonrpc":"2.0","id":1,"method":"status"})"
            "\n";
  LineFramer framer(1 << 20);
  std::size_t lines = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < data.size(); i += 65536) {
      framer.feed(
          std::string_view(data).substr(i, 65536), [&](std::string_view) { ++lines; }, [] {});
    }
  }
  benchmark::DoNotOptimize(lines);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_LineFramer);

// Samples per second through the bounded queue into SQLite (WAL, synchronous=FULL), including
// the final flush: the sustainable ingest rate of the writer thread.
void BM_StorageSampleThroughput(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cellbench_bench_storage_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  StorageOptions o;
  o.db_path = dir / "bench.db";
  o.queue_capacity = 1 << 20;
  {
    Storage storage(o);
    const auto n = static_cast<std::uint32_t>(state.range(0));
    std::uint32_t ipoc = 0;
    for (auto _ : state) {
      for (std::uint32_t i = 0; i < n; ++i) {
        RobotSample s;
        s.run_id = 1;
        s.ipoc = ipoc++;
        s.t_host_us = s.ipoc * 4000;
        storage.enqueue(s);
      }
      storage.flush();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
    state.counters["overflow"] = static_cast<double>(storage.stats().overflow);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_StorageSampleThroughput)
    ->Arg(1000)
    ->Arg(10000)
    ->UseRealTime()  // the work is on the writer thread
    ->Unit(benchmark::kMillisecond);

}  // namespace
