// `cellbench rsi listen` against the simulated KRC's RSI sender, run as a real process.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cellbench/sim_krc/rsi_sender.hpp"
#include "cellbench/test/run_process.hpp"

namespace {

using cellbench::test::run_process;
namespace sim = cellbench::sim_krc;

// A free UDP port on loopback (bound and released; the sender keeps sending until it is used).
std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(RsiListenCli, JsonAfterNCycles) {
  const std::uint16_t port = free_udp_port();
  sim::RsiSenderConfig cfg;
  cfg.ethernet = sim::RsiEthernetConfig::cellbench_default();
  cfg.ethernet.port = port;
  cfg.timeout_cycles = 1000000;  // the listener starts a little later than the sender
  const sim::SimClock clock(4.0);
  sim::RsiSender sender(cfg, clock, [](double) { return sim::RsiRobotSample{}; });
  sender.start();
  const auto r = run_process({CELLBENCH_CLI, "rsi", "listen", "--bind",
                              "127.0.0.1:" + std::to_string(port), "--cycles", "300", "--json"});
  sender.stop();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j.at("cycles").get<std::uint64_t>(), 300u);
  EXPECT_EQ(j.at("malformed").get<std::uint64_t>(), 0u);
  EXPECT_TRUE(j.at("late").is_number_unsigned());
  EXPECT_TRUE(j.at("period_jitter_us").is_number());
  for (const char* k : {"p50", "p99", "p999", "max"}) {
    EXPECT_GT(j.at("latency_us").at(k).get<double>(), 0.0) << k;
  }
  EXPECT_LE(j["latency_us"]["p50"].get<double>(), j["latency_us"]["max"].get<double>());
  // Every answer reached the sender, on time or late (how many were late depends on the load).
  const auto c = sender.counters();
  EXPECT_GE(c.on_time + c.stale, j.at("cycles").get<std::uint64_t>() - 1);
  EXPECT_EQ(c.malformed + c.wrong_type, 0u);
}

TEST(RsiListenCli, BadBindIsAUsageError) {
  auto r = run_process({CELLBENCH_CLI, "rsi", "listen", "--bind", "localhost"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("HOST:PORT"), std::string::npos) << r.err;
  r = run_process({CELLBENCH_CLI, "rsi", "listen", "--bind", "10.255.255.1:49152"});
  EXPECT_EQ(r.exit_code, 2);  // not an address of this host
  EXPECT_NE(r.err.find("cannot bind"), std::string::npos) << r.err;
}

}  // namespace
