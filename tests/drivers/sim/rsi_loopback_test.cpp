// The RSI driver (RsiLink) against the simulated KRC's RSI sender over loopback.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/kuka/rsi_link.hpp"
#include "cellbench/kuka/rsi_parser.hpp"
#include "cellbench/sim_krc/rsi_sender.hpp"

namespace {

using namespace cellbench;
using Clock = std::chrono::steady_clock;

// Waits until `cond` holds or `timeout_s` of real time passed.
bool wait_for(const std::function<bool()>& cond, double timeout_s = 20.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return cond();
}

sim_krc::RsiRobotSample fixed_sample(double) {
  sim_krc::RsiRobotSample s;
  s.ai_pos_deg = {0, -90, 90, 0, 0, 0};
  s.as_pos_deg = s.ai_pos_deg;
  s.r_ist = {540, 0, 895, 180, 0, 180};
  s.r_sol = s.r_ist;
  return s;
}

kuka::RsiLinkConfig link_config() {
  kuka::RsiLinkConfig c;
  c.bind_host = "127.0.0.1";
  c.bind_port = 0;
  return c;
}

sim_krc::RsiSenderConfig sender_config(std::uint16_t port, int timeout = 10) {
  sim_krc::RsiSenderConfig c;
  c.ethernet = sim_krc::RsiEthernetConfig::cellbench_default();
  c.ethernet.ip_number = "127.0.0.1";
  c.ethernet.port = port;
  c.timeout_cycles = timeout;
  return c;
}

TEST(RsiLoopback, EchoesEveryIpocUnchanged) {
  kuka::RsiLink link(link_config());
  link.start();
  const sim_krc::SimClock clock(4.0);  // 4 ms cycles at 1 ms real
  auto cfg = sender_config(link.local_port(), 1000000);
  sim_krc::RsiSender sender(cfg, clock, fixed_sample);
  sender.start();
  std::vector<std::uint64_t> ipocs;
  kuka::RsiState st;
  ASSERT_TRUE(wait_for([&] {
    while (link.try_pop(st)) ipocs.push_back(st.ipoc);
    return ipocs.size() >= 500;
  }));
  sender.stop();
  link.stop();
  // Consecutive states step by the cycle in ms (a lost datagram would show as a gap of 8).
  std::size_t steps_of_4 = 0;
  for (std::size_t i = 1; i < ipocs.size(); ++i) {
    ASSERT_GT(ipocs[i], ipocs[i - 1]);
    ASSERT_EQ((ipocs[i] - cfg.first_ipoc) % 4, 0u);
    steps_of_4 += (ipocs[i] - ipocs[i - 1]) == 4 ? 1 : 0;
  }
  const auto s = link.stats();
  // Loopback UDP does not drop; a gap can only come from this thread not draining the ring.
  if (s.ring_overflow == 0) {
    EXPECT_EQ(steps_of_4, ipocs.size() - 1);
  }
  const auto c = sender.counters();
  EXPECT_EQ(c.malformed, 0u);
  EXPECT_EQ(c.wrong_type, 0u);
  EXPECT_GT(c.on_time, 0u);
  // Every reply the sender accepted matched the IPOC it had just sent; late ones are counted, not
  // asserted (timing depends on the machine: see bench/drivers/rsi_latency_bench.cpp).
  EXPECT_EQ(c.on_time + c.late + 1, c.sent);
  EXPECT_EQ(s.malformed, 0u);
  EXPECT_GE(s.cycles, ipocs.size());
  EXPECT_GT(s.latency.count, 0u);
  EXPECT_EQ(sender.state(), sim_krc::RsiSenderState::kStopped);
}

TEST(RsiLoopback, RsiTimeoutWhenTheDriverStopsAnswering) {
  kuka::RsiLink link(link_config());
  link.start();
  const sim_krc::SimClock clock(1.0);  // 4 ms cycles: Timeout 10 = 44 ms of silence
  auto cfg = sender_config(link.local_port(), 10);
  sim_krc::RsiSender sender(cfg, clock, fixed_sample);
  sender.start();
  ASSERT_TRUE(wait_for([&] { return link.stats().cycles >= 50; }));
  EXPECT_EQ(sender.state(), sim_krc::RsiSenderState::kRunning);
  link.stop();  // the PC goes silent
  ASSERT_TRUE(sender.wait_until_finished(20.0));
  EXPECT_EQ(sender.state(), sim_krc::RsiSenderState::kTimeout);
  EXPECT_NE(sender.message().find("RSITimeout"), std::string::npos) << sender.message();
  EXPECT_GE(sender.counters().late, 11u);
  EXPECT_LE(sender.counters().late_sent_on_time, sender.counters().late);
  EXPECT_EQ(sender.counters().max_delay, 11u);
}

TEST(RsiLoopback, HeartbeatAdvancesIdleAndStopsWhileTheThreadIsStalled) {
  kuka::RsiLink link(link_config());
  link.start();
  // No controller: the loop still wakes every 50 ms.
  const auto b0 = link.heartbeat();
  ASSERT_TRUE(wait_for([&] { return link.heartbeat() >= b0 + 3; }));
  // A stalled reply thread (what the systemd watchdog must notice) leaves the heartbeat still.
  link.debug_stall(1.0);
  const auto t0 = Clock::now();
  ASSERT_TRUE(wait_for([&] {
    const auto b = link.heartbeat();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    return link.heartbeat() == b;
  }));
  const auto b1 = link.heartbeat();
  ASSERT_TRUE(wait_for([&] { return link.heartbeat() > b1; }));
  EXPECT_GE(Clock::now() - t0, std::chrono::milliseconds(200));
  link.stop();
}

TEST(RsiLoopback, WrongSentypeIsNeverAcceptedAndTimesOut) {
  auto lc = link_config();
  lc.writer.sentype = "Other";
  kuka::RsiLink link(lc);
  link.start();
  const sim_krc::SimClock clock(4.0);
  sim_krc::RsiSender sender(sender_config(link.local_port(), 5), clock, fixed_sample);
  sender.start();
  ASSERT_TRUE(sender.wait_until_finished(20.0));
  EXPECT_EQ(sender.state(), sim_krc::RsiSenderState::kTimeout);
  // The driver answered (it sent at least Timeout + 1 = 6 datagrams before timing out), yet no
  // answer was ever accepted. How many of those answers reached the sender before it stopped
  // depends on scheduling (1 ms cycles here), so only "never accepted" is asserted on that side.
  EXPECT_TRUE(wait_for([&] { return link.stats().cycles >= 5; }));
  EXPECT_EQ(sender.counters().on_time, 0u);
  EXPECT_LE(sender.counters().wrong_type, link.stats().cycles);
}

TEST(RsiLoopback, CorrectionShowsInActualOnlyAndIsClamped) {
  auto lc = link_config();
  lc.limits.max_step_per_cycle = 0.1;
  lc.limits.max_total = 1.0;
  kuka::RsiLink link(lc);
  link.start();
  const sim_krc::SimClock clock(4.0);
  sim_krc::RsiSender sender(sender_config(link.local_port(), 1000000), clock, fixed_sample);
  sender.start();
  link.set_correction({3.0, 0, 0, 0, 0, 0});  // asks beyond the 1 mm limit
  kuka::RsiState st;
  bool seen = false;
  ASSERT_TRUE(wait_for([&] {
    while (link.try_pop(st)) {
      if (st.r_ist[0] - st.r_sol[0] > 0.999) seen = true;
    }
    return seen;
  }));
  EXPECT_NEAR(st.r_sol[0], 540.0, 1e-9);  // setpoint never shows the correction
  EXPECT_NEAR(sender.cartesian_correction()[0], 1.0, 1e-9);
  sender.stop();
  link.stop();
  EXPECT_GT(link.stats().clamped, 0u);
}

// A hand-rolled responder that skips chosen cycles, to check Delay and HOLDON on the sender.
class SkippingResponder {
 public:
  SkippingResponder() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~SkippingResponder() {
    halt();
    ::close(fd_);
  }
  void halt() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::uint16_t port() const { return port_; }
  std::function<bool(std::size_t)> skip;  // by datagram index
  std::vector<kuka::RsiState> seen;
  std::atomic<std::size_t> count{0};

 private:
  void run() {
    char buf[65536];
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      sockaddr_in from{};
      socklen_t fl = sizeof from;
      const auto n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
      if (n <= 0) continue;
      kuka::RsiState st;
      if (kuka::RsiParser::parse(std::string_view(buf, static_cast<std::size_t>(n)), st) !=
          kuka::RsiParseStatus::kOk) {
        continue;
      }
      const std::size_t i = count.load();
      if (i < 1000) seen.push_back(st);
      count.store(i + 1);
      if (skip && skip(i)) continue;
      const std::string r = "<Sen Type=\"ImFree\"><RKorr X=\"0.5\" Y=\"0.25\"/><IPOC>" +
                            std::to_string(st.ipoc) + "</IPOC></Sen>";
      ::sendto(fd_, r.data(), r.size(), 0, reinterpret_cast<sockaddr*>(&from), fl);
    }
  }
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(RsiLoopback, DelayCountsConsecutiveLateCyclesAndHoldonApplies) {
  SkippingResponder responder;
  responder.skip = [](std::size_t i) { return i >= 20 && i < 23; };  // three missed replies
  sim_krc::SimClock clock(1.0);  // 4 ms real cycles: generous for the responder
  auto cfg = sender_config(responder.port(), 100);
  cfg.ethernet.receive.clear();
  cfg.ethernet.receive.push_back({"RKorr.X", "DOUBLE", "1", true});   // HOLDON=1
  cfg.ethernet.receive.push_back({"RKorr.Y", "DOUBLE", "2", false});  // HOLDON=0
  sim_krc::RsiSender sender(cfg, clock, fixed_sample);
  sender.start();
  ASSERT_TRUE(wait_for([&] { return responder.count.load() >= 40; }));
  sender.stop();
  responder.halt();
  const auto& s = responder.seen;
  ASSERT_GE(s.size(), 40u);
  // Datagram i+1 carries the verdict on reply i. Checked as invariants over the whole sequence,
  // so that an occasional late reply on a loaded machine does not matter:
  bool had_reply = false;
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    const auto d0 = s[i].delay;
    const auto d1 = s[i + 1].delay;
    // Delay counts consecutive late cycles and resets on an on-time reply.
    EXPECT_TRUE(d1 == 0 || d1 == d0 + 1) << "datagram " << i + 1 << ": " << d0 << " -> " << d1;
    // A reply that was never sent is always late.
    if (i >= 20 && i < 23) {
      EXPECT_EQ(d1, d0 + 1) << "datagram " << i + 1;
    }
    // HOLDON: X (HOLDON=1) keeps 0.5 once received; Y (HOLDON=0) is 0 after a late cycle.
    if (d1 == 0) had_reply = true;
    const double x = s[i + 1].r_ist[0] - s[i + 1].r_sol[0];
    const double y = s[i + 1].r_ist[1] - s[i + 1].r_sol[1];
    if (had_reply) {
      EXPECT_NEAR(x, 0.5, 1e-9) << "datagram " << i + 1;
      EXPECT_NEAR(y, d1 == 0 ? 0.25 : 0.0, 1e-9) << "datagram " << i + 1;
    }
  }
  EXPECT_TRUE(had_reply);
  EXPECT_GE(s[23].delay, 3);
}

}  // namespace

namespace {

TEST(RsiLoopback, MalformedDatagramsAreCountedAndNeverAnswered) {
  kuka::RsiLink link(link_config());
  link.start();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(link.local_port());
  const auto send = [&](const std::string& d) {
    ::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  };
  send("<Rob Type=\"KUKA\"><AIPos A1=\"0.0\"/></Rob>");  // no IPOC
  send("<Rob Type=\"KUKA\"><IPOC>12</IPOC>");            // truncated
  send(std::string(60000, '\x7f'));                      // garbage
  send("<Rob Type=\"KUKA\"><IPOC>4711</IPOC></Rob>");    // good: the only answer
  ASSERT_TRUE(wait_for([&] { return link.stats().cycles == 1; }));
  EXPECT_EQ(link.stats().malformed, 3u);
  char buf[2048];
  const auto n = ::recv(fd, buf, sizeof buf, 0);
  ASSERT_GT(n, 0);
  const std::string reply(buf, static_cast<std::size_t>(n));
  EXPECT_NE(reply.find("<IPOC>4711</IPOC>"), std::string::npos) << reply;
  // Nothing else arrives: the malformed ones were not answered (they came first).
  pollfd p{fd, POLLIN, 0};
  EXPECT_EQ(::poll(&p, 1, 100), 0);
  ::close(fd);
  link.stop();
}

}  // namespace
