// The control API over a real Unix socket (and loopback TCP) against a daemon running in-process.
#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/config_loader.hpp"
#include "cellbench/daemon/control_client.hpp"
#include "cellbench/daemon/control_server.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/storage.hpp"

namespace {

namespace fs = std::filesystem;
using cellbench::daemon::ControlClient;
using cellbench::daemon::Daemon;
using nlohmann::json;
using namespace std::chrono_literals;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class ControlApi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cb_ctl_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    doc_ = json::parse(read_text(fs::path(CELLBENCH_CONFIG_DIR) / "sim.json"));
    doc_["daemon"]["state_dir"] = dir_.string();
  }
  void TearDown() override {
    daemon_.reset();
    fs::remove_all(dir_);
  }

  void start() {
    auto config = cellbench::daemon::parse_config(doc_.dump(), "test.json", dir_);
    logger_ =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    daemon_ = std::make_unique<Daemon>(std::move(config),
                                       cellbench::daemon::DaemonOptions{false, logger_});
    daemon_->start();
  }

  ControlClient connect() {
    return ControlClient::connect_unix((dir_ / "cellbench.sock").string());
  }

  /// Runs `f` on the daemon's io thread and waits for it.
  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto fut = task.get_future();
    daemon_->post([&task] { task(); });
    return fut.get();
  }

  static json parse(const std::string& line) { return json::parse(line); }
  static int error_code(const std::string& line) { return parse(line).at("error").at("code"); }

  fs::path dir_;
  json doc_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<Daemon> daemon_;
};

TEST_F(ControlApi, StatusAndSocketMode) {
  start();
  auto c = connect();
  const auto r = parse(c.call("status"));
  EXPECT_EQ(r["result"]["protocol_version"], 1);
  EXPECT_EQ(r["result"]["state_dir"], dir_.string());
  EXPECT_TRUE(r["result"]["run"].is_null());
  EXPECT_EQ(r["result"]["control"]["clients"], 1);
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "cellbench.sock").c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660U);
}

TEST_F(ControlApi, BadRequestsOfEveryKindKeepTheConnection) {
  start();
  auto c = connect();
  struct Case {
    std::string line;
    int code;
    json id;
  };
  const std::vector<Case> cases{
      {"{not json", -32700, nullptr},
      {"\"just a string\"", -32600, nullptr},
      {"42", -32600, nullptr},
      {"[]", -32600, nullptr},
      {R"({"method":"status","id":1})", -32600, 1},
      {R"({"jsonrpc":"1.0","method":"status","id":2})", -32600, 2},
      {R"({"jsonrpc":"2.0","method":7,"id":3})", -32600, 3},
      {R"({"jsonrpc":"2.0","method":"status","id":{"x":1}})", -32600, nullptr},
      {R"({"jsonrpc":"2.0","method":"status","id":4,"extra":true})", -32600, 4},
      {R"({"jsonrpc":"2.0","method":"no.such","id":5})", -32601, 5},
      {R"({"jsonrpc":"2.0","method":"status","params":[1],"id":6})", -32602, 6},
      {R"({"jsonrpc":"2.0","method":"status","params":{"x":1},"id":7})", -32602, 7},
      {R"({"jsonrpc":"2.0","method":"runs.get","id":8})", -32602, 8},
      {R"({"jsonrpc":"2.0","method":"runs.get","params":{"id":"one"},"id":9})", -32602, 9},
      {R"({"jsonrpc":"2.0","method":"runs.get","params":{"id":123},"id":"s"})", -32004, "s"},
      {R"({"jsonrpc":"2.0","method":"subscribe","params":{"topics":["weather"]},"id":10})", -32602,
       10},
      {R"({"jsonrpc":"2.0","method":"runs.list","params":{"limit":5000},"id":11})", -32602, 11},
  };
  for (const auto& k : cases) {
    c.send_raw(k.line + "\n");
    const auto line = c.read_line(5s);
    ASSERT_TRUE(line) << "no answer to " << k.line;
    const auto j = parse(*line);
    EXPECT_EQ(j["jsonrpc"], "2.0") << *line;
    EXPECT_EQ(j["error"]["code"], k.code) << k.line << " -> " << *line;
    EXPECT_EQ(j["id"], k.id) << k.line << " -> " << *line;
    EXPECT_TRUE(j["error"]["message"].is_string());
  }
  // A notification (no id) gets no answer: the next line is the answer to the next request.
  c.send_raw(R"({"jsonrpc":"2.0","method":"status"})"
             "\n");
  c.send_raw(R"({"jsonrpc":"2.0","method":"status","id":"after"})"
             "\n");
  auto line = c.read_line(5s);
  ASSERT_TRUE(line);
  EXPECT_EQ(parse(*line)["id"], "after");
  // A batch answers each request in it; a CRLF line end is accepted.
  c.send_raw(
      R"([{"jsonrpc":"2.0","method":"status","id":1},{"jsonrpc":"2.0","method":"x","id":2},3])"
      "\r\n");
  line = c.read_line(5s);
  ASSERT_TRUE(line);
  const auto batch = parse(*line);
  ASSERT_TRUE(batch.is_array());
  ASSERT_EQ(batch.size(), 3U);
  EXPECT_TRUE(batch[0].contains("result"));
  EXPECT_EQ(batch[1]["error"]["code"], -32601);
  EXPECT_EQ(batch[2]["error"]["code"], -32600);
  // Still usable.
  EXPECT_TRUE(parse(c.call("status")).contains("result"));
}

TEST_F(ControlApi, OversizedRequestIsRejectedAndTheConnectionStaysUsable) {
  start();
  auto c = connect();
  constexpr std::size_t kLimit = 1 << 20;
  // Exactly at the limit (padded with spaces, valid JSON): accepted.
  std::string at_limit = R"({"jsonrpc":"2.0","method":"status","id":"big"})";
  at_limit.append(kLimit - at_limit.size(), ' ');
  c.send_raw(at_limit + "\n");
  auto line = c.read_line(10s);
  ASSERT_TRUE(line);
  EXPECT_EQ(parse(*line)["id"], "big");
  EXPECT_TRUE(parse(*line).contains("result"));
  // One byte over, sent in pieces: -32600, then the next request is answered normally.
  std::string over = R"({"jsonrpc":"2.0","method":"status","id":"over","params":{"pad":")";
  over.append(kLimit + 1 - over.size() - 3, 'a');
  over += "\"}}";
  ASSERT_EQ(over.size(), kLimit + 1);
  for (std::size_t i = 0; i < over.size(); i += 300000) c.send_raw(over.substr(i, 300000));
  c.send_raw("\n");
  c.send_raw(R"({"jsonrpc":"2.0","method":"status","id":"next"})"
             "\n");
  line = c.read_line(10s);
  ASSERT_TRUE(line);
  EXPECT_EQ(error_code(*line), -32600);
  EXPECT_NE(parse(*line)["error"]["message"].get<std::string>().find("exceeds 1048576 bytes"),
            std::string::npos);
  line = c.read_line(10s);
  ASSERT_TRUE(line);
  EXPECT_EQ(parse(*line)["id"], "next");
  // 5 MiB without a newline at all, then a request.
  c.send_raw(std::string(5 << 20, 'x') + "\n");
  EXPECT_EQ(error_code(*c.read_line(10s)), -32600);
  const auto s = parse(c.call("status"));
  EXPECT_EQ(s["result"]["control"]["oversized"], 2);
}

TEST_F(ControlApi, ManyConcurrentClients) {
  start();
  constexpr int kClients = 16;
  constexpr int kCalls = 40;
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kClients; ++t) {
    threads.emplace_back([&, t] {
      auto c = connect();
      for (int i = 0; i < kCalls; ++i) {
        // Pipelined: two requests before reading either answer.
        const std::string a = R"({"jsonrpc":"2.0","method":"status","id":")" + std::to_string(t) +
                              "-" + std::to_string(i) + "\"}\n";
        const std::string b =
            R"({"jsonrpc":"2.0","method":"runs.list","id":)" + std::to_string(i) + "}\n";
        c.send_raw(a + b);
        const auto ra = c.read_line(10s);
        const auto rb = c.read_line(10s);
        if (ra && rb && parse(*ra)["id"] == std::to_string(t) + "-" + std::to_string(i) &&
            parse(*rb)["id"] == i && parse(*rb)["result"]["runs"].is_array()) {
          ++ok;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), kClients * kCalls);
}

TEST_F(ControlApi, SlowSubscriberIsDroppedWhileOthersKeepReceiving) {
  doc_["daemon"]["subscriber_queue_messages"] = 32;
  start();
  auto slow = connect();
  auto fast = connect();
  EXPECT_TRUE(parse(slow.call("subscribe", R"({"topics":["metrics"]})")).contains("result"));
  const auto sub = parse(fast.call("subscribe", R"({"topics":["metrics","log"]})"));
  EXPECT_EQ(sub["result"]["topics"], json::array({"log", "metrics"}));

  constexpr int kMessages = 3000;
  constexpr int kChunk = 20;
  const std::string pad(1000, 'p');
  int received = 0;
  bool saw_drop_log = false;
  for (int base = 0; base < kMessages; base += kChunk) {
    for (int i = base; i < base + kChunk; ++i)
      daemon_->publish("metrics", json{{"seq", i}, {"pad", pad}});
    // Wait until the fast client has everything of this chunk (no sleeps, a deadline per line).
    while (received < base + kChunk) {
      const auto line = fast.next_notification(10s);
      ASSERT_TRUE(line) << "fast subscriber stalled at " << received;
      const auto n = parse(*line);
      if (n["method"] == "log") {
        saw_drop_log = saw_drop_log || n["params"]["message"].get<std::string>().find(
                                           "dropping client") != std::string::npos;
        continue;
      }
      ASSERT_EQ(n["method"], "metrics");
      ASSERT_EQ(n["params"]["seq"], received);
      ++received;
    }
  }
  EXPECT_EQ(received, kMessages);
  // The slow client was dropped: it reads what was buffered, then end of stream.
  int slow_got = 0;
  while (slow.read_line(10s)) ++slow_got;
  EXPECT_TRUE(slow.eof());
  EXPECT_LT(slow_got, kMessages);
  const auto s = parse(fast.call("status"));
  EXPECT_EQ(s["result"]["control"]["dropped_slow"], 1);
  // The log notification of the drop may still be on its way.
  for (int i = 0; i < 100 && !saw_drop_log; ++i) {
    const auto line = fast.next_notification(5s);
    if (!line) break;
    const auto n = parse(*line);
    saw_drop_log = n["method"] == "log" && n["params"]["message"].get<std::string>().find(
                                               "dropping client") != std::string::npos;
  }
  EXPECT_TRUE(saw_drop_log);
}

TEST_F(ControlApi, RunControlAgainstTheStateMachine) {
  start();
  auto c = connect();
  EXPECT_EQ(error_code(c.call("run.pause")), -32010);
  const auto id = on_io([&] {
    return daemon_->runs().begin_run("test.pose", R"({"cycles":30})",
                                     daemon_->config_snapshot_id());
  });
  EXPECT_THROW(on_io([&] { return daemon_->runs().begin_run("test.pose", "{}", std::nullopt); }),
               cellbench::daemon::RunError);
  ASSERT_TRUE(parse(c.call("subscribe", R"({"topics":["state"]})")).contains("result"));
  auto r = parse(c.call("run.pause", R"({"reason":"operator coffee"})"));
  EXPECT_EQ(r["result"]["state"], "paused");
  EXPECT_EQ(r["result"]["from"], "connecting");
  auto n = parse(*c.next_notification(5s));
  EXPECT_EQ(n["method"], "state");
  EXPECT_EQ(n["params"]["run_id"], id);
  EXPECT_EQ(n["params"]["to"], "paused");
  EXPECT_NE(n["params"]["reason"].get<std::string>().find("operator coffee"), std::string::npos);

  r = parse(c.call("run.pause"));
  EXPECT_EQ(r["error"]["code"], -32011);
  EXPECT_NE(r["error"]["message"].get<std::string>().find("already paused"), std::string::npos);
  EXPECT_EQ(error_code(c.call("run.resume", R"({"id":9999})")), -32010);
  EXPECT_EQ(parse(c.call("run.resume"))["result"]["state"], "connecting");
  const auto st = parse(c.call("status"));
  EXPECT_EQ(st["result"]["run"]["id"], id);
  EXPECT_EQ(st["result"]["run"]["state"], "connecting");
  // The orchestrator's events go through the same machine.
  const auto t =
      on_io([&] { return daemon_->runs().apply(cellbench::daemon::RunEvent::kConnected); });
  EXPECT_TRUE(t.accepted);
  EXPECT_EQ(parse(c.call("run.abort", R"({"id":)" + std::to_string(id) + "}"))["result"]["state"],
            "aborted");
  EXPECT_EQ(error_code(c.call("run.resume")), -32010);

  const auto list = parse(c.call("runs.list"));
  ASSERT_EQ(list["result"]["runs"].size(), 1U);
  EXPECT_EQ(list["result"]["runs"][0]["state"], "aborted");
  const auto got = parse(c.call("runs.get", R"({"id":)" + std::to_string(id) + "}"));
  const auto& run = got["result"];
  EXPECT_EQ(run["kind"], "test.pose");
  EXPECT_EQ(run["params"]["cycles"], 30);
  EXPECT_EQ(run["config_id"], daemon_->config_snapshot_id());
  std::vector<std::string> events;
  for (const auto& tr : run["transitions"]) events.push_back(tr["event"]);
  EXPECT_EQ(events, (std::vector<std::string>{"create", "pause", "resume", "connected", "abort"}));
  EXPECT_EQ(run["samples"]["robot"], 0);
  EXPECT_TRUE(run["calibration"].is_null());
  EXPECT_FALSE(run["ended_at_us"].is_null());
}

TEST_F(ControlApi, ShutdownInterruptsTheActiveRunAndRestartReportsIt) {
  start();
  const auto id =
      on_io([&] { return daemon_->runs().begin_run("calibrate.base", "{}", std::nullopt); });
  daemon_.reset();
  EXPECT_FALSE(fs::exists(dir_ / "cellbench.sock"));
  start();
  auto c = connect();
  const auto got = parse(c.call("runs.get", R"({"id":)" + std::to_string(id) + "}"));
  EXPECT_EQ(got["result"]["state"], "interrupted");
  EXPECT_EQ(got["result"]["transitions"].back()["event"], "shutdown");
}

TEST_F(ControlApi, TcpNeedsTheToken) {
  doc_["daemon"]["tcp"] = {
      {"bind", "127.0.0.1"}, {"port", 0}, {"token", "0123456789abcdef-secret"}};
  start();
  const int port = daemon_->control().tcp_port();
  ASSERT_GT(port, 0);
  auto c = ControlClient::connect_tcp("127.0.0.1", port);
  EXPECT_EQ(error_code(c.call("status")), -32001);
  EXPECT_EQ(error_code(c.call("auth", R"({"token":"wrong"})")), -32001);
  EXPECT_EQ(error_code(c.call("auth")), -32602);
  EXPECT_EQ(
      parse(c.call("auth", R"({"token":"0123456789abcdef-secret"})"))["result"]["authenticated"],
      true);
  const auto s = parse(c.call("status"));
  EXPECT_EQ(s["result"]["tcp_port"], port);
  // Unix clients need no token.
  auto u = connect();
  EXPECT_TRUE(parse(u.call("status")).contains("result"));
}

TEST_F(ControlApi, ClientsBeyondTheLimitAreRefused) {
  doc_["daemon"]["max_clients"] = 2;
  start();
  auto a = connect();
  auto b = connect();
  EXPECT_TRUE(parse(a.call("status")).contains("result"));
  EXPECT_TRUE(parse(b.call("status")).contains("result"));
  auto c = connect();  // accepted by the kernel, closed by the daemon
  EXPECT_FALSE(c.read_line(10s));
  EXPECT_TRUE(c.eof());
  EXPECT_EQ(parse(a.call("status"))["result"]["control"]["refused"], 1);
}

TEST_F(ControlApi, ASecondDaemonOnTheSameSocketFails) {
  start();
  auto config = cellbench::daemon::parse_config(doc_.dump(), "test.json", dir_);
  cellbench::daemon::apply_overrides(
      config, {(dir_ / "second").string(), (dir_ / "cellbench.sock").string(), std::nullopt});
  Daemon second(std::move(config), {false, logger_});
  EXPECT_THROW(second.start(), std::runtime_error);
  auto c = connect();
  EXPECT_TRUE(parse(c.call("status")).contains("result"));
}

}  // namespace
