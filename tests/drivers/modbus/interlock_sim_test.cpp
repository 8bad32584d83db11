// InterlockMonitor over ModbusClient against the simulated PLC on loopback: every input opening is
// seen within one poll period, outputs follow, a dead or hung PLC counts as open and reconnects.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "cellbench/modbus/interlock_monitor.hpp"
#include "cellbench/modbus/modbus_client.hpp"
#include "cellbench/modbus/modbus_error.hpp"
#include "cellbench/sim_plc/sim_plc.hpp"

namespace {

using namespace std::chrono_literals;
using cellbench::modbus::BitTable;
using cellbench::modbus::InterlockEvent;
using cellbench::modbus::InterlockMonitor;
using cellbench::modbus::InterlockMonitorConfig;
using cellbench::modbus::ModbusClient;
using cellbench::modbus::ModbusLinkConfig;
using cellbench::sim_plc::SimPlc;

constexpr auto kWait = 30s;  // generous: the machine is loaded; the normal case takes ms

/// Collects the monitor's events (poller thread) for the test thread to wait on.
class Events {
 public:
  void push(const InterlockEvent& e) {
    std::lock_guard lock(mutex_);
    events_.push_back(e);
    cv_.notify_all();
  }
  /// Waits for an event of `kind` after the first `from` events; returns it.
  std::optional<InterlockEvent> wait(InterlockEvent::Kind kind, std::size_t& from) {
    std::unique_lock lock(mutex_);
    std::optional<InterlockEvent> found;
    cv_.wait_for(lock, kWait, [&] {
      for (; from < events_.size(); ++from) {
        if (events_[from].kind == kind) {
          found = events_[from++];
          return true;
        }
      }
      return false;
    });
    return found;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<InterlockEvent> events_;
};

class InterlockSim : public ::testing::Test {
 protected:
  void SetUp() override {
    plc_ = std::make_unique<SimPlc>(cellbench::sim_plc::SimPlcConfig{});
    plc_->start();
  }

  InterlockMonitorConfig config() const {
    InterlockMonitorConfig c;
    c.inputs = {{"door_closed", BitTable::kDiscreteInput, 0, true},
                {"estop_healthy", BitTable::kDiscreteInput, 1, true},
                {"robot_ready", BitTable::kDiscreteInput, 2, true}};
    c.outputs.test_running = 0;
    c.outputs.alarm = 1;
    c.poll_period = 20ms;
    c.reconnect_min = 20ms;
    c.reconnect_max = 200ms;
    return c;
  }

  void start_monitor(InterlockMonitorConfig c) {
    ModbusLinkConfig link;
    link.host = "127.0.0.1";
    link.port = plc_->port();
    link.response_timeout_ms = 200;
    monitor_ =
        std::make_unique<InterlockMonitor>(std::make_unique<ModbusClient>(link), std::move(c));
    monitor_->on_open([this](const InterlockEvent& e) { events_.push(e); });
    monitor_->on_close([this](const InterlockEvent& e) { events_.push(e); });
    monitor_->start();
  }

  std::unique_ptr<SimPlc> plc_;
  Events events_;
  std::size_t seen_ = 0;
  std::unique_ptr<InterlockMonitor> monitor_;  // declared last: stopped first
};

TEST_F(InterlockSim, EachInputOpeningIsSeenWithinOnePollAndClosesAgain) {
  start_monitor(config());
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_)) << "the healthy cell closes";
  EXPECT_TRUE(monitor_->all_closed());
  const std::vector<std::string> names{"door_closed", "estop_healthy", "robot_ready"};
  for (int i = 0; i < 3; ++i) {
    const auto before = monitor_->polls();
    plc_->set_discrete_input(i, false);
    const auto opened = events_.wait(InterlockEvent::Kind::kOpened, seen_);
    ASSERT_TRUE(opened) << names[static_cast<std::size_t>(i)];
    // The poll in flight may have read before the flip; the next one must see it.
    EXPECT_LE(opened->poll, before + 2) << names[static_cast<std::size_t>(i)];
    EXPECT_EQ(opened->reason, names[static_cast<std::size_t>(i)] + " open");
    EXPECT_FALSE(opened->link_down);
    EXPECT_FALSE(monitor_->all_closed());
    const auto st = monitor_->status();
    EXPECT_EQ(st.inputs[static_cast<std::size_t>(i)].second, std::optional<bool>(false));
    plc_->set_discrete_input(i, true);
    const auto closed = events_.wait(InterlockEvent::Kind::kClosed, seen_);
    ASSERT_TRUE(closed);
    EXPECT_TRUE(monitor_->all_closed());
  }
}

TEST_F(InterlockSim, ActiveLowInputsAndCoilInputs) {
  auto c = config();
  c.inputs = {{"door_closed", BitTable::kDiscreteInput, 10, false},
              {"robot_ready", BitTable::kCoil, 20, true}};
  plc_->set_coil(20, true);
  start_monitor(c);
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  plc_->set_discrete_input(10, true);  // active low: 1 = open
  const auto opened = events_.wait(InterlockEvent::Kind::kOpened, seen_);
  ASSERT_TRUE(opened);
  EXPECT_EQ(opened->reason, "door_closed open");
  plc_->set_discrete_input(10, false);
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  plc_->set_coil(20, false);
  const auto ready = events_.wait(InterlockEvent::Kind::kOpened, seen_);
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->reason, "robot_ready open");
}

TEST_F(InterlockSim, OutputsFollowTheRequestedRunState) {
  start_monitor(config());
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  monitor_->set_outputs(true, false);
  EXPECT_TRUE(plc_->wait_coil(0, true, kWait));
  EXPECT_FALSE(plc_->coil(1));
  monitor_->set_outputs(false, true);
  EXPECT_TRUE(plc_->wait_coil(0, false, kWait));
  EXPECT_TRUE(plc_->wait_coil(1, true, kWait));
  monitor_->set_outputs(false, false);
  EXPECT_TRUE(plc_->wait_coil(1, false, kWait));
}

TEST_F(InterlockSim, HungPlcCountsAsOpenAndRecovers) {
  start_monitor(config());
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  plc_->set_frozen(true);
  const auto opened = events_.wait(InterlockEvent::Kind::kOpened, seen_);
  ASSERT_TRUE(opened);
  EXPECT_TRUE(opened->link_down);
  EXPECT_NE(opened->reason.find("PLC link down"), std::string::npos) << opened->reason;
  EXPECT_FALSE(monitor_->all_closed());
  EXPECT_EQ(opened->open_inputs.size(), 3U);
  plc_->set_frozen(false);
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  const auto st = monitor_->status();
  EXPECT_TRUE(st.connected);
  EXPECT_GE(st.connects, 2U) << "the failed link is closed and reconnected";
  EXPECT_GE(st.poll_errors, 1U);
}

TEST_F(InterlockSim, DeadPlcIsOpenThenReconnectsAndRewritesOutputs) {
  start_monitor(config());
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  monitor_->set_outputs(true, false);
  ASSERT_TRUE(plc_->wait_coil(0, true, kWait));
  plc_->stop();
  const auto opened = events_.wait(InterlockEvent::Kind::kOpened, seen_);
  ASSERT_TRUE(opened);
  EXPECT_TRUE(opened->link_down);
  // Wait for a failed reconnect attempt (back-off running) while the PLC is away.
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while (monitor_->status().connect_failures == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);  // polling a condition, bounded by the deadline
  }
  EXPECT_GE(monitor_->status().connect_failures, 1U);
  EXPECT_FALSE(monitor_->all_closed());
  plc_->set_coil(0, false);  // the PLC restarted with its outputs reset
  plc_->start();
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  EXPECT_TRUE(plc_->wait_coil(0, true, kWait)) << "outputs are rewritten after a reconnect";
}

TEST_F(InterlockSim, NoPlcAtStartIsOpen) {
  plc_->stop();  // nothing listens on its port now
  start_monitor(config());
  const auto opened = events_.wait(InterlockEvent::Kind::kOpened, seen_);
  ASSERT_TRUE(opened);
  EXPECT_TRUE(opened->link_down);
  EXPECT_FALSE(monitor_->all_closed());
  plc_->start();
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
}

TEST_F(InterlockSim, DroppedConnectionReconnects) {
  start_monitor(config());
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  plc_->drop_clients();
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kOpened, seen_));
  ASSERT_TRUE(events_.wait(InterlockEvent::Kind::kClosed, seen_));
  EXPECT_GE(plc_->counters().clients, 2U);
}

TEST(ModbusClient, RejectsBadParametersAndReportsRefusal) {
  ModbusLinkConfig bad;
  bad.unit_id = 300;
  EXPECT_THROW(ModbusClient{bad}, cellbench::modbus::ModbusError);
  ModbusLinkConfig rtu;
  rtu.kind = ModbusLinkConfig::Kind::kRtu;
  rtu.device = "/dev/cellbench-no-such-tty";
  rtu.parity = 'X';
  EXPECT_THROW(ModbusClient{rtu}, cellbench::modbus::ModbusError);
  rtu.parity = 'N';
  ModbusClient serial(rtu);
  EXPECT_NE(serial.describe().find("rtu /dev/cellbench-no-such-tty 19200 8N1"), std::string::npos);
  try {
    serial.connect();
    FAIL() << "connecting a missing serial device must fail";
  } catch (const cellbench::modbus::ModbusError& e) {
    EXPECT_NE(std::string(e.what()).find("connect"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(serial.connected());
  EXPECT_THROW(serial.read_bit(BitTable::kCoil, 0), cellbench::modbus::ModbusError);
}

}  // namespace
