// End to end over loopback TCP: simulated tracker -> TcpTransport -> NdiSession -> NdiLink ->
// queue. The simulated frame rate is set far above the poll rate so every poll is a new sample;
// the figure is the request/response round-trip rate of the whole stack.
#include <benchmark/benchmark.h>

#include <memory>

#include "cellbench/sim_tracker/scripted_trajectory.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"
#include "cellbench/tracker/ndi_link.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace {

namespace sim = cellbench::sim_tracker;
namespace trk = cellbench::tracker;

void BM_EndToEndTcp(benchmark::State& state) {
  const bool bx = state.range(0) != 0;
  sim::SimTrackerConfig cfg;
  cfg.frame_rate_hz = 1e6;
  cfg.T_tracker_robot.p_mm = {0.0, 0.0, -2000.0};
  cfg.tools.clear();
  for (std::uint8_t h = 0x0A; h < 0x0E; ++h) {
    sim::SimTool t;
    t.handle = h;
    t.T_tcp_target.p_mm = {0.0, 0.0, 10.0 * h};
    cfg.tools.push_back(t);
  }
  sim::Pose hold;
  hold.p_mm = {500.0, 0.0, 800.0};
  sim::TrackerSimServer server(cfg, sim::ScriptedTrajectory::hold(hold),
                               sim::TrackerSimServer::Link::kTcp);
  server.start();
  trk::NdiLinkConfig lc;
  lc.session.use_bx = bx;
  lc.frame_period_s = 1e-6;
  const auto port = server.tcp_port();
  trk::NdiLink link([port] { return std::make_unique<trk::TcpTransport>("127.0.0.1", port); }, lc);
  link.start();
  if (!link.samples().pop(std::chrono::seconds(10))) {
    state.SkipWithError("no sample from the simulator");
    return;
  }
  for (auto _ : state) {
    auto s = link.samples().pop(std::chrono::seconds(5));
    if (!s) {
      state.SkipWithError("sample timeout");
      break;
    }
    benchmark::DoNotOptimize(s->tools.data());
  }
  const auto st = link.stats();
  link.stop();
  server.stop();
  state.SetItemsProcessed(state.iterations());
  state.counters["crc_errors"] = static_cast<double>(st.crc_errors);
  state.counters["timeouts"] = static_cast<double>(st.timeouts);
}
BENCHMARK(BM_EndToEndTcp)->Arg(0)->Arg(1)->ArgName("bx")->UseRealTime()->MinTime(2.0);

}  // namespace
