// Bad requests sent to the cellbenchd binary over its Unix socket. The framing and JSON-RPC cases
// that tests/daemon/control_api_test.cpp covers in-process (not JSON, not an object, wrong or
// missing jsonrpc, method not a string, bad id type, unknown member, unknown method, params an
// array, unknown/missing/mistyped runs.get id, unknown topic, limit out of range, notifications,
// mixed batches, CRLF, over 1 MiB) are not repeated; these are the rest: encodings, nesting,
// trailing data, parameter errors of every method, clients that vanish mid-request, and the
// methods of the orchestration layer (skipped while their piece is missing).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "integration_env.hpp"

namespace cellbench::integration {
namespace {

struct Case {
  std::string line;     ///< sent as it is, plus '\n'
  int code;             ///< expected error code
  json id;              ///< expected id of the answer
  std::string mention;  ///< the error message must contain this ("" = no check)
};

class BadRequests : public ::testing::Test {
 protected:
  void SetUp() override { rpc_ = h_.daemon.start_and_connect(); }
  void TearDown() override {
    // Every case leaves the daemon running and this connection usable.
    if (rpc_ && !rpc_->closed()) {
      EXPECT_TRUE(rpc_->call("status").contains("result"));
    }
    EXPECT_TRUE(h_.daemon.running()) << "cellbenchd died";
    print_log_on_failure(h_.daemon);
  }

  void expect_errors(const std::vector<Case>& cases) {
    for (const auto& k : cases) {
      rpc_->send_raw(k.line + "\n");
      const auto r = rpc_->next_response(30s);
      ASSERT_TRUE(r) << "no answer to " << k.line;
      ASSERT_TRUE(r->is_object()) << k.line << " -> " << r->dump();
      EXPECT_EQ((*r)["jsonrpc"], "2.0") << r->dump();
      EXPECT_EQ((*r)["id"], k.id) << k.line << " -> " << r->dump();
      ASSERT_TRUE(r->contains("error")) << k.line << " -> " << r->dump();
      EXPECT_EQ((*r)["error"]["code"], k.code) << k.line << " -> " << r->dump();
      const std::string message = (*r)["error"].value("message", "");
      EXPECT_FALSE(message.empty()) << k.line;
      if (!k.mention.empty()) {
        EXPECT_NE(message.find(k.mention), std::string::npos)
            << k.line << ": the message should name '" << k.mention << "': " << message;
      }
    }
  }

  /// Calls `method` with `params` and expects the error `code`, its message naming `mention`.
  void expect_call_error(const std::string& method, const json& params, int code,
                         const std::string& mention) {
    const json r = rpc_->call(method, params);
    ASSERT_TRUE(r.contains("error")) << method << " " << params.dump() << " -> " << r.dump();
    EXPECT_EQ(r["error"]["code"], code) << method << " " << params.dump() << " -> " << r.dump();
    const std::string message = r["error"].value("message", "");
    EXPECT_NE(message.find(mention), std::string::npos)
        << method << " " << params.dump() << ": the message should name '" << mention
        << "': " << message;
  }

  Harness h_{sim_config(), "badreq"};
  std::unique_ptr<test::RpcConnection> rpc_;
};

TEST_F(BadRequests, EncodingNestingAndTrailingData) {
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  expect_errors({
      // Not UTF-8, in a string and outside one.
      {"{\"jsonrpc\":\"2.0\",\"method\":\"st\xff"
       "atus\",\"id\":1}",
       -32700, nullptr, ""},
      {"{\"jsonrpc\":\"2.0\",\"method\":\"status\",\"id\":\"\xc3\x28\"}", -32700, nullptr, ""},
      {"\xef\xbb\xbf{\"jsonrpc\":\"2.0\",\"method\":\"status\",\"id\":1}\xfe", -32700, nullptr, ""},
      // A lone surrogate escape.
      {R"({"jsonrpc":"2.0","method":"\ud800","id":2})", -32700, nullptr, ""},
      // A NUL byte inside the line, and data after the object.
      {std::string(R"({"jsonrpc":"2.0","method":"status","id":3})") + '\0' + "x", -32700, nullptr,
       ""},
      {R"({"jsonrpc":"2.0","method":"status","id":4} {"jsonrpc":"2.0"})", -32700, nullptr, ""},
      // Truncated object, and a number too large for any type.
      {R"({"jsonrpc":"2.0","method":"status","id":5)", -32700, nullptr, ""},
      {R"({"jsonrpc":"2.0","method":"status","id":1e999999})", -32700, nullptr, ""},
      // A value that is not a request at all inside an object's place.
      {"null", -32600, nullptr, ""},
      {"true", -32600, nullptr, ""},
      // jsonrpc spelled as a number, or with a space.
      {R"({"jsonrpc":2.0,"method":"status","id":6})", -32600, 6, "jsonrpc"},
      {R"({"jsonrpc":"2.0 ","method":"status","id":7})", -32600, 7, "jsonrpc"},
      // id of the wrong type: boolean, array.
      {R"({"jsonrpc":"2.0","method":"status","id":true})", -32600, nullptr, "id"},
      {R"({"jsonrpc":"2.0","method":"status","id":[1]})", -32600, nullptr, "id"},
      // params of every non-object type.
      {R"({"jsonrpc":"2.0","method":"status","params":null,"id":8})", -32602, 8, "params"},
      {R"({"jsonrpc":"2.0","method":"status","params":"x","id":9})", -32602, 9, "params"},
      {R"({"jsonrpc":"2.0","method":"status","params":3,"id":10})", -32602, 10, "params"},
      // Method names are exact.
      {R"({"jsonrpc":"2.0","method":"","id":11})", -32601, 11, ""},
      {R"({"jsonrpc":"2.0","method":"Status","id":12})", -32601, 12, "Status"},
      {R"({"jsonrpc":"2.0","method":"status ","id":13})", -32601, 13, ""},
      {R"({"jsonrpc":"2.0","method":"runs","id":14})", -32601, 14, "runs"},
  });
  // A deeply nested batch: one element that is not an object. Answered, the daemon survives.
  rpc_->send_raw(deep + "\n");
  const auto r = rpc_->next_response(60s);
  ASSERT_TRUE(r);
  if (r->is_array()) {
    ASSERT_EQ(r->size(), 1U) << r->dump().substr(0, 200);
    EXPECT_EQ((*r)[0]["error"]["code"], -32600);
  } else {
    // Refusing the nesting depth as a parse error is fine too.
    EXPECT_EQ((*r)["error"]["code"], -32700) << r->dump().substr(0, 200);
  }
}

TEST_F(BadRequests, IdsAreEchoedAsSentAndNotificationOnlyBatchesGetNoAnswer) {
  rpc_->send_raw(R"({"jsonrpc":"2.0","method":"status","id":1.5})"
                 "\n");
  auto r = rpc_->next_response(30s);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], 1.5);
  EXPECT_TRUE(r->contains("result"));
  rpc_->send_raw(R"({"jsonrpc":"2.0","method":"status","id":null})"
                 "\n");
  r = rpc_->next_response(30s);
  ASSERT_TRUE(r);
  EXPECT_TRUE((*r)["id"].is_null());
  EXPECT_TRUE(r->contains("result"));
  rpc_->send_raw(R"({"jsonrpc":"2.0","method":"status","id":"a\"b\\c\u00e9"})"
                 "\n");
  r = rpc_->next_response(30s);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], "a\"b\\c\xc3\xa9");

  // Blank lines, a lone CR, whitespace and a batch of notifications only: no answer at all, so
  // the next answer is the one to the request after them.
  rpc_->send_raw("\n\r\n   \t \n");
  rpc_->send_raw(R"([{"jsonrpc":"2.0","method":"status"},{"jsonrpc":"2.0","method":"no.such"}])"
                 "\n");
  rpc_->send_raw(R"({"jsonrpc":"2.0","method":"runs.list","params":{"limit":1},"id":"next"})"
                 "\n");
  r = rpc_->next_response(30s);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], "next") << r->dump();
  EXPECT_TRUE((*r)["result"]["runs"].is_array());

  // A large batch is answered element by element, in order, in one line.
  json batch = json::array();
  for (int i = 0; i < 500; ++i) {
    batch.push_back(i % 2 == 0 ? json{{"jsonrpc", "2.0"}, {"method", "status"}, {"id", i}}
                               : json{{"jsonrpc", "2.0"}, {"method", "nope"}, {"id", i}});
  }
  batch.push_back(json::array());  // a nested empty array: one invalid element
  rpc_->send_raw(batch.dump() + "\n");
  r = rpc_->next_response(60s);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->is_array());
  ASSERT_EQ(r->size(), 501U);
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ((*r)[i]["id"], i);
    if (i % 2 == 0) {
      EXPECT_TRUE((*r)[i].contains("result")) << i;
    } else {
      EXPECT_EQ((*r)[i]["error"]["code"], -32601) << i;
    }
  }
  EXPECT_EQ((*r)[500]["error"]["code"], -32600);
}

TEST_F(BadRequests, ParametersOfTheCoreMethods) {
  expect_call_error("runs.list", {{"limit", 0}}, -32602, "'limit'");
  expect_call_error("runs.list", {{"limit", 1.5}}, -32602, "'limit'");
  expect_call_error("runs.list", {{"limit", "5"}}, -32602, "'limit'");
  expect_call_error("runs.list", {{"offset", -1}}, -32602, "'offset'");
  expect_call_error("runs.list", {{"order", "asc"}}, -32602, "'order'");
  expect_call_error("runs.get", {{"id", 0}}, -32602, "'id'");
  expect_call_error("runs.get", {{"id", -4}}, -32602, "'id'");
  expect_call_error("runs.get", {{"id", true}}, -32602, "'id'");
  expect_call_error("runs.get", {{"id", 1}, {"verbose", true}}, -32602, "'verbose'");
  expect_call_error("subscribe", json::object(), -32602, "'topics'");
  expect_call_error("subscribe", {{"topics", "state"}}, -32602, "'topics'");
  expect_call_error("subscribe", {{"topics", {1, 2}}}, -32602, "'topics'");
  expect_call_error("subscribe", {{"topics", {"state"}}, {"rate", 5}}, -32602, "'rate'");
  expect_call_error("unsubscribe", json::object(), -32602, "'topics'");
  expect_call_error("status", {{"verbose", true}}, -32602, "'verbose'");
  // Parameters are checked before the run: mistyped ones are -32602 even with no run.
  expect_call_error("run.pause", {{"reason", 5}}, -32602, "'reason'");
  expect_call_error("run.resume", {{"id", "x"}}, -32602, "'id'");
  expect_call_error("run.abort", {{"id", 0}}, -32602, "'id'");
  expect_call_error("run.abort", {{"force", true}}, -32602, "'force'");
  expect_call_error("run.abort", json::object(), -32010, "no run");
  expect_call_error("run.resume", json::object(), -32010, "no run");
  // auth: Unix clients are authenticated by the socket's permissions, but the parameter is
  // still checked.
  expect_call_error("auth", {{"token", 5}}, -32602, "'token'");
  expect_call_error("auth", json::object(), -32602, "'token'");
  // Errors were answered, nothing else happened: no run was created.
  EXPECT_TRUE(rpc_->result("runs.list")["runs"].empty());
}

TEST_F(BadRequests, ClientsThatVanishMidRequestDoNotDisturbOthers) {
  {
    // Half a request, then gone.
    test::RpcConnection a(h_.daemon.socket_path());
    a.send_raw(R"({"jsonrpc":"2.0","method":"sta)");
  }
  {
    // A request whose answer nobody reads, and a large one cut off in the middle.
    test::RpcConnection b(h_.daemon.socket_path());
    b.send_raw(R"({"jsonrpc":"2.0","method":"status","id":1})"
               "\n");
    b.send_raw(R"({"jsonrpc":"2.0","method":"status","id":2,"params":{"pad":")" +
               std::string(500000, 'p'));
  }
  {
    // A subscriber that goes away without unsubscribing.
    test::RpcConnection c(h_.daemon.socket_path());
    c.subscribe({"state", "log"});
  }
  // A request sent one byte per write is framed correctly.
  const std::string slow = R"({"jsonrpc":"2.0","method":"status","id":"slow"})"
                           "\n";
  for (char ch : slow) rpc_->send_raw(std::string(1, ch));
  const auto r = rpc_->next_response(30s);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["id"], "slow");
  // The daemon notices the departures; only this client is left.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  json status;
  do {
    status = rpc_->result("status");
    if (status["control"]["clients"] == 1) break;
    std::this_thread::sleep_for(20ms);  // polling a condition, bounded by the deadline
  } while (std::chrono::steady_clock::now() < deadline);
  EXPECT_EQ(status["control"]["clients"], 1) << status.dump();
  EXPECT_GE(status["control"]["accepted"].get<int>(), 4);
}

// ---- methods of the orchestration layer (SPEC.md H1, H2, H4) ----------------------------------

TEST_F(BadRequests, CalibrateParameters) {
  const json probe = rpc_->call("calibrate", {{"kind", "no-such-kind"}});
  CB_SKIP_IF_MISSING(probe, "calibrate", "the run orchestrator (H2)");
  EXPECT_EQ(probe["error"]["code"], -32602) << probe.dump();
  expect_call_error("calibrate", json::object(), -32602, "'kind'");
  expect_call_error("calibrate", {{"kind", 3}}, -32602, "'kind'");
  expect_call_error("calibrate", {{"kind", "base"}, {"poses", 0}}, -32602, "'poses'");
  expect_call_error("calibrate", {{"kind", "base"}, {"poses", -3}}, -32602, "'poses'");
  expect_call_error("calibrate", {{"kind", "base"}, {"poses", "many"}}, -32602, "'poses'");
  expect_call_error("calibrate", {{"kind", "base"}, {"robust", "yes"}}, -32602, "'robust'");
  expect_call_error("calibrate", {{"kind", "base"}, {"seed", "x"}}, -32602, "'seed'");
  expect_call_error("calibrate", {{"kind", "joint"}, {"speed", 5}}, -32602, "'speed'");
  EXPECT_TRUE(rpc_->result("runs.list")["runs"].empty()) << "a refused request created a run";
}

TEST_F(BadRequests, TestStartParametersAndNoCalibration) {
  const json probe = rpc_->call("test.start", {{"test", "yoga"}});
  CB_SKIP_IF_MISSING(probe, "test.start", "the run orchestrator (H2)");
  EXPECT_EQ(probe["error"]["code"], -32602) << probe.dump();
  expect_call_error("test.start", json::object(), -32602, "'test'");
  expect_call_error("test.start", {{"test", 1}}, -32602, "'test'");
  expect_call_error("test.start", {{"test", "pose"}, {"cycles", 0}}, -32602, "'cycles'");
  expect_call_error("test.start", {{"test", "pose"}, {"cycles", 2.5}}, -32602, "'cycles'");
  expect_call_error("test.start", {{"test", "pose"}, {"velocity_percent", 0}}, -32602,
                    "'velocity_percent'");
  expect_call_error("test.start", {{"test", "pose"}, {"velocity_percent", 101}}, -32602,
                    "'velocity_percent'");
  expect_call_error("test.start", {{"test", "pose"}, {"load_percent", -1}}, -32602,
                    "'load_percent'");
  expect_call_error("test.start", {{"test", "drift"}, {"duration_s", "long"}}, -32602,
                    "'duration_s'");
  expect_call_error("test.start", {{"test", "pose"}, {"colour", "red"}}, -32602, "'colour'");
  // Valid, but a fresh state directory has no calibration (SPEC.md: -32013).
  expect_call_error("test.start", {{"test", "pose"}, {"cycles", 1}}, -32013, "calibrat");
  EXPECT_TRUE(rpc_->result("runs.list")["runs"].empty()) << "a refused request created a run";
}

TEST_F(BadRequests, CalibrationSetParameters) {
  const json good{{"q_tracker_robot", {1, 0, 0, 0}},
                  {"t_tracker_robot_mm", {0, 0, 0}},
                  {"p_flange_tool_mm", {0, 0, 150}}};
  const auto with = [&](const std::string& key, const json& value) {
    json p = good;
    if (value.is_null()) {
      p.erase(key);
    } else {
      p[key] = value;
    }
    return p;
  };
  const json probe = rpc_->call("calibration.set", with("q_tracker_robot", {0, 0, 0, 0}));
  CB_SKIP_IF_MISSING(probe, "calibration.set", "the run orchestrator (H2)");
  EXPECT_EQ(probe["error"]["code"], -32602) << "a zero quaternion is no rotation: " << probe.dump();
  expect_call_error("calibration.set", with("q_tracker_robot", nullptr), -32602, "q_tracker_robot");
  expect_call_error("calibration.set", with("q_tracker_robot", {1, 0, 0}), -32602,
                    "q_tracker_robot");
  expect_call_error("calibration.set", with("q_tracker_robot", {1, 0, 0, "x"}), -32602,
                    "q_tracker_robot");
  expect_call_error("calibration.set", with("t_tracker_robot_mm", {1, 2}), -32602,
                    "t_tracker_robot_mm");
  expect_call_error("calibration.set", with("t_tracker_robot_mm", "origin"), -32602,
                    "t_tracker_robot_mm");
  expect_call_error("calibration.set", with("p_flange_tool_mm", nullptr), -32602,
                    "p_flange_tool_mm");
  expect_call_error("calibration.set", with("p_flange_tool_mm", {0, 0, 150, 1}), -32602,
                    "p_flange_tool_mm");
  expect_call_error("calibration.set", with("note", 7), -32602, "note");
}

TEST_F(BadRequests, SimMethodParameters) {
  const json probe = rpc_->call("sim.fault", {{"device", "laser"}, {"kind", "stall"}});
  CB_SKIP_IF_MISSING(probe, "sim.fault", "the device layer (H1)");
  EXPECT_EQ(probe["error"]["code"], -32602) << probe.dump();
  expect_call_error("sim.fault", {{"device", "laser"}, {"kind", "stall"}}, -32602, "device");
  expect_call_error("sim.fault", {{"device", "tracker"}, {"kind", "melt"}}, -32602, "melt");
  expect_call_error("sim.fault", {{"kind", "stall"}}, -32602, "'device'");
  expect_call_error("sim.fault", {{"device", "tracker"}}, -32602, "'kind'");
  expect_call_error("sim.fault", {{"device", "tracker"}, {"kind", "stall"}, {"duration_s", -1}},
                    -32602, "'duration_s'");
  expect_call_error("sim.fault", {{"device", "tracker"}, {"kind", "crc"}, {"count", "two"}}, -32602,
                    "'count'");
  expect_call_error("sim.fault", {{"device", "eki"}, {"kind", "drop"}, {"when", "now"}}, -32602,
                    "'when'");
  expect_call_error("sim.truth", {{"at_host_us", "now"}}, -32602, "'at_host_us'");
  expect_call_error("sim.truth", {{"at_host_us", {"now"}}}, -32602, "at_host_us");
  expect_call_error("sim.truth", {{"at", {1}}}, -32602, "'at'");
}

TEST_F(BadRequests, RunsExportParameters) {
  const auto dir = (h_.tmp.path() / "export").string();
  const json probe = rpc_->call("runs.export", {{"id", 999}, {"dir", dir}});
  CB_SKIP_IF_MISSING(probe, "runs.export", "the CLI and export piece (H4)");
  EXPECT_EQ(probe["error"]["code"], -32004) << probe.dump();
  // No run 1 exists either; whichever the daemon checks first, it is refused, nothing written.
  const json rel = rpc_->call("runs.export", {{"id", 1}, {"dir", "relative/dir"}});
  ASSERT_TRUE(rel.contains("error")) << rel.dump();
  EXPECT_TRUE(rel["error"]["code"] == -32602 || rel["error"]["code"] == -32004) << rel.dump();
  EXPECT_FALSE(std::filesystem::exists("relative/dir"));
  expect_call_error("runs.export", {{"id", 1}}, -32602, "'dir'");
  expect_call_error("runs.export", {{"dir", dir}}, -32602, "'id'");
  expect_call_error("runs.export", {{"id", "1"}, {"dir", dir}}, -32602, "'id'");
  EXPECT_FALSE(std::filesystem::exists(dir)) << "a refused export created its directory";
}

}  // namespace
}  // namespace cellbench::integration
