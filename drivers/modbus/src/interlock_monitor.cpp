#include "cellbench/modbus/interlock_monitor.hpp"

#include <algorithm>
#include <stdexcept>

#include "cellbench/modbus/modbus_error.hpp"

namespace cellbench::modbus {
namespace {

std::vector<std::string> names_of(const InterlockMonitorConfig& c) {
  std::vector<std::string> names;
  names.reserve(c.inputs.size());
  for (const auto& i : c.inputs) names.push_back(i.name);
  return names;
}

}  // namespace

InterlockMonitor::InterlockMonitor(std::unique_ptr<ModbusTransport> transport,
                                   InterlockMonitorConfig config)
    : transport_(std::move(transport)), config_(std::move(config)), state_(names_of(config_)) {
  if (!transport_) throw std::invalid_argument("InterlockMonitor: no transport");
  if (config_.inputs.empty()) throw std::invalid_argument("InterlockMonitor: no inputs");
  if (config_.poll_period.count() <= 0) {
    throw std::invalid_argument("InterlockMonitor: poll period must be > 0");
  }
  if (config_.reconnect_min.count() <= 0 || config_.reconnect_max < config_.reconnect_min) {
    throw std::invalid_argument("InterlockMonitor: need 0 < reconnect_min <= reconnect_max");
  }
  backoff_ = config_.reconnect_min;
  counters_.link = transport_->describe();
}

InterlockMonitor::~InterlockMonitor() { stop(); }

void InterlockMonitor::on_open(Callback cb) { open_callbacks_.push_back(std::move(cb)); }
void InterlockMonitor::on_close(Callback cb) { close_callbacks_.push_back(std::move(cb)); }

void InterlockMonitor::start() {
  std::lock_guard lock(mutex_);
  if (thread_.joinable() || stop_) return;
  thread_ = std::thread([this] { run(); });
}

void InterlockMonitor::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  transport_->close();
}

bool InterlockMonitor::all_closed() const {
  std::lock_guard lock(mutex_);
  return state_.all_closed();
}

void InterlockMonitor::set_outputs(bool test_running, bool alarm) {
  std::lock_guard lock(mutex_);
  if (test_running == want_running_ && alarm == want_alarm_) return;
  want_running_ = test_running;
  want_alarm_ = alarm;
  outputs_dirty_ = true;
}

std::uint64_t InterlockMonitor::polls() const {
  std::lock_guard lock(mutex_);
  return state_.polls();
}

InterlockStatus InterlockMonitor::status() const {
  std::lock_guard lock(mutex_);
  InterlockStatus s = counters_;
  s.connected = state_.link_up();
  s.all_closed = state_.all_closed();
  s.open_reason = state_.open_reason();
  for (std::size_t i = 0; i < state_.names().size(); ++i) {
    s.inputs.emplace_back(state_.names()[i], state_.inputs()[i]);
  }
  s.test_running = want_running_;
  s.alarm = want_alarm_;
  s.outputs_written = !outputs_dirty_ && state_.link_up();
  s.polls = state_.polls();
  return s;
}

void InterlockMonitor::fail(const std::string& why, std::optional<InterlockEvent>& event) {
  // Caller holds the mutex.
  counters_.last_error = why;
  event = state_.link_down(why);
  outputs_dirty_ = true;  // rewrite them on the next connection
  next_connect_ = std::chrono::steady_clock::now() + backoff_;
  backoff_ = std::min(backoff_ * 2, config_.reconnect_max);
}

void InterlockMonitor::poll_once(std::optional<InterlockEvent>& event) {
  // The transport is used only by this thread; the mutex guards the state around it.
  if (!transport_->connected()) {
    try {
      transport_->connect();
      std::lock_guard lock(mutex_);
      ++counters_.connects;
      outputs_dirty_ = true;
    } catch (const ModbusError& e) {
      transport_->close();
      std::lock_guard lock(mutex_);
      ++counters_.connect_failures;
      fail(e.what(), event);
      return;
    }
  }
  try {
    std::vector<bool> closed;
    closed.reserve(config_.inputs.size());
    for (const auto& in : config_.inputs) {
      closed.push_back(transport_->read_bit(in.table, in.address) == in.closed_value);
    }
    bool running = false;
    bool alarm = false;
    bool write = false;
    {
      std::lock_guard lock(mutex_);
      running = want_running_;
      alarm = want_alarm_;
      write = outputs_dirty_;
    }
    if (write) {
      if (config_.outputs.test_running)
        transport_->write_coil(*config_.outputs.test_running, running);
      if (config_.outputs.alarm) transport_->write_coil(*config_.outputs.alarm, alarm);
    }
    std::lock_guard lock(mutex_);
    // Written what was requested at the read above; a newer request keeps the flag set.
    if (write && running == want_running_ && alarm == want_alarm_) outputs_dirty_ = false;
    backoff_ = config_.reconnect_min;
    event = state_.update(closed);
  } catch (const ModbusError& e) {
    transport_->close();
    std::lock_guard lock(mutex_);
    ++counters_.poll_errors;
    fail(e.what(), event);
  }
}

void InterlockMonitor::run() {
  auto next_poll = std::chrono::steady_clock::now();
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      // While disconnected, the next attempt waits for the back-off; otherwise the poll period.
      const auto until = transport_->connected() ? next_poll : std::max(next_poll, next_connect_);
      cv_.wait_until(lock, until, [this] { return stop_; });
      if (stop_) return;
    }
    // On time: one period after the last; late (a slow PLC): right after this poll.
    next_poll = std::max(next_poll + config_.poll_period, std::chrono::steady_clock::now());
    std::optional<InterlockEvent> event;
    poll_once(event);
    if (event) {
      const auto& cbs =
          event->kind == InterlockEvent::Kind::kOpened ? open_callbacks_ : close_callbacks_;
      for (const auto& cb : cbs) cb(*event);
    }
  }
}

}  // namespace cellbench::modbus
