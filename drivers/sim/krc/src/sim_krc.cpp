#include "cellbench/sim_krc/sim_krc.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "cellbench/sim_krc/eki_server.hpp"

namespace cellbench::sim_krc {

struct SimKrc::Impl {
  Impl(const SimKrcConfig& c, const SimClock& clk, const GroundTruth& g)
      : config(c), clock(clk), exec(g, c.start_deg) {
    exec.set_tool(1, c.tool1);
    capacity = static_cast<std::size_t>(60.0 / c.step_s) + 1;
    history.resize(capacity);
    latest = exec.snapshot();
  }

  const SimKrcConfig& config;
  const SimClock& clock;
  mutable std::mutex mu;  // exec, history, latest
  MotionExecutor exec;
  MotionSnapshot latest;
  std::vector<TruthSample> history;  // ring
  std::size_t capacity = 0, head = 0, count = 0;
  double t_sim = 0.0;

  std::unique_ptr<RsiSender> rsi;
  std::unique_ptr<EkiServer> eki;
  std::thread thread;
  std::mutex stop_mu;
  std::condition_variable stop_cv;
  bool stopping = false;

  void record(const TruthSample& s) {
    history[(head + count) % capacity] = s;
    if (count < capacity) {
      ++count;
    } else {
      head = (head + 1) % capacity;
    }
  }

  void dispatch(const std::vector<MotionEvent>& events, const MotionSnapshot& s) {
    if (!eki) return;
    for (const MotionEvent& e : events) {
      kuka::EkiStateMessage m;
      m.id = e.id;
      m.event = e.kind == MotionEvent::kStarted   ? kuka::EkiEvent::kStarted
                : e.kind == MotionEvent::kReached ? kuka::EkiEvent::kReached
                                                  : kuka::EkiEvent::kError;
      m.text = e.text;
      m.pose = s.r_ist;
      m.axes = s.q_act_deg;
      eki->send_state(m);
    }
  }

  void run() {
    std::vector<MotionEvent> events;
    const double step = config.step_s;
    for (;;) {
      {
        std::unique_lock lk(stop_mu);
        // Wake every real millisecond (or sooner when a step is due at high time scales).
        stop_cv.wait_for(lk, std::chrono::milliseconds(1), [&] { return stopping; });
        if (stopping) return;
      }
      const double target = clock.now_s();
      const std::array<double, 6> corr = rsi ? rsi->axis_correction() : std::array<double, 6>{};
      MotionSnapshot snap;
      // Catch up with the clock, at most 2 s of simulated time per wake-up, in chunks of at most
      // kChunk steps so the RSI sender (which reads `latest` under `mu`) never waits long.
      constexpr int kChunk = 16;
      int budget = static_cast<int>(2.0 / step);
      for (bool behind = true; behind;) {
        std::lock_guard lk(mu);
        exec.set_axis_correction(corr);
        for (int n = 0; n < kChunk && budget > 0 && t_sim + step <= target; ++n, --budget) {
          exec.step(step, events);
          t_sim += step;
          record(exec.truth());
        }
        behind = budget > 0 && t_sim + step <= target;
        latest = exec.snapshot();
        snap = latest;
      }
      dispatch(events, snap);
      events.clear();
    }
  }
};

SimKrc::SimKrc(SimKrcConfig config)
    : config_(std::move(config)),
      clock_(config_.time_scale),
      truth_(GroundTruth::generate(config_.imperfections, Kr16Parameters::nominal())),
      impl_(std::make_unique<Impl>(config_, clock_, truth_)) {
  if (!(config_.step_s > 0.0 && config_.step_s <= 0.01)) {
    throw std::invalid_argument("simulation step must be in (0, 0.01] s");
  }
}

SimKrc::~SimKrc() { stop(); }

void SimKrc::start() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  if (config_.eki_enabled) {
    m.eki = std::make_unique<EkiServer>(
        config_.eki_bind, config_.eki_port,
        [&m](const SimMove& mv) -> std::optional<std::string> {
          std::vector<MotionEvent> ev;
          std::lock_guard lk(m.mu);
          return m.exec.enqueue(mv, ev);
        },
        [&m](std::uint32_t id) {
          std::vector<MotionEvent> ev;
          MotionSnapshot s;
          {
            std::lock_guard lk(m.mu);
            m.exec.stop(ev);
            s = m.exec.snapshot();
          }
          ev.push_back({id, MotionEvent::kReached, "stopped"});
          m.dispatch(ev, s);
        });
    m.eki->start();
  }
  if (config_.rsi_enabled) restart_rsi();
  m.stopping = false;
  m.thread = std::thread([&m] { m.run(); });
}

void SimKrc::stop() {
  Impl& m = *impl_;
  {
    std::lock_guard lk(m.stop_mu);
    m.stopping = true;
  }
  m.stop_cv.notify_all();
  if (m.thread.joinable()) m.thread.join();
  if (m.rsi) m.rsi->stop();
  if (m.eki) m.eki->stop();
}

std::uint16_t SimKrc::eki_port() const { return impl_->eki ? impl_->eki->port() : 0; }

RsiSender* SimKrc::rsi() { return impl_->rsi.get(); }

void SimKrc::restart_rsi() {
  Impl& m = *impl_;
  if (m.rsi) m.rsi->stop();
  m.rsi = std::make_unique<RsiSender>(config_.rsi, clock_, [&m](double) {
    RsiRobotSample s;
    std::lock_guard lk(m.mu);
    s.ai_pos_deg = m.latest.q_act_deg;
    s.as_pos_deg = m.latest.q_cmd_deg;
    s.r_ist = m.latest.r_ist;
    s.r_sol = m.latest.r_sol;
    return s;
  });
  m.rsi->start();
}

void SimKrc::drop_eki_client() {
  if (impl_->eki) impl_->eki->drop_client();
}

MotionSnapshot SimKrc::snapshot() const {
  std::lock_guard lk(impl_->mu);
  return impl_->latest;
}

std::optional<TruthSample> SimKrc::truth_at(double t) const {
  const Impl& m = *impl_;
  std::lock_guard lk(m.mu);
  if (m.count == 0) return std::nullopt;
  const auto at = [&](std::size_t i) -> const TruthSample& {
    return m.history[(m.head + i) % m.capacity];
  };
  if (t < at(0).t_sim_s || t > at(m.count - 1).t_sim_s) return std::nullopt;
  // Binary search for the last sample at or before t.
  std::size_t lo = 0, hi = m.count - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi + 1) / 2;
    if (at(mid).t_sim_s <= t) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  TruthSample out = at(lo);
  if (lo + 1 < m.count) {
    const TruthSample& b = at(lo + 1);
    const double f = (t - out.t_sim_s) / (b.t_sim_s - out.t_sim_s);
    const auto lerp = [f](kuka::KukaPose& p, const kuka::KukaPose& q) {
      p.x_mm += f * (q.x_mm - p.x_mm);
      p.y_mm += f * (q.y_mm - p.y_mm);
      p.z_mm += f * (q.z_mm - p.z_mm);  // orientation: the earlier step's (1 ms apart)
    };
    lerp(out.T_robot_flange, b.T_robot_flange);
    lerp(out.T_robot_tcp, b.T_robot_tcp);
  }
  out.t_sim_s = t;
  return out;
}

}  // namespace cellbench::sim_krc
